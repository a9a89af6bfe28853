#include "server/service/peer_feed.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <sstream>

#include "server/api/event_api.hpp"
#include "server/hub/hub.hpp"
#include "server/service/match_recorder.hpp"
#include "server/service/match_service.hpp"
#include "server/service/settings.hpp"
#include "server/store/store.hpp"

namespace pingpong::service {

namespace {

constexpr std::chrono::milliseconds kWait{250};  // how long a wait blocks (stop's latency)
constexpr std::chrono::seconds kReconnect{1};    // between attempts after a lost feed
constexpr int kPage = 200;                       // envelopes read per page when catching up

}  // namespace

PeerFeed::PeerFeed(store::Store& store, hub::Hub* hub, Settings* settings, MatchService* matches)
    : store_(store), hub_(hub), settings_(settings), matches_(matches) {}

PeerFeed::~PeerFeed() { stop(); }

void PeerFeed::start() {
  if (!store_.shared() || thread_.joinable()) return;
  // The first feed before anything is announced as started: no notice after start() is missed.
  std::shared_ptr<store::NoticeFeed> first(store_.notice_feed());
  store_.on_leases_expired([this](const std::vector<std::int64_t>& ids) {
    std::lock_guard lock(expired_mutex_);  // quick: the relay thread ends them
    expired_.insert(expired_.end(), ids.begin(), ids.end());
  });
  thread_ = std::thread([this, first] { relay(first); });
}

void PeerFeed::stop() {
  if (!thread_.joinable()) return;
  store_.on_leases_expired({});  // returns once no callback is in flight
  stop_ = true;
  thread_.join();
}

void PeerFeed::follow(std::int64_t id) {
  std::lock_guard lock(expired_mutex_);
  to_follow_.push_back(id);
}

void PeerFeed::relay(std::shared_ptr<store::NoticeFeed> feed) {
  bool failing = false;  // logged once per outage, as the store's writer does
  while (!stop_) {
    std::vector<std::int64_t> expired, to_follow;
    {
      std::lock_guard lock(expired_mutex_);
      expired.swap(expired_);
      to_follow.swap(to_follow_);
    }
    for (const std::int64_t id : expired) end_expired(id);
    for (const std::int64_t id : to_follow) start_following(id);
    if (!feed) {
      try {
        feed = store_.notice_feed();
        spdlog::info("peers: listening again");
        failing = false;
      } catch (const std::exception& e) {
        if (!failing) spdlog::warn("peers: cannot listen: {} (retried every second)", e.what());
        failing = true;
        for (int i = 0; i < 4 && !stop_; ++i) std::this_thread::sleep_for(kReconnect / 4);
        continue;
      }
      // What was sent while no one listened: from the stored streams (ids copied: a match that
      // ended meanwhile leaves next_ as it is handed out).
      std::vector<std::int64_t> followed;
      for (const auto& [id, next] : next_) followed.push_back(id);
      for (const std::int64_t id : followed) {
        try {
          catch_up(id);
        } catch (const std::exception& e) {
          spdlog::warn("match {}: cannot catch up: {}", id, e.what());
        }
      }
    }
    std::vector<store::Notice> notices;
    try {
      notices = feed->wait(kWait);
    } catch (const std::exception& e) {
      spdlog::warn("peers: {}", e.what());
      feed.reset();
      continue;
    }
    for (const store::Notice& n : notices) {
      try {  // one notice that fails costs that notice, not the others
        on_notice(n);
      } catch (const std::exception& e) {
        spdlog::warn("peers: a {} notice not handled: {}", n.topic, e.what());
      }
    }
  }
}

void PeerFeed::on_notice(const store::Notice& n) {
  if (n.topic == "event") {
    on_event(n.body);
  } else if (n.topic == "settings") {
    if (settings_) settings_->reload();
  } else if (n.topic == "command") {
    on_command(n.body);
  }
}

// "<match> <seq> <last 0|1> [<envelope>]".
void PeerFeed::on_event(const std::string& body) {
  std::istringstream in(body);
  std::int64_t id = 0, seq = 0;
  int last = 0;
  if (!(in >> id >> seq >> last)) {
    spdlog::warn("peers: an event notice that does not read: \"{}\"", body.substr(0, 80));
    return;
  }
  if (ended(id)) return;  // its match_over was handed out: nothing after it
  // A match this server plays (another server's sweep ended it after this one stalled): its own
  // recorder ends it here, fenced, with the one match_over its watchers get.
  if (matches_ && matches_->is_running(id)) return;
  std::string text;
  if (in.get() == ' ') std::getline(in, text, '\0');
  auto it = next_.find(id);
  if (it == next_.end()) it = next_.emplace(id, seq).first;  // first heard of: from here on
  if (seq < it->second) {
    if (last == 0) return;  // handed out already
    // A match_over numbered below what was handed out (its sender heard less of the rally in
    // play): sent all the same, numbered next, so that every watcher gets one in order.
    if (text.empty()) {
      catch_up(id);
      if (ended(id)) return;
      text = api::dump_json(api::event_message("match_over", id, 0, match_payload(store_, id)));
    }
    api::json e = api::json::parse(text);
    e["seq"] = it->second;
    deliver(id, it->second, api::dump_json(e), true);
    return;
  }
  if (seq != it->second || text.empty()) {
    catch_up(id);  // a gap, or an envelope too large for a notice: the stored stream has it
    it = next_.find(id);
    if (it == next_.end()) return;  // ended by what was stored
  }
  // The gap closed by what was stored: this one is next.
  if (seq == it->second && !text.empty()) deliver(id, seq, std::move(text), last != 0);
}

void PeerFeed::catch_up(std::int64_t id) {
  for (;;) {
    auto it = next_.find(id);
    if (it == next_.end()) return;
    const store::EventPage page = store_.list_events_after(id, it->second - 1, kPage);
    for (const store::EventRecord& part : page.records) {
      for (const api::json& e : api::json::parse(part.envelopes)) {
        const std::int64_t seq = e.at("seq").get<std::int64_t>();
        auto at = next_.find(id);
        if (at == next_.end() || seq < at->second) continue;
        deliver(id, seq, api::dump_json(e), e.at("type") == "match_over");
      }
    }
    if (!page.next_page_token || page.records.empty()) return;
  }
}

void PeerFeed::deliver(std::int64_t id, std::int64_t seq, std::string text, bool last) {
  const hub::Message message = std::make_shared<const std::string>(std::move(text));
  if (!last) {
    next_[id] = seq + 1;
    if (hub_) hub_->publish(id, message);
    return;
  }
  next_.erase(id);
  ended_.insert(id);
  ended_order_.push_back(id);
  if (ended_order_.size() > kEndedKept) {
    ended_.erase(ended_order_.front());
    ended_order_.pop_front();
  }
  if (hub_) hub_->publish_last(id, message);
}

// {"id", "match", "type", "payload"} (an earlier server's without "id": applied as it comes).
void PeerFeed::on_command(const std::string& body) {
  if (!matches_) return;
  const api::json command = api::json::parse(body);
  const std::int64_t id = command.at("match").get<std::int64_t>();
  if (!matches_->is_running(id)) return;  // another server's, or over
  // Once per id: its notice is sent again when the sender's connection was lost during the
  // commit that sent it (the writer replays it), and a repeat would change the match twice.
  if (const auto it = command.find("id"); it != command.end() && it->is_string()) {
    if (!commands_.insert(it->get<std::string>()).second) return;
    commands_order_.push_back(it->get<std::string>());
    if (commands_order_.size() > kCommandsKept) {
      commands_.erase(commands_order_.front());
      commands_order_.pop_front();
    }
  }
  const std::string type = command.at("type").get<std::string>();
  const int from = type == "set_objectives" ? matches_->set_objectives(id, command.at("payload"))
                                            : matches_->set_strategy(id, command.at("payload"));
  spdlog::info("match {}: {} from another server, from rally {}", id, type, from);
}

// A match of a server whose lease expired: its stream ends with a match_over (the Match as the
// sweep left it, aborted) after everything stored (handed out first) or heard of; stored, handed
// to this server's watchers and told to the others.
void PeerFeed::end_expired(std::int64_t id) {
  try {
    if (ended(id)) return;
    if (next_.count(id) == 0) {
      next_[id] = store_.last_event_seq(id) + 1;  // not followed here: nothing to replay
    } else {
      catch_up(id);           // what is stored and not yet handed out goes first
      if (ended(id)) return;  // its own match_over was stored after all
    }
    const std::int64_t seq = std::max(store_.last_event_seq(id), next_[id] - 1) + 1;
    std::string text = api::dump_json(api::event_message(
        "match_over", id, static_cast<std::uint64_t>(seq), match_payload(store_, id)));
    store::EventRecord part;
    part.first_seq = seq;
    part.last_seq = seq;
    part.envelopes = "[" + text + "]";
    store_.append_events(id, part, store::Store::Appender::kSweeper);
    store_.send_notice("event", event_notice(id, seq, true, text));
    deliver(id, seq, std::move(text), true);
    spdlog::warn("match {}: its server's lease expired: aborted, its stream ended", id);
  } catch (const std::exception& e) {
    spdlog::error("match {}: cannot end its stream after its server's lease: {}", id, e.what());
  }
}

// From the last stored envelope: the feed had handed out nothing of this match (it would follow
// it, or have ended it), so that one repeats nothing the hub had.
void PeerFeed::start_following(std::int64_t id) {
  try {
    if (ended(id) || next_.count(id) > 0) return;
    next_[id] = std::max<std::int64_t>(store_.last_event_seq(id), 0);
    catch_up(id);
  } catch (const std::exception& e) {
    spdlog::warn("match {}: cannot follow it: {}", id, e.what());
  }
}

std::string event_notice(std::int64_t match, std::int64_t seq, bool last,
                         const std::string& envelope) {
  std::string body = std::to_string(match) + " " + std::to_string(seq) + (last ? " 1 " : " 0 ");
  if (body.size() + envelope.size() <= store::Store::kMaxNoticeBody) body += envelope;
  return body;
}

void forward_command(store::Store& store, std::int64_t id, const std::string& type,
                     const api::json& payload) {
  static std::atomic<std::uint64_t> sent{0};  // with the server's id, each command's own
  const std::string command = store.server_id() + "/" + std::to_string(++sent);
  const std::string body = api::dump_json(
      api::json{{"id", command}, {"match", id}, {"type", type}, {"payload", payload}});
  store.send_notice("command", body);  // std::invalid_argument when too large (the caller's 413)
}

}  // namespace pingpong::service
