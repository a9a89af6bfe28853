// Training: the drill (docs/drills.md, server/api/drill_api.cpp), the TrainingRequest
// (server/service/requests.cpp), the stored session and its balls (server/store).
#include "server/http/schemas/schemas.hpp"

namespace pingpong::http::schemas {

namespace {

using api::json;

const char* const kTraining = R"json({
  "DrillBall": {"type": "object", "required": ["placement", "speed"], "additionalProperties": false,
    "description": "one ball program of a drill",
    "properties": {"placement": {"$ref": "#/components/schemas/Vec2", "description": "the bounce point on the robot's half [m]"},
      "placement_spread": {"oneOf": [{"type": "number", "minimum": 0, "maximum": 1}, {"$ref": "#/components/schemas/Vec2"}],
        "description": "[m], one for both axes or per axis"},
      "speed": {"type": "number", "minimum": 0.5, "maximum": 30},
      "speed_spread": {"type": "number", "minimum": 0, "maximum": 10, "default": 0},
      "spin": {"type": "string", "enum": "@spin_kind"},
      "spin_amount": {"type": "number", "minimum": -500, "maximum": 500, "default": 10},
      "spin_spread": {"type": "number", "minimum": 0, "maximum": 200, "default": 0},
      "interval": {"type": "number", "minimum": 0.5, "maximum": 60, "default": 1.5},
      "repeat": {"type": "integer", "minimum": 1, "maximum": 1000, "default": 1}}},
  "Drill": {"type": "object", "required": ["balls"], "additionalProperties": false,
    "description": "as `pingpong train --drill` (docs/drills.md)",
    "properties": {"name": {"type": "string", "maxLength": 100},
      "feeder": {"$ref": "#/components/schemas/Vec3"},
      "balls": {"type": "array", "items": {"$ref": "#/components/schemas/DrillBall"}}}},
  "TrainingRequest": {"type": "object", "required": ["drill", "strategy"], "additionalProperties": false,
    "properties": {"drill": {"$ref": "#/components/schemas/Drill"},
      "strategy": {"type": "string", "enum": "@strategy"},
      "params": {"$ref": "#/components/schemas/StrategyParams"},
      "seed": {"type": "integer", "minimum": 0},
      "preset": {"type": "string", "enum": "@preset", "default": "default"},
      "robot": {"$ref": "#/components/schemas/RobotChoice", "description": "default \"wrist\""},
      "sensing": {"$ref": "#/components/schemas/Sensing"},
      "camera": {"$ref": "#/components/schemas/CameraRequest"}}},
  "DrillAim": {"type": "object", "required": ["bounce_point", "speed", "spin"], "additionalProperties": false,
    "properties": {"bounce_point": {"$ref": "#/components/schemas/Vec2"},
      "speed": {"type": "number"}, "spin": {"$ref": "#/components/schemas/Vec3"}}},
  "SessionBall": {"type": "object", "additionalProperties": false,
    "description": "a ball of a training session (as `pingpong train --json`'s)",
    "required": ["index", "ball", "repetition", "time", "fed", "aim", "feasible", "hit", "returned",
      "target", "racket_angles", "frames", "plans", "estimate_error"],
    "properties": {"index": {"type": "integer", "minimum": 0}, "ball": {"type": "integer", "minimum": 0},
      "repetition": {"type": "integer", "minimum": 0}, "time": {"type": "number", "description": "[s]"},
      "fed": {"type": "boolean"},
      "aim": {"$ref": "#/components/schemas/DrillAim"},
      "feasible": {"type": "boolean"}, "hit": {"type": "boolean"}, "returned": {"type": "boolean"},
      "target": {"$ref": "#/components/schemas/Vec2"},
      "racket_angles": {"$ref": "#/components/schemas/Vec2", "description": "the played strike's planned face [rad]; [0, 0] when none was played"},
      "frames": {"type": "integer", "minimum": 0}, "plans": {"type": "integer", "minimum": 0},
      "estimate_error": {"$ref": "#/components/schemas/EstimateError"},
      "landing": {"$ref": "#/components/schemas/Vec2", "description": "only for a hit that came down (not for one that stayed in the net)"},
      "error": {"type": "number", "description": "only with a landing: its distance from the target [m]"},
      "reason": {"type": "string", "description": "only when there is one"}}},
  "TrainingBallList": {"type": "object", "required": ["balls", "next_page_token"], "additionalProperties": false,
    "properties": {"balls": {"type": "array", "items": {"$ref": "#/components/schemas/TrainingBall"}},
      "next_page_token": {"type": ["string", "null"]}}},
  "TrainingSession": {"type": "object", "additionalProperties": false,
    "description": "a training session as stored (in the list: without its balls); the results are null while it runs",
    "required": ["id", "status", "drill", "strategy", "params", "seed", "preset", "robot", "sensing",
      "camera", "started_at", "finished_at", "fed", "returned", "return_rate", "mean_error",
      "median_error", "p90_error", "median_estimate_error", "landing_map"],
    "properties": {"id": {"type": "integer", "minimum": 1},
      "status": {"type": "string", "enum": "@session_status"},
      "drill": {"$ref": "#/components/schemas/Drill", "description": "the request's drill as given"},
      "strategy": {"type": "string"}, "params": {"$ref": "#/components/schemas/StrategyParams"},
      "seed": {"type": "integer", "minimum": 0}, "preset": {"type": "string", "enum": "@preset"},
      "robot": {"$ref": "#/components/schemas/Robot"},
      "sensing": {"type": "string", "enum": "@sensing"},
      "camera": {"$ref": "#/components/schemas/Camera"},
      "started_at": {"type": "string", "format": "date-time"},
      "finished_at": {"type": ["string", "null"], "format": "date-time"},
      "fed": {"type": ["integer", "null"], "minimum": 0}, "returned": {"type": ["integer", "null"], "minimum": 0},
      "return_rate": {"type": ["number", "null"]}, "mean_error": {"type": ["number", "null"]},
      "median_error": {"type": ["number", "null"]}, "p90_error": {"type": ["number", "null"]},
      "median_estimate_error": {"$ref": "#/components/schemas/EstimateError"},
      "landing_map": {"type": ["array", "null"], "items": {"type": "array", "items": {"type": "integer", "minimum": 0}},
        "description": "counts, rows net→end line, columns −x→+x"}}},
  "TrainingSessionList": {"type": "object", "required": ["training_sessions", "next_page_token"],
    "additionalProperties": false,
    "properties": {"training_sessions": {"type": "array", "items": {"$ref": "#/components/schemas/TrainingSession"}},
      "next_page_token": {"type": ["string", "null"]}}}
})json";


}  // namespace

void add_training(json& out) {
  out.update(json::parse(kTraining));
  out["TrainingBall"] = extended(
      out["SessionBall"],
      {{"evaluations", {{"type", "integer"}, {"minimum", 0}, {"description", "the cost evaluations of its plan"}}}},
      "a ball of GET /api/training-sessions/{id}/balls: a session's ball with the evaluations of its plan");
  out["TrainingSessionDetail"] = extended(
      out["TrainingSession"],
      {{"balls", {{"type", "array"}, {"items", {{"$ref", "#/components/schemas/SessionBall"}}},
                  {"description", "[] while it runs: its balls are stored when it ends"}}}},
      "a training session with its balls");
}

}  // namespace pingpong::http::schemas
