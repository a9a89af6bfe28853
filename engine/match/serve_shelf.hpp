// Serve books shared by the matches of one process (issue 17): the server's matches, one after
// another or at once, and `pingpong evaluate`'s. A match asks the shelf for a book; it gets the
// book of an earlier match whose planning model and planner options it fits (ServeBook::fits),
// else a new one, which the shelf keeps for the next. A book shared this way plays every match
// exactly as a book of its own would (serve_book.hpp), so the shelf changes no match, only how
// often a cell's serve is planned: in a match's own, new book the cells' full searches are about
// a seventh of its instructions (docs/speed-2.md).
//
// Bounded. At most `books` configurations are kept (the least recently asked for is dropped),
// and a book that holds more than `cells` serves (a cell is kept per set of objectives, and a
// coach may try many) is replaced by a new one at the next match that asks for it; a match
// keeps the book it was given either way.
//
// Thread-safe: matches start from several threads.
#pragma once

#include <cstddef>
#include <memory>
#include <mutex>
#include <vector>

#include "engine/match/serve_book.hpp"

namespace pingpong::match {

struct MatchConfig;

class ServeShelf {
 public:
  static constexpr std::size_t kDefaultBooks = 16;
  static constexpr std::size_t kDefaultCells = 56 * 32;  // 32 sets of objectives on 8 × 7 cells

  explicit ServeShelf(std::size_t books = kDefaultBooks, std::size_t cells = kDefaultCells);

  // The book for a match of `config` (its seed, strategy and opponent do not matter).
  std::shared_ptr<ServeBook> book_for(const MatchConfig& config);

  std::size_t size() const;  // the books kept

 private:
  mutable std::mutex mutex_;
  std::size_t max_books_;
  std::size_t max_cells_;
  std::vector<std::shared_ptr<ServeBook>> books_;  // the most recently asked for first
};

}  // namespace pingpong::match
