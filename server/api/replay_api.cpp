#include "server/api/replay_api.hpp"

#include <charconv>

namespace pingpong::api {

json encode_event_page(const store::EventPage& page) {
  json events = json::array();
  for (const store::EventRecord& part : page.records) {
    // Written by the match service from the envelopes it sent: a failure is a corrupt row.
    json envelopes = json::parse(part.envelopes);
    std::int64_t seq = part.first_seq;
    for (json& e : envelopes) {
      if (seq > page.after_seq && seq <= page.last_seq) events.push_back(std::move(e));
      ++seq;
    }
  }
  json next = page.next_page_token ? json(*page.next_page_token) : json(nullptr);
  return {{"events", std::move(events)}, {"next_page_token", std::move(next)}};
}

int decode_rally_index(const std::string& text) {
  int rally = -1;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), rally);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size() || rally < 0) {
    throw FieldError("rally", "must be a rally's index, an integer ≥ 0, got \"" + text + "\"");
  }
  return rally;
}

}  // namespace pingpong::api
