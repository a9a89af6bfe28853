// The replay's JSON (issue 18): a page of a match's stored event stream (store/event_rows.hpp)
// as GET /api/matches/{id}/events answers it, and its "rally" query parameter.
#pragma once

#include <string>

#include "server/api/json_util.hpp"
#include "server/store/event_rows.hpp"

namespace pingpong::api {

// {"events": [envelope, …], "next_page_token": string | null}: the envelopes of the page's
// parts with after_seq < seq ≤ last_seq, oldest first, each as the watchers got it.
json encode_event_page(const store::EventPage& page);

// The "rally" parameter: a rally's index, an integer ≥ 0. FieldError("rally", …) otherwise.
int decode_rally_index(const std::string& text);

}  // namespace pingpong::api
