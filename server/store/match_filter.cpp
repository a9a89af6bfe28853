#include "server/store/match_filter.hpp"

#include "server/store/store_impl.hpp"

namespace pingpong::store {

std::string match_filter_sql(const MatchFilter& f, std::vector<std::string>* args) {
  std::string sql;
  if (!f.strategy.empty()) {
    sql += " AND strategy = ?";
    args->push_back(f.strategy);
  }
  if (!f.opponent.empty()) {
    sql += " AND opponent = ?";
    args->push_back(f.opponent);
  }
  if (f.result == "won") {
    sql += " AND status = 'finished' AND winner = 'robot'";
  } else if (f.result == "lost") {
    sql += " AND status = 'finished' AND winner = 'opponent'";
  } else if (!f.result.empty()) {
    throw BadQuery("result", "must be won or lost, got \"" + f.result + "\"");
  }
  if (!f.status.empty()) {
    if (!valid_match_status(f.status)) {
      throw BadQuery("status",
                     "must be running, finished, stopped or aborted, got \"" + f.status + "\"");
    }
    sql += " AND status = ?";
    args->push_back(f.status);
  }
  if (!f.from.empty()) {
    sql += " AND started_at >= ?";
    args->push_back(f.from);
  }
  if (!f.to.empty()) {
    sql += " AND started_at <= ?";
    args->push_back(f.to);
  }
  return sql;
}

}  // namespace pingpong::store
