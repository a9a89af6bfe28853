// Training drills as JSON: the drill a coach programs, and its session's results.
#pragma once

#include "engine/match/drill.hpp"
#include "server/api/json_util.hpp"

namespace pingpong::api {

// {"name", "feeder": [x, y, z], "balls": [{"placement": [x, y], "placement_spread": [sx, sy],
//  "speed", "speed_spread", "spin": "topspin"|"backspin"|"sidespin"|"flat", "spin_amount",
//  "spin_spread", "interval", "repeat"}, …]}. Errors name the field.
match::Drill decode_drill(const json& value);
json encode_drill_result(const match::Drill& drill, const match::DrillResult& result);

}  // namespace pingpong::api
