#include "server/service/peer_feed.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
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

// The last seq of match `id`'s stored stream (-1: none).
std::int64_t stored_last_seq(const store::Store& store, std::int64_t id) {
  std::int64_t last = -1;
  for (;;) {
    const store::EventPage page = store.list_events_after(id, last, kPage);
    if (page.last_seq > last) last = page.last_seq;
    if (!page.next_page_token) return last;
  }
}

}  // namespace

PeerFeed::PeerFeed(store::Store& store, hub::Hub* hub, Settings* settings, MatchService* matches)
    : store_(store), hub_(hub), settings_(settings), matches_(matches) {}

PeerFeed::~PeerFeed() { stop(); }

void PeerFeed::start() {
  if (!store_.shared() || thread_.joinable()) return;
  // The first feed before anything is announced as started: no notice after start() is missed.
  std::shared_ptr<store::NoticeFeed> first(store_.notice_feed());
  store_.on_leases_expired([this](const std::vector<std::int64_t>& ids) { end_expired(ids); });
  thread_ = std::thread([this, first] {
    std::shared_ptr<store::NoticeFeed> feed = first;
    while (!stop_) {
      if (!feed) {
        try {
          feed = store_.notice_feed();
          spdlog::info("peers: listening again");
          std::lock_guard lock(mutex_);
          // What was sent while no one listened: from the stored streams.
          for (auto& [id, next] : next_) catch_up(id);
        } catch (const std::exception& e) {
          spdlog::warn("peers: cannot listen: {}", e.what());
          for (int i = 0; i < 4 && !stop_; ++i) std::this_thread::sleep_for(kReconnect / 4);
        }
        continue;
      }
      try {
        for (const store::Notice& n : feed->wait(kWait)) {
          if (n.topic == "event") {
            on_event(n.body);
          } else if (n.topic == "settings") {
            if (settings_) settings_->reload();
          } else if (n.topic == "command") {
            on_command(n.body);
          }
        }
      } catch (const store::StoreError& e) {
        spdlog::warn("peers: {}", e.what());
        feed.reset();
      } catch (const std::exception& e) {
        spdlog::error("peers: {}", e.what());
      }
    }
  });
}

void PeerFeed::stop() {
  if (!thread_.joinable()) return;
  store_.on_leases_expired({});
  stop_ = true;
  thread_.join();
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
  std::string text;
  if (in.get() == ' ') std::getline(in, text, '\0');
  std::lock_guard lock(mutex_);
  auto it = next_.find(id);
  if (it == next_.end()) it = next_.emplace(id, seq).first;  // first heard of: from here on
  if (seq < it->second) return;                              // handed out already
  if (seq == it->second && !text.empty()) {
    deliver(id, seq, std::move(text), last != 0);
  } else {
    catch_up(id);  // a gap, or an envelope too large for a notice: the stored stream has it
  }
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
  if (last) {
    next_.erase(id);
    if (hub_) hub_->publish_last(id, message);
  } else {
    next_[id] = seq + 1;
    if (hub_) hub_->publish(id, message);
  }
}

// {"match", "type", "payload"}.
void PeerFeed::on_command(const std::string& body) {
  if (!matches_) return;
  try {
    const api::json command = api::json::parse(body);
    const std::int64_t id = command.at("match").get<std::int64_t>();
    if (!matches_->is_running(id)) return;  // another server's, or over
    const std::string type = command.at("type").get<std::string>();
    const int from = type == "set_objectives" ? matches_->set_objectives(id, command.at("payload"))
                                              : matches_->set_strategy(id, command.at("payload"));
    spdlog::info("match {}: {} from another server, from rally {}", id, type, from);
  } catch (const std::exception& e) {
    spdlog::warn("peers: a command not applied: {}", e.what());
  }
}

// The matches of a server whose lease expired: their streams end with a match_over (the Match
// as the sweep left it, aborted), stored after the last envelope stored or heard of, handed to
// this server's watchers and told to the others.
void PeerFeed::end_expired(const std::vector<std::int64_t>& matches) {
  for (const std::int64_t id : matches) {
    try {
      std::int64_t last = stored_last_seq(store_, id);
      {
        std::lock_guard lock(mutex_);
        if (auto it = next_.find(id); it != next_.end()) last = std::max(last, it->second - 1);
      }
      const std::int64_t seq = last + 1;
      std::string text = api::dump_json(api::event_message(
          "match_over", id, static_cast<std::uint64_t>(seq), match_payload(store_, id)));
      store::EventRecord part;
      part.first_seq = seq;
      part.last_seq = seq;
      part.envelopes = "[" + text + "]";
      store_.append_events(id, part);
      std::string body = std::to_string(id) + " " + std::to_string(seq) + " 1 ";
      if (body.size() + text.size() <= store::Store::kMaxNoticeBody) body += text;
      store_.send_notice("event", body);
      std::lock_guard lock(mutex_);
      next_[id] = seq;
      deliver(id, seq, std::move(text), true);
      spdlog::warn("match {}: its server's lease expired: aborted, its stream ended", id);
    } catch (const std::exception& e) {
      spdlog::error("match {}: cannot end its stream after its server's lease: {}", id, e.what());
    }
  }
}

void forward_command(store::Store& store, std::int64_t id, const std::string& type,
                     const api::json& payload) {
  const std::string body =
      api::dump_json(api::json{{"match", id}, {"type", type}, {"payload", payload}});
  store.send_notice("command", body);  // std::invalid_argument when too large (the caller's 413)
}

}  // namespace pingpong::service
