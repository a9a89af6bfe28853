// The strong entity tag (RFC 9110 §8.8.3) of a settings representation: the hash of its JSON.
//
// Derived from the content rather than a version counter: nothing new to store (no schema
// change), the same settings read back after a restart carry the same tag, and a change that
// the representation shows (a parameter, an objective, the objectives' `updated_at`) always
// changes it. The cost is one compact dump and FNV-1a over a few hundred bytes per request.
#pragma once

#include <string>

#include "server/api/json_util.hpp"

namespace pingpong::service {

// "\"<16 hex digits>\"" (quotes included, as the ETag field carries it): FNV-1a 64 over
// api::dump_json(representation), the very bytes the answer's body is made of (object members in
// the order the representation keeps them, which is deterministic for the settings' JSON). Not
// a secret and not against an adversary: it only tells one state of one resource from the next.
std::string etag_of(const api::json& representation);

}  // namespace pingpong::service
