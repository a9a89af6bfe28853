#include "server/api/history_query.hpp"

#include <charconv>
#include <cstdio>
#include <ctime>

#include "server/store/statuses.hpp"

namespace pingpong::api {
namespace {

using store::MatchFilter;
using store::PageRequest;
using store::StatsBy;

void reject_unknown(const QueryParams& query, std::initializer_list<std::string_view> known) {
  for (const auto& [name, value] : query) {
    bool ok = false;
    for (auto k : known) ok = ok || name == k;
    if (!ok) {
      std::string list;
      for (auto k : known) list += (list.empty() ? "" : ", ") + std::string(k);
      throw FieldError(name, "unknown query parameter (known: " + list + ")");
    }
  }
}

// Parses exactly `digits` decimal digits at text[*pos], advancing *pos.
bool take_digits(std::string_view text, std::size_t* pos, int digits, int* out) {
  if (*pos + static_cast<std::size_t>(digits) > text.size()) return false;
  int v = 0;
  for (int i = 0; i < digits; ++i) {
    const char c = text[*pos + static_cast<std::size_t>(i)];
    if (c < '0' || c > '9') return false;
    v = v * 10 + (c - '0');
  }
  *pos += static_cast<std::size_t>(digits);
  *out = v;
  return true;
}

bool take(std::string_view text, std::size_t* pos, char c) {
  if (*pos < text.size() && text[*pos] == c) {
    ++*pos;
    return true;
  }
  return false;
}

template <typename Table>
bool one_of(const Table& table, std::string_view value) {
  for (const std::string_view v : table) {
    if (v == value) return true;
  }
  return false;
}

int days_in_month(int year, int month) {
  static const int days[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
  return month == 2 && leap ? 29 : days[month - 1];
}

}  // namespace

// from / to: an ISO date (the day's first / last millisecond) or UTC time; to ≥ from.
static void decode_range(const QueryParams& query, std::string* from, std::string* to) {
  if (auto it = query.find("from"); it != query.end()) {
    *from = normalize_time(it->second, "from", false);
  }
  if (auto it = query.find("to"); it != query.end()) *to = normalize_time(it->second, "to", true);
  if (!from->empty() && !to->empty() && *to < *from) {
    throw FieldError("to", "is before from (" + *to + " < " + *from + ")");
  }
}

static PageRequest decode_page_members(const QueryParams& query) {
  PageRequest page;
  if (auto it = query.find("page_size"); it != query.end()) {
    const std::string& s = it->second;
    int value = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
    if (s.empty() || ec != std::errc() || end != s.data() + s.size() || value < 1 || value > 200) {
      throw FieldError("page_size", "must be 1–200, got \"" + s + "\"");
    }
    page.page_size = value;
  }
  if (auto it = query.find("page_token"); it != query.end()) page.page_token = it->second;
  return page;
}

PageRequest decode_page(const QueryParams& query) {
  reject_unknown(query, {"page_size", "page_token"});
  return decode_page_members(query);
}

MatchFilter decode_match_filter(const QueryParams& query) {
  reject_unknown(
      query, {"strategy", "opponent", "result", "status", "from", "to", "page_size", "page_token"});
  MatchFilter f;
  f.page = decode_page_members(query);
  auto get = [&](const char* name) -> std::string {
    auto it = query.find(name);
    return it == query.end() ? std::string() : it->second;
  };
  f.strategy = get("strategy");
  f.opponent = get("opponent");
  f.result = get("result");
  if (!f.result.empty() && !one_of(store::kMatchResults, f.result)) {
    throw FieldError("result", "must be won or lost, got \"" + f.result + "\"");
  }
  f.status = get("status");
  if (!f.status.empty() && !one_of(store::kMatchStatuses, f.status)) {
    throw FieldError("status",
                     "must be running, finished, stopped or aborted, got \"" + f.status + "\"");
  }
  decode_range(query, &f.from, &f.to);
  return f;
}

StatsBy decode_stats_by(const QueryParams& query) {
  reject_unknown(query, {"by"});
  return decode_stats_query(query).by;
}

store::StatsQuery decode_stats_query(const QueryParams& query) {
  reject_unknown(query, {"by", "from", "to"});
  store::StatsQuery q;
  if (auto it = query.find("by"); it != query.end()) {
    if (it->second == "strategy") {
      q.by = StatsBy::kStrategy;
    } else if (it->second == "opponent") {
      q.by = StatsBy::kOpponent;
    } else {
      throw FieldError("by", "must be strategy or opponent, got \"" + it->second + "\"");
    }
  }
  decode_range(query, &q.from, &q.to);
  return q;
}

std::string normalize_time(std::string_view text, const std::string& field, bool end_of_day) {
  const auto bad = [&]() {
    return FieldError(field,
                      "must be an ISO 8601 date (2026-12-13) or UTC time "
                      "(2026-12-13T05:44:53.123Z), got \"" +
                          std::string(text) + "\"");
  };
  std::size_t pos = 0;
  int year = 0, month = 0, day = 0;
  if (!take_digits(text, &pos, 4, &year) || !take(text, &pos, '-') ||
      !take_digits(text, &pos, 2, &month) || !take(text, &pos, '-') ||
      !take_digits(text, &pos, 2, &day)) {
    throw bad();
  }
  if (month < 1 || month > 12 || day < 1 || day > days_in_month(year, month)) throw bad();
  int hour = end_of_day ? 23 : 0, minute = end_of_day ? 59 : 0, second = end_of_day ? 59 : 0;
  int milli = end_of_day ? 999 : 0;
  if (pos < text.size()) {
    if (!take(text, &pos, 'T') && !take(text, &pos, 't') && !take(text, &pos, ' ')) throw bad();
    if (!take_digits(text, &pos, 2, &hour) || !take(text, &pos, ':') ||
        !take_digits(text, &pos, 2, &minute)) {
      throw bad();
    }
    second = 0;
    milli = 0;
    if (take(text, &pos, ':')) {
      if (!take_digits(text, &pos, 2, &second)) throw bad();
      if (take(text, &pos, '.')) {
        // 1 to 9 fraction digits; milliseconds kept (truncated).
        std::size_t digits = 0;
        int scale = 100;
        while (pos < text.size() && text[pos] >= '0' && text[pos] <= '9') {
          if (digits < 3) milli += (text[pos] - '0') * scale;
          scale /= 10;
          ++digits;
          ++pos;
        }
        if (digits == 0 || digits > 9) throw bad();
      }
    }
    if (!take(text, &pos, 'Z') && !take(text, &pos, 'z')) {
      if (text.substr(pos) == "+00:00") {
        pos = text.size();
      } else if (pos != text.size()) {
        throw bad();
      }
    }
    if (pos != text.size()) throw bad();
    if (hour > 23 || minute > 59 || second > 59) throw bad();
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", year, month, day, hour,
                minute, second, milli);
  return buf;
}

}  // namespace pingpong::api
