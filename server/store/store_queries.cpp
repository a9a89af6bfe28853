// The store's reads of matches, rallies and strikes.
#include "server/store/columns.hpp"
#include "server/store/match_filter.hpp"
#include "server/store/page_tokens.hpp"
#include "server/store/store_impl.hpp"

namespace pingpong::store {

namespace {

constexpr const char* kGamesOfMatch =
    "SELECT score_robot, score_opponent FROM games WHERE match_id = ? ORDER BY idx";

}  // namespace

MatchPage Store::list_matches(const MatchFilter& f) const {
  check_page_size(f.page.page_size);
  std::string sql = std::string("SELECT ") + kMatchColumns + " FROM matches WHERE TRUE";
  std::vector<std::string> args;
  sql += match_filter_sql(f, &args);
  std::string after_time;
  std::int64_t after_id = 0;
  const bool paged = !f.page.page_token.empty();
  if (paged) {
    decode_time_token('m', f.page.page_token, &after_time, &after_id);
    sql += " AND (started_at < ? OR (started_at = ? AND id < ?))";
  }
  sql += " ORDER BY started_at DESC, id DESC LIMIT ?";
  auto db = impl_->reader();
  // One snapshot for the list and each match's games (SQLite's open SELECT gave one; a
  // PostgreSQL statement in autocommit would not).
  database::Transaction snapshot(*db, database::Transaction::kSnapshot);
  database::Statement q(*db, sql);
  int i = 1;
  for (const auto& a : args) q.bind(i++, a);
  if (paged) {
    q.bind(i++, after_time);
    q.bind(i++, after_time);
    q.bind(i++, after_id);
  }
  q.bind(i, f.page.page_size + 1);
  database::Statement games(*db, kGamesOfMatch);
  MatchPage out;
  while (q.step()) {
    if (static_cast<int>(out.matches.size()) == f.page.page_size) {
      const MatchRecord& last = out.matches.back();
      out.next_page_token = time_token('m', last.started_at, last.id);
      break;
    }
    out.matches.push_back(match_of(q, games));
  }
  return out;
}

namespace {

MatchRecord read_match(database::Connection& db, std::int64_t id) {
  database::Statement q(db, std::string("SELECT ") + kMatchColumns + " FROM matches WHERE id = ?");
  q.bind(1, id);
  if (!q.step()) throw NotFound("no match " + std::to_string(id));
  database::Statement games(db, kGamesOfMatch);
  return match_of(q, games);
}

}  // namespace

MatchRecord Store::get_match(std::int64_t id) const {
  auto db = impl_->reader();
  // One consistent read of the match and its games.
  database::Transaction snapshot(*db, database::Transaction::kSnapshot);
  return read_match(*db, id);
}

MatchDetail Store::get_match_detail(std::int64_t id) const {
  auto db = impl_->reader();
  // One consistent read of the match and its rows.
  database::Transaction snapshot(*db, database::Transaction::kSnapshot);
  MatchDetail out;
  out.match = read_match(*db, id);
  out.rallies = rallies_of(*db, id, -1, -1);
  return out;
}

RallyPage Store::list_rallies(std::int64_t match_id, const PageRequest& page) const {
  check_page_size(page.page_size);
  const std::int64_t after =
      page.page_token.empty() ? -1 : decode_index_token('r', page.page_token);
  auto db = impl_->reader();
  database::Transaction snapshot(*db, database::Transaction::kSnapshot);
  require_match(*db, match_id);
  RallyPage out;
  out.rallies = rallies_of(*db, match_id, after, page.page_size + 1);
  out.next_page_token = trim_page(&out.rallies, page.page_size,
                                  [](const RallyRecord& r) { return index_token('r', r.index); });
  return out;
}

StrikePage Store::list_strikes(std::int64_t match_id, const PageRequest& page) const {
  check_page_size(page.page_size);
  const auto after = page.page_token.empty() ? std::pair<std::int64_t, std::int64_t>{-1, -1}
                                             : decode_pair_token('k', page.page_token);
  auto db = impl_->reader();
  database::Transaction snapshot(*db, database::Transaction::kSnapshot);
  require_match(*db, match_id);
  StrikePage out;
  out.strikes = strikes_of(*db, match_id, after, page.page_size + 1);
  out.next_page_token = trim_page(&out.strikes, page.page_size, [](const StrikeRecord& k) {
    return pair_token('k', k.rally, k.index);
  });
  return out;
}

std::vector<StrikeRecord> Store::strikes(std::int64_t match_id) const {
  auto db = impl_->reader();
  database::Transaction snapshot(*db, database::Transaction::kSnapshot);
  require_match(*db, match_id);
  return strikes_of(*db, match_id, {-1, -1}, -1);
}

std::vector<MatchRecord> Store::matches(const MatchFilter& filter) const {
  std::vector<std::string> args;
  const std::string sql = std::string("SELECT ") + kMatchColumns + " FROM matches WHERE TRUE" +
                          match_filter_sql(filter, &args) + " ORDER BY started_at DESC, id DESC";
  auto db = impl_->reader();
  database::Transaction snapshot(*db, database::Transaction::kSnapshot);
  database::Statement q(*db, sql);
  for (std::size_t i = 0; i < args.size(); ++i) q.bind(static_cast<int>(i) + 1, args[i]);
  database::Statement games(*db, kGamesOfMatch);
  std::vector<MatchRecord> out;
  while (q.step()) out.push_back(match_of(q, games));
  return out;
}

}  // namespace pingpong::store
