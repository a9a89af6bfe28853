#include "server/service/match_recorder.hpp"

#include <spdlog/spdlog.h>

#include "server/api/event_api.hpp"
#include "server/api/history_api.hpp"
#include "server/service/peer_feed.hpp"
#include "server/store/match_writer.hpp"
#include "server/store/store.hpp"

namespace pingpong::service {

api::json match_payload(store::Store& store, std::int64_t match_id) {
  api::json match = api::match_json(store, match_id);
  if (match.is_object()) match.erase("games_detail");
  return match;
}

MatchRecorder::MatchRecorder(store::Store& store, std::int64_t match_id, api::json started_match,
                             hub::Hub* hub)
    : store_(store),
      id_(match_id),
      started_match_(std::move(started_match)),
      created_(store.get_match(match_id)),
      hub_(hub),
      writer_(store.match_writer(created_, &events_)) {}

MatchRecorder::MatchRecorder(store::Store& store, store::MatchRecord created, hub::Hub* hub)
    : store_(store),
      id_(created.id),
      started_match_(api::encode_match(created)),
      created_(std::move(created)),
      hub_(hub),
      writer_(store.match_writer(created_, &events_)) {}

MatchRecorder::~MatchRecorder() = default;

void MatchRecorder::objectives_changed(int rally_index,
                                       const std::vector<planner::Objective>& objectives) {
  emit("objectives_changed",
       api::json{{"from_rally", rally_index}, {"objectives", api::encode_objectives(objectives)}});
}

void MatchRecorder::strategy_changed(int rally_index, const std::string& name,
                                     const api::json& params) {
  writer_->play_with(name, api::dump_json(params));
  emit("strategy_changed",
       api::json{{"from_rally", rally_index}, {"strategy", name}, {"params", params}});
}

void MatchRecorder::on_match_started(const match::MatchConfig& c) {
  writer_->on_match_started(c);
  const hub::Message text = envelope("match_started", started_match_);
  store_part(std::nullopt);
  publish(text);
}

// The writer sees the control once it is filled: the rallies from this one on are attributed to
// the strategy and objectives set for it (schema/0005_attribution.sql).
void MatchRecorder::before_rally(int rally_index, match::RallyControl& control) {
  if (!control.stop) rally_in_play_ = rally_index;  // what is announced now is stored with it
  writer_->before_rally(rally_index, control);
}

void MatchRecorder::on_rally_started(int rally_index, match::Player server) {
  writer_->on_rally_started(rally_index, server);
  emit("rally_started", api::encode_rally_started(rally_index, server, score_, games_));
}

void MatchRecorder::on_ball_incoming(const match::BallIncoming& ball) {
  writer_->on_ball_incoming(ball);
  emit("ball_incoming", api::encode_ball_incoming(ball));
}

void MatchRecorder::on_strike_planned(const planner::StrikePlan& plan,
                                      const match::ShotIntent& intent,
                                      const match::StrikePlanInfo& info) {
  writer_->on_strike_planned(plan, intent, info);
  emit("strike_planned", api::encode_strike_planned(plan, intent, info));
}

void MatchRecorder::on_strike_executed(const match::StrikeExecuted& strike) {
  writer_->on_strike_executed(strike);
  emit("strike_executed", api::encode_strike_executed(strike));
}

void MatchRecorder::on_ball_landed(const match::BallLanded& landing) {
  writer_->on_ball_landed(landing);
  emit("ball_landed", api::encode_ball_landed(landing));
}

void MatchRecorder::on_point(const match::PointEvent& point) {
  // The rally's envelopes, the point's included, are committed with it (the writer takes them).
  const hub::Message text = envelope("point", api::encode_point(point));
  try {
    writer_->on_point(point);
  } catch (...) {
    // Not committed, so never announced: the point's envelope is taken back and its seq is the
    // next envelope's (finish's match_over), so the stream sent and the one stored have no gap.
    // The rally's other envelopes, which the watchers got, stay buffered: finish() stores them
    // as the rally's part (a rally that is not in the rallies table, cut short as sent).
    events_.withdraw_last(static_cast<std::int64_t>(seq_ - 1));
    --seq_;
    throw;
  }
  score_ = point.score;  // committed (a rally that failed to is not the score)
  games_ = point.games;
  last_rally_ = point.rally_index;
  rally_in_play_.reset();
  publish(text);
}

void MatchRecorder::on_game_over(const match::GameOver& game) {
  writer_->on_game_over(game);
  score_ = {0, 0};
  games_ = game.games;
  const hub::Message text = envelope("game_over", api::encode_game_over(game));
  store_part(last_rally_);
  publish(text);
}

void MatchRecorder::on_match_over(const match::MatchSummary& summary) {
  writer_->on_match_over(summary);
}

void MatchRecorder::mark(std::string_view status) { writer_->mark(status); }

void MatchRecorder::finish() noexcept {
  try {
    api::json final_match;
    try {
      store_.flush();
    } catch (const std::exception& e) {
      spdlog::error("match {}: store: {}", id_, e.what());
      store_error_ = std::current_exception();
    }
    // The database is away and the match's end is kept for it: the rest of the stream is kept
    // after it, in order, and the match_over says what will be written, not a made-up abort.
    const bool kept = store_.writes_kept();
    store_part(rally_in_play_, kept);  // a rally cut short (a stop mid-rally, a failure), as sent
    if (kept) {
      final_match = api::encode_match(writer_->row_as_written(created_));
    } else {
      try {
        final_match = match_payload(store_, id_);
      } catch (const std::exception& e) {
        spdlog::error("match {}: cannot read the final row: {}", id_, e.what());
        final_match = started_match_.is_object() ? started_match_ : api::json::object();
        final_match["status"] = "aborted";
      }
    }
    const hub::Message text = envelope("match_over", std::move(final_match));
    // Kept: its notice goes with the part, once it is stored (the others catch up from it).
    const bool notify = kept && store_.shared();
    store_part(std::nullopt, kept,
               notify ? event_notice(id_, static_cast<std::int64_t>(seq_ - 1), true, *text) : "");
    publish(text, true, !kept);
  } catch (const std::exception& e) {
    spdlog::error("match {}: cannot send its end: {}", id_, e.what());
  }
}

// The event's envelope, encoded once, with the next seq; appended to the part of the stream in
// play (events_), which is stored as it is: the replay is what the watchers got.
hub::Message MatchRecorder::envelope(const std::string& type, api::json payload) {
  const std::uint64_t seq = seq_++;
  auto text = std::make_shared<const std::string>(
      api::dump_json(api::event_message(type, id_, seq, std::move(payload))));
  events_.append(static_cast<std::int64_t>(seq), *text);
  return text;
}

void MatchRecorder::publish(const hub::Message& text, bool last, bool announced) {
  if (announced) announce(*text, last);
  if (!hub_) return;
  if (last) {
    hub_->publish_last(id_, text);
  } else {
    hub_->publish(id_, text);
  }
}

// The other servers on the database (peer_feed.hpp) hear of each envelope as it is sent: the
// envelope itself when it fits a notice, else only its seq (they read it once it is stored).
// A notice follows the writes queued before it, so a point's comes after its rally's commit.
void MatchRecorder::announce(const std::string& text, bool last) {
  if (!store_.shared()) return;
  try {
    // publish() follows its envelope(): seq_ - 1 is this envelope's seq.
    store_.send_notice("event",
                       event_notice(id_, static_cast<std::int64_t>(seq_ - 1), last, text));
  } catch (const std::exception& e) {
    spdlog::warn("match {}: cannot tell the other servers: {}", id_, e.what());
  }
}

void MatchRecorder::emit(const std::string& type, api::json payload) {
  publish(envelope(type, std::move(payload)));
}

// Stores the part in play now, as `rally`'s (none: match_started / match_over). A failure costs
// the replay that part, not the match: it is logged and the match goes on.
void MatchRecorder::store_part(std::optional<int> rally, bool kept, const std::string& notice) {
  if (events_.empty()) return;
  try {
    store::EventRecord part = events_.take(rally);
    if (!kept) {
      try {
        store_.append_events(id_, part);
        return;
      } catch (const store::StoreUnavailable&) {
        // The database went away with the match's last writes (a game_over after the deciding
        // rally): kept after them, as they are.
        if (!store_.writes_kept()) throw;
      }
    }
    store_.keep_events(id_, std::move(part), notice.empty() ? "" : "event", notice);
  } catch (const std::exception& e) {
    spdlog::error("match {}: cannot store its events: {}", id_, e.what());
  }
}

}  // namespace pingpong::service
