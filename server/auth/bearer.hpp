// The coach token's check, shared by the REST router (server/http/) and the WebSocket sessions
// (server/ws/): `Authorization: Bearer <token>` parsed as RFC 6750 §2.1 says (the scheme in any
// case, RFC 9110 §11.1; one or more spaces; a b64token) and the token compared in constant time.
// No dependency but the standard library, so both sides include it without including each other.
#pragma once

#include <optional>
#include <string_view>

namespace pingpong::auth {

// What an Authorization header says about the coach token.
enum class Bearer {
  kNone,       // no Authorization header
  kMalformed,  // not "Bearer" 1*SP b64token (another scheme, no token, spaces inside it, …)
  kWrong,      // a well-formed bearer token that is not the coach token
  kRight,      // the coach token
};

// True when `given` is `expected`. The time taken depends on the lengths only, never on where
// the two differ: every byte of `expected` is looked at. An empty `expected` (no coach token
// configured) matches nothing.
bool same_token(std::string_view given, std::string_view expected);

// The token of an Authorization field value ("Bearer abc", "bearer   abc"), or nullopt when the
// value is not a bearer credential. Leading and trailing spaces and tabs of the value (optional
// whitespace around an HTTP field value) are ignored.
std::optional<std::string_view> bearer_token(std::string_view authorization);

// The check of an Authorization header: `authorization` is the field's value, nullopt when the
// request has none; `expected` the coach token.
Bearer check_bearer(std::optional<std::string_view> authorization, std::string_view expected);

}  // namespace pingpong::auth
