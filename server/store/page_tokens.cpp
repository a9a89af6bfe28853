#include "server/store/page_tokens.hpp"

#include <string_view>

#include "server/store/errors.hpp"

namespace pingpong::store {

namespace {

std::string hex_encode(std::string_view text) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  out.reserve(text.size() * 2);
  for (unsigned char c : text) {
    out.push_back(digits[c >> 4]);
    out.push_back(digits[c & 15]);
  }
  return out;
}

bool hex_decode(std::string_view hex, std::string* out) {
  if (hex.size() % 2 != 0) return false;
  auto value = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    return -1;
  };
  out->clear();
  for (std::size_t i = 0; i < hex.size(); i += 2) {
    const int hi = value(hex[i]), lo = value(hex[i + 1]);
    if (hi < 0 || lo < 0) return false;
    out->push_back(static_cast<char>(hi * 16 + lo));
  }
  return true;
}

bool parse_int64(std::string_view s, std::int64_t* out) {
  if (s.empty() || s.size() > 19) return false;
  std::int64_t v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + (c - '0');
  }
  *out = v;
  return true;
}

// The text of a token of `kind` after its "<kind>|", or a BadPageToken.
std::string body_of(char kind, const std::string& token, std::size_t min_size) {
  std::string text;
  if (!hex_decode(token, &text) || text.size() < min_size || text[0] != kind || text[1] != '|') {
    throw BadPageToken();
  }
  return text.substr(2);
}

}  // namespace

void check_page_size(int page_size) {
  if (page_size < 1 || page_size > 200) {
    throw BadQuery("page_size", "must be 1–200, got " + std::to_string(page_size));
  }
}

std::string time_token(char kind, const std::string& started_at, std::int64_t id) {
  return hex_encode(std::string(1, kind) + "|" + started_at + "|" + std::to_string(id));
}

void decode_time_token(char kind, const std::string& token, std::string* started_at,
                       std::int64_t* id) {
  const std::string text = body_of(kind, token, 4);
  const auto bar = text.rfind('|');
  if (bar == std::string::npos || bar == 0) throw BadPageToken();
  *started_at = text.substr(0, bar);
  if (started_at->size() != 24 || !parse_int64(text.substr(bar + 1), id)) throw BadPageToken();
}

std::string index_token(char kind, std::int64_t index) {
  return hex_encode(std::string(1, kind) + "|" + std::to_string(index));
}

std::int64_t decode_index_token(char kind, const std::string& token) {
  std::int64_t index = 0;
  if (!parse_int64(body_of(kind, token, 3), &index)) throw BadPageToken();
  return index;
}

std::string pair_token(char kind, std::int64_t first, std::int64_t second) {
  return hex_encode(std::string(1, kind) + "|" + std::to_string(first) + "|" +
                    std::to_string(second));
}

std::pair<std::int64_t, std::int64_t> decode_pair_token(char kind, const std::string& token) {
  const std::string text = body_of(kind, token, 2);
  std::int64_t first = 0, second = 0;
  const auto mid = text.find('|');
  if (mid == std::string::npos || !parse_int64(text.substr(0, mid), &first) ||
      !parse_int64(text.substr(mid + 1), &second)) {
    throw BadPageToken();
  }
  return {first, second};
}

}  // namespace pingpong::store
