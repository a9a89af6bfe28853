// Opponent profiles by name or from JSON (custom profiles, issue 5).
#pragma once

#include "engine/match/opponent.hpp"
#include "server/api/json_util.hpp"

namespace pingpong::api {

// The built-in profiles' names (the OpenAPI document's enum).
inline constexpr std::string_view kOpponentProfiles[] = {"beginner", "intermediate", "advanced"};

// "beginner", "intermediate", "advanced", or a JSON object: a full custom profile, or
// {"base_profile": NAME, …} overriding some fields of a built-in one. Errors name the field.
match::OpponentProfile decode_opponent(const json& value, const std::string& field = "opponent");
json encode_opponent(const match::OpponentProfile& profile);

}  // namespace pingpong::api
