// The lists' page tokens (keyset paging): hex of "<kind>|<started_at>|<id>" for the newest-first
// lists, "<kind>|<index>" for the oldest-first ones, "k|<rally>|<index>" for the strikes. A token
// that is not one of the list's is a BadPageToken. Internal to server/store.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace pingpong::store {

// BadQuery("page_size", …) unless 1–200.
void check_page_size(int page_size);

std::string time_token(char kind, const std::string& started_at, std::int64_t id);
void decode_time_token(char kind, const std::string& token, std::string* started_at,
                       std::int64_t* id);

std::string index_token(char kind, std::int64_t index);
std::int64_t decode_index_token(char kind, const std::string& token);

std::string pair_token(char kind, std::int64_t first, std::int64_t second);
std::pair<std::int64_t, std::int64_t> decode_pair_token(char kind, const std::string& token);

// A page of `rows` read with LIMIT page_size + 1: keeps the first page_size and, when there was
// one more, answers the token of the last one kept (`token(row)`), else nullopt.
template <class Row, class Token>
std::optional<std::string> trim_page(std::vector<Row>* rows, int page_size, Token token) {
  if (static_cast<int>(rows->size()) <= page_size) return std::nullopt;
  rows->erase(rows->begin() + page_size, rows->end());
  return token(rows->back());
}

}  // namespace pingpong::store
