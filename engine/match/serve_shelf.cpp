#include "engine/match/serve_shelf.hpp"

#include <algorithm>

#include "engine/match/match.hpp"

namespace pingpong::match {

ServeShelf::ServeShelf(std::size_t books, std::size_t cells)
    : max_books_(std::max<std::size_t>(books, 1)), max_cells_(cells) {}

std::shared_ptr<ServeBook> ServeShelf::book_for(const MatchConfig& config) {
  const planner::StrikeModel model = planning_model(config);
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto it = std::find_if(books_.begin(), books_.end(), [&](const auto& book) {
    return book->fits(model, config.planner);
  });
  std::shared_ptr<ServeBook> book;
  if (it != books_.end() && (*it)->size() <= max_cells_) {
    book = *it;
    books_.erase(it);
  } else {
    if (it != books_.end()) books_.erase(it);  // full: a new one in its place
    book = std::make_shared<ServeBook>(model, config.planner);
  }
  books_.insert(books_.begin(), book);
  if (books_.size() > max_books_) books_.resize(max_books_);
  return book;
}

std::size_t ServeShelf::size() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return books_.size();
}

}  // namespace pingpong::match
