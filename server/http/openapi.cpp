// The OpenAPI 3.1 document: paths from the route table (router.hpp), so the two cannot
// disagree; the schemas of docs/api.md's objects below.
#include <string>

#include "server/http/problem.hpp"
#include "server/http/router.hpp"

namespace pingpong::http {

namespace {

using api::json;

// docs/api.md's objects. Loose where the object is another command's (plan, simulate, drill):
// those are documented in README.md and validated by the same decoders as the CLI.
const char* const kSchemas = R"json({
  "Problem": {"type": "object", "required": ["type", "title", "status", "detail"],
    "properties": {"type": {"type": "string"}, "title": {"type": "string"},
      "status": {"type": "integer"}, "detail": {"type": "string"},
      "field": {"type": "string", "description": "the request member at fault, as a path"}}},
  "Health": {"type": "object", "required": ["status", "version", "uptime", "database", "matches_running"],
    "properties": {"status": {"type": "string"}, "version": {"type": "string"},
      "uptime": {"type": "number", "description": "seconds since start"},
      "database": {"type": "string"}, "matches_running": {"type": "integer"}}},
  "OpenApiDocument": {"type": "object", "description": "an OpenAPI 3.1 document"},
  "Vec3": {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3},
  "Vec2": {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2},
  "BallState": {"type": "object", "required": ["position", "velocity"],
    "properties": {"position": {"$ref": "#/components/schemas/Vec3"},
      "velocity": {"$ref": "#/components/schemas/Vec3"}, "spin": {"$ref": "#/components/schemas/Vec3"}}},
  "Objective": {"type": "object", "required": ["quantity", "weight"],
    "properties": {"quantity": {"type": "string", "enum": ["landing_speed", "landing_vy",
        "landing_vz", "spin", "spin_x", "spin_y", "spin_z", "spin_xy", "max_height",
        "net_clearance", "flight_time", "sensitivity"]},
      "goal": {"type": "string", "enum": ["max", "min"], "default": "max"},
      "weight": {"type": "number", "minimum": 0, "maximum": 100}}},
  "RobotAxis": {"type": "object", "additionalProperties": false,
    "description": "one rotary axis of the wrist (MODEL.md §8); absent members keep the base's",
    "properties": {"limit": {"type": "number", "exclusiveMinimum": 0, "maximum": 1.3962634015954636,
        "description": "|angle| ≤ limit [rad] (at most 80°; the wrist's: 30°)"},
      "max_rate": {"type": "number", "exclusiveMinimum": 0, "maximum": 100, "description": "[rad/s]"},
      "max_acceleration": {"type": "number", "exclusiveMinimum": 0, "maximum": 10000,
        "description": "[rad/s²]"},
      "error": {"type": "number", "minimum": 0, "maximum": 0.1,
        "description": "σ of the executed angle [rad]"}}},
  "RobotDescription": {"type": "object", "required": ["base"], "additionalProperties": false,
    "description": "a named robot with overrides (docs/robot.md); SI units, radians",
    "properties": {"base": {"type": "string", "enum": ["paper", "wrist"]},
      "name": {"type": "string", "minLength": 1, "maxLength": 64, "default": "custom",
        "description": "a named robot's name only for that very robot"},
      "workspace": {"type": "object", "additionalProperties": false,
        "description": "the racket centre's travel [m]: lower < upper, upper y ≤ 0, lower z ≥ 0, each |coordinate| ≤ 5",
        "properties": {"lower": {"$ref": "#/components/schemas/Vec3"},
          "upper": {"$ref": "#/components/schemas/Vec3"}}},
      "max_velocity": {"$ref": "#/components/schemas/Vec3", "description": "per axis, in (0, 20] m/s"},
      "max_acceleration": {"$ref": "#/components/schemas/Vec3", "description": "per axis, in (0, 400] m/s²"},
      "ready": {"$ref": "#/components/schemas/Vec3", "description": "the ready pose, inside the workspace [m]"},
      "wrist": {"type": "object", "additionalProperties": false,
        "description": "only with \"base\": \"wrist\"",
        "properties": {"yaw": {"$ref": "#/components/schemas/RobotAxis"},
          "pitch": {"$ref": "#/components/schemas/RobotAxis"},
          "settle_time": {"type": "number", "minimum": 0, "maximum": 0.2,
            "description": "at rest at the strike angles this long before the strike [s]"}}}}},
  "RobotChoice": {"oneOf": [{"type": "string", "enum": ["paper", "wrist"]},
                            {"$ref": "#/components/schemas/RobotDescription"}]},
  "Robot": {"type": "object", "description": "a robot's full description (every member given; valid as a RobotDescription)",
    "required": ["name", "base", "workspace", "max_velocity", "max_acceleration", "ready"],
    "properties": {"name": {"type": "string"}, "base": {"type": "string", "enum": ["paper", "wrist"]},
      "workspace": {"type": "object", "properties": {"lower": {"$ref": "#/components/schemas/Vec3"},
        "upper": {"$ref": "#/components/schemas/Vec3"}}},
      "max_velocity": {"$ref": "#/components/schemas/Vec3"},
      "max_acceleration": {"$ref": "#/components/schemas/Vec3"},
      "ready": {"$ref": "#/components/schemas/Vec3"},
      "wrist": {"type": "object", "description": "with a wrist only",
        "properties": {"yaw": {"$ref": "#/components/schemas/RobotAxis"},
          "pitch": {"$ref": "#/components/schemas/RobotAxis"}, "settle_time": {"type": "number"}}}}},
  "RobotList": {"type": "object", "required": ["robots", "defaults"],
    "properties": {"robots": {"type": "array", "items": {"$ref": "#/components/schemas/Robot"}},
      "defaults": {"type": "object", "description": "the robot each request uses without a \"robot\"",
        "properties": {"plan": {"type": "string"}, "match": {"type": "string"},
          "training": {"type": "string"}}}}},
  "RacketState": {"type": "object", "required": ["position"], "additionalProperties": false,
    "description": "the racket now (MODEL.md §6 rule 5)",
    "properties": {"position": {"$ref": "#/components/schemas/Vec3"},
      "velocity": {"$ref": "#/components/schemas/Vec3"},
      "lead_time": {"type": "number", "minimum": 0, "maximum": 10},
      "angles": {"$ref": "#/components/schemas/Vec2",
        "description": "the wrist's [ψ, θ] at rest [rad] (default [0, 0]; only [0, 0] for a robot without a wrist)"}}},
  "PlanRequest": {"type": "object", "required": ["ball", "target"],
    "description": "the `pingpong plan` request (README.md)",
    "properties": {"ball": {"$ref": "#/components/schemas/BallState"},
      "target": {"$ref": "#/components/schemas/Vec2"},
      "objectives": {"type": "array", "items": {"$ref": "#/components/schemas/Objective"}},
      "planner": {"type": "object"}, "racket": {"$ref": "#/components/schemas/RacketState"},
      "robot": {"$ref": "#/components/schemas/RobotChoice", "description": "default \"paper\""},
      "compensate": {"type": "boolean"}, "serve": {"type": "boolean"}}},
  "PlanAnswer": {"type": "object", "description": "the `pingpong plan` answer (README.md)",
    "properties": {"feasible": {"type": "boolean"}, "target_valid": {"type": "boolean"},
      "reason": {"type": "string"},
      "strike": {"type": "object", "properties": {"time": {"type": "number"},
        "racket_velocity": {"$ref": "#/components/schemas/Vec3"},
        "racket_angles": {"$ref": "#/components/schemas/Vec2", "description": "[ψ, θ] [rad]; [0, 0] without a wrist"},
        "racket_normal": {"$ref": "#/components/schemas/Vec3", "description": "n(ψ, θ); [0, 1, 0] without a wrist"},
        "position": {"$ref": "#/components/schemas/Vec3"}}},
      "predicted": {"type": "object"},
      "motion": {"type": "object", "description": "with a racket state: the robot's motion, sampled",
        "properties": {"strike_time": {"type": "number"}, "stop_time": {"type": "number"},
          "ready_time": {"type": "number"}, "times": {"type": "array", "items": {"type": "number"}},
          "position": {"type": "array", "items": {"$ref": "#/components/schemas/Vec3"}},
          "velocity": {"type": "array", "items": {"$ref": "#/components/schemas/Vec3"}},
          "acceleration": {"type": "array", "items": {"$ref": "#/components/schemas/Vec3"}},
          "angles": {"type": "array", "items": {"$ref": "#/components/schemas/Vec2"}, "description": "[ψ, θ] [rad]"},
          "angular_velocity": {"type": "array", "items": {"$ref": "#/components/schemas/Vec2"}, "description": "[rad/s]"}}},
      "robot_limit": {"type": "object", "properties": {
        "axis": {"type": ["string", "null"], "enum": ["x", "y", "z", "yaw", "pitch", null]},
        "limit": {"type": "string", "enum": ["none", "velocity", "acceleration", "workspace", "time"]},
        "violation": {"type": "number"}}},
      "error": {"type": "number"}, "cost": {"type": "number"}, "objectives": {"type": "array"},
      "search_window": {"type": "array"}, "preset": {"type": "string"},
      "robot": {"type": "string", "description": "the robot's name"},
      "evaluations": {"type": "integer"}, "elapsed_us": {"type": "number"}}},
  "SimulateRequest": {"type": "object", "required": ["ball"],
    "description": "the `pingpong simulate` request (README.md)",
    "properties": {"ball": {"$ref": "#/components/schemas/BallState"},
      "model": {"type": "string", "enum": ["planner", "world"]}, "duration": {"type": "number"},
      "times": {"type": "array", "items": {"type": "number"}}, "world": {"type": "object"},
      "table_contact": {"type": "object"}}},
  "SimulateAnswer": {"type": "object", "required": ["states", "events", "end_time"],
    "properties": {"states": {"type": "array", "items": {"type": "object"}},
      "events": {"type": "array", "items": {"type": "object"}}, "end_time": {"type": "number"}}},
  "StrategyParameter": {"type": "object", "required": ["name", "description", "default", "min", "max", "unit"],
    "properties": {"name": {"type": "string"}, "description": {"type": "string"},
      "default": {"type": "number"}, "min": {"type": "number"}, "max": {"type": "number"},
      "unit": {"type": "string"}}},
  "Strategy": {"type": "object", "required": ["name", "description", "parameters", "config"],
    "properties": {"name": {"type": "string"}, "description": {"type": "string"},
      "parameters": {"type": "array", "items": {"$ref": "#/components/schemas/StrategyParameter"}},
      "config": {"type": "object", "additionalProperties": {"type": "number"}}}},
  "StrategyList": {"type": "object", "required": ["strategies"],
    "properties": {"strategies": {"type": "array", "items": {"$ref": "#/components/schemas/Strategy"}}}},
  "StrategyConfig": {"type": "object", "required": ["params"],
    "properties": {"params": {"type": "object", "additionalProperties": {"type": "number"}}}},
  "Objectives": {"type": "object", "required": ["objectives", "updated_at"],
    "properties": {"objectives": {"type": "array", "items": {"$ref": "#/components/schemas/Objective"}},
      "updated_at": {"type": ["string", "null"], "format": "date-time"}}},
  "ObjectivesRequest": {"type": "object", "required": ["objectives"],
    "properties": {"objectives": {"type": "array", "maxItems": 16,
      "items": {"$ref": "#/components/schemas/Objective"}}}},
  "MatchRequest": {"type": "object", "required": ["strategy", "opponent"],
    "properties": {"strategy": {"type": "string"}, "params": {"type": "object"},
      "opponent": {"oneOf": [{"type": "string", "enum": ["beginner", "intermediate", "advanced"]},
                             {"type": "object", "description": "a custom opponent profile"}]},
      "best_of": {"type": "integer", "enum": [1, 3, 5, 7], "default": 5},
      "seed": {"type": "integer", "minimum": 0},
      "pace": {"type": "string", "enum": ["fast", "realtime"], "default": "fast"},
      "preset": {"type": "string", "enum": ["default", "paper"], "default": "default"},
      "robot": {"$ref": "#/components/schemas/RobotChoice", "description": "default \"wrist\""},
      "sensing": {"$ref": "#/components/schemas/Sensing"},
      "camera": {"$ref": "#/components/schemas/CameraRequest"}}},
  "Sensing": {"type": "string", "enum": ["camera", "state"], "default": "camera",
    "description": "how the robot senses the incoming ball (MODEL.md §9): camera frames and a ball filter, or its state (position, velocity, spin) read directly with noise"},
  "CameraRequest": {"type": "object", "additionalProperties": false,
    "description": "the robot's cameras, only with \"sensing\": \"camera\"; each member optional (the defaults); refused with the field named (\"camera.hz\") outside the engine's limits",
    "properties": {"hz": {"type": "number", "exclusiveMinimum": 0, "maximum": 1000, "default": 200, "description": "frames per second [Hz]"},
      "sigma": {"type": "number", "minimum": 0, "maximum": 0.05, "default": 0.002, "description": "position error per axis, 1 sd [m]"},
      "latency": {"type": "number", "minimum": 0, "maximum": 0.2, "default": 0.010, "description": "from taking a frame to the robot having it [s]"}}},
  "Camera": {"type": ["object", "null"], "description": "the cameras played with; null in state sensing",
    "properties": {"hz": {"type": "number"}, "sigma": {"type": "number"}, "latency": {"type": "number"}}},
  "EstimateError": {"type": ["object", "null"],
    "description": "the robot's estimate of the ball at the strike against the truth (norms); null without a committed plan (or stored before the eyes)",
    "properties": {"position": {"type": "number", "description": "[m]"},
      "velocity": {"type": "number", "description": "[m/s]"}, "spin": {"type": "number", "description": "[rad/s]"}}},
  "RobotLosses": {"type": ["object", "null"],
    "description": "the robot's rally points lost by cause (serves not counted); null until the match is over",
    "properties": {"infeasible": {"type": "integer", "description": "no feasible plan"},
      "missed": {"type": "integer", "description": "the racket missed the ball (robot_miss, double_bounce)"},
      "out": {"type": "integer", "description": "off the table or on its own half"},
      "net": {"type": "integer"}}},
  "Frame": {"type": "object", "description": "a camera frame (the WebSocket ball_incoming event's frames, docs/api.md): when it was taken [s from the sender's strike] and the measured centre [m]",
    "properties": {"t": {"type": "number"}, "p": {"$ref": "#/components/schemas/Vec3"}}},
  "TrackPoint": {"type": "object", "description": "the ball filter's estimate after a frame (ball_incoming's track): position and its per-axis standard deviation [m]",
    "properties": {"t": {"type": "number"}, "p": {"$ref": "#/components/schemas/Vec3"}, "sd": {"$ref": "#/components/schemas/Vec3"}}},
  "Score": {"type": "array", "items": {"type": "integer"}, "minItems": 2, "maxItems": 2},
  "Match": {"type": "object", "required": ["id", "status", "strategy", "opponent", "best_of", "seed"],
    "properties": {"id": {"type": "integer"},
      "status": {"type": "string", "enum": ["running", "finished", "stopped", "aborted"]},
      "strategy": {"type": "string"}, "params": {"type": "object"}, "opponent": {"type": "string"},
      "best_of": {"type": "integer"}, "seed": {"type": "integer"}, "pace": {"type": "string"},
      "preset": {"type": "string"}, "robot": {"$ref": "#/components/schemas/Robot"},
      "sensing": {"type": "string", "enum": ["camera", "state"], "description": "matches stored before the eyes: state"},
      "camera": {"$ref": "#/components/schemas/Camera"},
      "started_at": {"type": "string", "format": "date-time"},
      "finished_at": {"type": ["string", "null"], "format": "date-time"},
      "winner": {"type": ["string", "null"], "enum": ["robot", "opponent", null]},
      "games": {"type": "array", "items": {"$ref": "#/components/schemas/Score"}},
      "score": {"$ref": "#/components/schemas/Score"}, "rallies": {"type": "integer"},
      "robot_strikes": {"type": "integer"}, "robot_returns_on_table": {"type": "integer"},
      "mean_landing_error": {"type": ["number", "null"]},
      "robot_losses": {"$ref": "#/components/schemas/RobotLosses"},
      "median_estimate_error": {"allOf": [{"$ref": "#/components/schemas/EstimateError"}],
        "description": "medians over the robot's committed rally strikes; null until the match is over"},
      "median_plans": {"type": ["number", "null"], "description": "plans per rally strike, median; null until over"},
      "event_hash": {"type": ["string", "null"], "description": "64-bit hash in hex"}}},
  "MatchDetail": {"allOf": [{"$ref": "#/components/schemas/Match"}, {"type": "object",
    "properties": {"games_detail": {"type": "array", "items": {"type": "object",
      "properties": {"index": {"type": "integer"}, "score": {"$ref": "#/components/schemas/Score"}}}}}}]},
  "MatchList": {"type": "object", "required": ["matches", "next_page_token"],
    "properties": {"matches": {"type": "array", "items": {"$ref": "#/components/schemas/Match"}},
      "next_page_token": {"type": ["string", "null"]}}},
  "Strike": {"type": "object", "description": "a robot strike (docs/api.md)",
    "properties": {"index": {"type": "integer"}, "serve": {"type": "boolean"},
      "incoming": {"type": "object"}, "target": {"$ref": "#/components/schemas/Vec2"},
      "objectives": {"type": "array", "items": {"$ref": "#/components/schemas/Objective"}},
      "feasible": {"type": "boolean"}, "reason": {"type": ["string", "null"]},
      "time": {"type": "number"}, "racket_velocity": {"$ref": "#/components/schemas/Vec3"},
      "racket_angles": {"$ref": "#/components/schemas/Vec2", "description": "the planned [ψ, θ] [rad]"},
      "predicted_landing": {"type": ["array", "null"]}, "world_landing": {"type": ["array", "null"]},
      "error": {"type": ["number", "null"]}, "predicted_error": {"type": ["number", "null"]},
      "cost": {"type": ["number", "null"]}, "evaluations": {"type": "integer"},
      "plan_time": {"type": "number"}, "replanned": {"type": "boolean"},
      "frames": {"type": "integer", "description": "camera frames behind the estimate it struck from (0 in state sensing)"},
      "plans": {"type": "integer", "description": "plans made for it"},
      "estimate_error": {"$ref": "#/components/schemas/EstimateError"},
      "hit": {"type": ["boolean", "null"]},
      "miss": {"type": ["string", "null"]}, "on_opponent_half": {"type": ["boolean", "null"]}}},
  "Rally": {"type": "object",
    "properties": {"index": {"type": "integer"}, "game": {"type": "integer"},
      "server": {"type": "string", "enum": ["robot", "opponent"]}, "winner": {"type": "string"},
      "reason": {"type": "string"}, "detail": {"type": "string"},
      "score": {"$ref": "#/components/schemas/Score"},
      "strategy": {"type": "string", "description": "the strategy that played the rally (set_strategy may change it mid-match)"},
      "params": {"type": "object", "description": "that strategy's parameters"},
      "objectives": {"type": ["array", "null"], "items": {"$ref": "#/components/schemas/Objective"},
        "description": "the coach's objectives it was played with; null for a rally stored before they were recorded"},
      "strikes": {"type": "array", "items": {"$ref": "#/components/schemas/Strike"}}}},
  "RallyList": {"type": "object", "required": ["rallies", "next_page_token"],
    "properties": {"rallies": {"type": "array", "items": {"$ref": "#/components/schemas/Rally"}},
      "next_page_token": {"type": ["string", "null"]}}},
  "NullableVec2": {"type": ["array", "null"], "items": {"type": "number"}, "minItems": 2, "maxItems": 2},
  "MatchStrike": {"type": "object", "additionalProperties": false,
    "description": "a robot strike of GET /api/matches/{id}/strikes: the Rally's Strike with its rally and game",
    "required": ["rally", "game", "index", "serve", "incoming", "target", "objectives", "feasible",
      "reason", "time", "racket_velocity", "racket_angles", "predicted_landing", "world_landing",
      "error", "predicted_error", "cost", "evaluations", "plan_time", "replanned", "frames",
      "plans", "estimate_error", "hit", "miss", "on_opponent_half"],
    "properties": {"rally": {"type": "integer", "minimum": 0, "description": "the rally's index in the match"},
      "game": {"type": "integer", "minimum": 0, "description": "the game it was played in"},
      "index": {"type": "integer", "minimum": 0, "description": "the robot's strikes before it in the rally, its serve included"},
      "serve": {"type": "boolean"},
      "incoming": {"type": "object", "required": ["observed", "truth", "lead_time"],
        "properties": {"observed": {"oneOf": [{"$ref": "#/components/schemas/BallState"}, {"type": "null"}],
            "description": "the estimate it struck from (just after the bounce)"},
          "truth": {"oneOf": [{"$ref": "#/components/schemas/BallState"}, {"type": "null"}]},
          "lead_time": {"type": "number", "description": "[s]"}}},
      "target": {"$ref": "#/components/schemas/Vec2"},
      "objectives": {"type": "array", "items": {"$ref": "#/components/schemas/Objective"}},
      "feasible": {"type": "boolean"}, "reason": {"type": ["string", "null"]},
      "time": {"type": "number", "description": "T, s after the bounce"},
      "racket_velocity": {"$ref": "#/components/schemas/Vec3"},
      "racket_angles": {"$ref": "#/components/schemas/Vec2", "description": "the planned [ψ, θ] [rad]"},
      "predicted_landing": {"$ref": "#/components/schemas/NullableVec2"},
      "world_landing": {"$ref": "#/components/schemas/NullableVec2"},
      "error": {"type": ["number", "null"], "description": "|world landing − target| [m]"},
      "predicted_error": {"type": ["number", "null"], "description": "[m]"},
      "cost": {"type": ["number", "null"]}, "evaluations": {"type": "integer"},
      "plan_time": {"type": "number", "description": "[s]"}, "replanned": {"type": "boolean"},
      "frames": {"type": "integer"}, "plans": {"type": "integer"},
      "estimate_error": {"$ref": "#/components/schemas/EstimateError"},
      "hit": {"type": ["boolean", "null"]},
      "miss": {"type": ["string", "null"], "enum": ["no_meeting", "bounced_first", "off_racket", "not_approaching", null]},
      "on_opponent_half": {"type": ["boolean", "null"]}}},
  "StrikeList": {"type": "object", "required": ["strikes", "next_page_token"],
    "properties": {"strikes": {"type": "array", "items": {"$ref": "#/components/schemas/MatchStrike"}},
      "next_page_token": {"type": ["string", "null"]}}},
  "TrainingBall": {"type": "object", "additionalProperties": false,
    "description": "a ball of a training session (as `pingpong train --json`'s, with the evaluations of its plan)",
    "required": ["index", "ball", "repetition", "time", "fed", "aim", "feasible", "hit", "returned",
      "target", "racket_angles", "frames", "plans", "estimate_error", "evaluations"],
    "properties": {"index": {"type": "integer"}, "ball": {"type": "integer"},
      "repetition": {"type": "integer"}, "time": {"type": "number", "description": "[s]"},
      "fed": {"type": "boolean"},
      "aim": {"type": "object", "required": ["bounce_point", "speed", "spin"],
        "properties": {"bounce_point": {"$ref": "#/components/schemas/Vec2"},
          "speed": {"type": "number"}, "spin": {"$ref": "#/components/schemas/Vec3"}}},
      "feasible": {"type": "boolean"}, "hit": {"type": "boolean"}, "returned": {"type": "boolean"},
      "target": {"$ref": "#/components/schemas/Vec2"},
      "racket_angles": {"$ref": "#/components/schemas/Vec2"},
      "frames": {"type": "integer"}, "plans": {"type": "integer"},
      "estimate_error": {"$ref": "#/components/schemas/EstimateError"},
      "landing": {"$ref": "#/components/schemas/Vec2", "description": "only for a hit"},
      "error": {"type": "number", "description": "only for a hit [m]"},
      "reason": {"type": "string", "description": "only when there is one"},
      "evaluations": {"type": "number"}}},
  "TrainingBallList": {"type": "object", "required": ["balls", "next_page_token"],
    "properties": {"balls": {"type": "array", "items": {"$ref": "#/components/schemas/TrainingBall"}},
      "next_page_token": {"type": ["string", "null"]}}},
  "TrainingRequest": {"type": "object", "required": ["drill", "strategy"],
    "properties": {"drill": {"type": "object", "description": "as `pingpong train --drill` (docs/drills.md)"},
      "strategy": {"type": "string"}, "params": {"type": "object"},
      "seed": {"type": "integer", "minimum": 0},
      "preset": {"type": "string", "enum": ["default", "paper"]},
      "robot": {"$ref": "#/components/schemas/RobotChoice", "description": "default \"wrist\""},
      "sensing": {"$ref": "#/components/schemas/Sensing"},
      "camera": {"$ref": "#/components/schemas/CameraRequest"}}},
  "TrainingSession": {"type": "object", "required": ["id", "status"],
    "properties": {"id": {"type": "integer"},
      "status": {"type": "string", "enum": ["running", "finished", "aborted"]},
      "drill": {"type": ["object", "string"]}, "strategy": {"type": "string"}, "params": {"type": "object"},
      "seed": {"type": "integer"}, "preset": {"type": "string"},
      "robot": {"$ref": "#/components/schemas/Robot"},
      "sensing": {"type": "string", "enum": ["camera", "state"]},
      "camera": {"$ref": "#/components/schemas/Camera"},
      "started_at": {"type": "string", "format": "date-time"},
      "finished_at": {"type": ["string", "null"], "format": "date-time"},
      "fed": {"type": ["integer", "null"]}, "returned": {"type": ["integer", "null"]},
      "return_rate": {"type": ["number", "null"]}, "mean_error": {"type": ["number", "null"]},
      "median_error": {"type": ["number", "null"]}, "p90_error": {"type": ["number", "null"]},
      "median_estimate_error": {"$ref": "#/components/schemas/EstimateError"},
      "landing_map": {"type": ["array", "null"]},
      "balls": {"type": "array", "items": {"type": "object"}}}},
  "TrainingSessionList": {"type": "object", "required": ["training_sessions", "next_page_token"],
    "properties": {"training_sessions": {"type": "array", "items": {"$ref": "#/components/schemas/TrainingSession"}},
      "next_page_token": {"type": ["string", "null"]}}},
  "Stats": {"type": "object",
    "properties": {"key": {"type": "string"}, "matches": {"type": "integer"},
      "finished": {"type": "integer"}, "wins": {"type": "integer"},
      "win_rate": {"type": ["number", "null"]}, "robot_strikes": {"type": "integer"},
      "returns_on_table": {"type": "integer"}, "return_rate": {"type": ["number", "null"]},
      "mean_landing_error": {"type": ["number", "null"]},
      "median_landing_error": {"type": ["number", "null"]},
      "rally_length_histogram": {"type": "array", "items": {"type": "object",
        "properties": {"strikes": {"type": "integer"}, "rallies": {"type": "integer"}}}},
      "landing_heatmap": {"type": "object"}}},
  "StatsAnswer": {"type": "object",
    "properties": {"by_strategy": {"type": "array", "items": {"$ref": "#/components/schemas/Stats"}},
      "by_opponent": {"type": "array", "items": {"$ref": "#/components/schemas/Stats"}}}}
})json";

json problem_response(int status) {
  json r;
  r["description"] = std::string(status_title(status));
  r["content"]["application/problem+json"]["schema"]["$ref"] = "#/components/schemas/Problem";
  return r;
}

json with_retry_after(json response) {
  response["headers"]["Retry-After"] = {
      {"description", "whole seconds to wait before trying again"},
      {"schema", {{"type", "integer"}, {"minimum", 1}}}};
  return response;
}

// The settings' conditional requests (issue 18, preconditions.hpp).
json precondition_parameter(bhttp::verb method) {
  if (method == bhttp::verb::get) {
    return {{"name", "If-None-Match"},
            {"in", "header"},
            {"required", false},
            {"description",
             "entity tags (or *): 304 without a body when the current ETag is "
             "among them"},
            {"schema", {{"type", "string"}}}};
  }
  return {{"name", "If-Match"},
          {"in", "header"},
          {"required", false},
          {"description",
           "optional precondition: the ETag of the settings as last read (a list, "
           "or *); 412 when they have changed since. Without it the change is "
           "made unconditionally"},
          {"schema", {{"type", "string"}}}};
}

void add_etag_responses(bhttp::verb method, json& responses) {
  json& ok = responses["200"];
  ok["headers"]["ETag"] = {{"description", "strong entity tag of the settings returned"},
                           {"schema", {{"type", "string"}}}};
  if (method == bhttp::verb::get) {
    responses["304"] = {{"description", "Not Modified (If-None-Match names the current ETag)"},
                        {"headers", {{"ETag", ok["headers"]["ETag"]}}}};
    return;
  }
  json failed = problem_response(412);
  failed["description"] =
      "Precondition Failed: the settings changed since the If-Match ETag was read; the "
      "problem's \"etag\" member and the ETag header give the current one";
  failed["headers"]["ETag"] = {{"description", "the current entity tag"},
                               {"schema", {{"type", "string"}}}};
  responses["412"] = std::move(failed);
}

json build_document() {
  json doc;
  doc["openapi"] = "3.1.0";
  doc["info"] = {{"title", "pingpong"},
                 {"version", "0.1.0"},
                 {"description", "The pingpong server's REST API (docs/api.md). Errors are "
                                 "application/problem+json (RFC 9457)."}};
  doc["paths"] = json::object();
  for (const Route& r : routes()) {
    json op;
    op["operationId"] = r.doc.operation_id;
    op["summary"] = r.doc.summary;
    json params = json::array();
    for (std::size_t pos = r.pattern.find('{'); pos != std::string::npos;
         pos = r.pattern.find('{', pos + 1)) {
      const auto end = r.pattern.find('}', pos);
      const std::string name = r.pattern.substr(pos + 1, end - pos - 1);
      params.push_back({{"name", name},
                        {"in", "path"},
                        {"required", true},
                        {"schema", name == "id" ? json{{"type", "integer"}, {"minimum", 1}}
                                                : json{{"type", "string"}}}});
    }
    for (const QueryDoc& q : r.doc.query) {
      params.push_back({{"name", q.name},
                        {"in", "query"},
                        {"required", false},
                        {"description", q.description},
                        {"schema", json::parse(q.schema)}});
    }
    if (r.doc.etag) params.push_back(precondition_parameter(r.method));
    if (!params.empty()) op["parameters"] = std::move(params);
    if (!r.doc.request_schema.empty()) {
      op["requestBody"]["required"] = true;
      op["requestBody"]["content"]["application/json"]["schema"]["$ref"] =
          "#/components/schemas/" + r.doc.request_schema;
    }
    json responses;
    json ok;
    ok["description"] = r.doc.success_status == 201 ? "Created" : "OK";
    ok["content"]["application/json"]["schema"]["$ref"] =
        "#/components/schemas/" + r.doc.response_schema;
    if (r.doc.success_status == 201) {
      ok["headers"]["Location"]["schema"]["type"] = "string";
    }
    if (!r.doc.csv.empty()) {  // Accept: text/csv or ?format=csv
      ok["description"] =
          "OK: JSON, or with Accept: text/csv (or ?format=csv) a CSV (RFC 4180) of " + r.doc.csv;
      ok["content"]["text/csv"]["schema"] = {{"type", "string"}};
      ok["headers"]["Content-Disposition"] = {
          {"description", "with CSV: attachment; filename=\"…csv\""},
          {"schema", {{"type", "string"}}}};
      responses["406"] = problem_response(406);
      responses["406"]["description"] = "Not Acceptable: Accept allows neither JSON nor CSV";
    }
    responses[std::to_string(r.doc.success_status)] = std::move(ok);
    if (!r.doc.request_schema.empty() || !r.doc.query.empty()) {
      responses["400"] = problem_response(400);
    }
    if (r.write) {
      responses["401"] = problem_response(401);
      responses["403"] = problem_response(403);
      op["security"] = json::array({{{"coachToken", json::array()}}});
    }
    if (r.compute) {  // without the coach token: the budget and the rate limit (docs/api.md)
      responses["403"] = problem_response(403);
      responses["403"]["description"] = "Over the budget without the coach token";
      responses["429"] = with_retry_after(problem_response(429));
    }
    if (r.doc.operation_id == "startMatch" || r.doc.operation_id == "startTrainingSession") {
      responses["503"] = with_retry_after(problem_response(503));
    }
    if (r.pattern.find('{') != std::string::npos) responses["404"] = problem_response(404);
    if (r.doc.operation_id == "stopMatch") responses["409"] = problem_response(409);
    if (!r.doc.request_schema.empty()) responses["413"] = problem_response(413);
    if (r.doc.etag) add_etag_responses(r.method, responses);
    responses["default"] = problem_response(500);
    op["responses"] = std::move(responses);
    std::string method(bhttp::to_string(r.method));
    for (char& c : method) c = static_cast<char>(c - 'A' + 'a');
    doc["paths"][r.pattern][method] = std::move(op);
  }
  doc["components"]["schemas"] = json::parse(kSchemas);
  doc["components"]["securitySchemes"]["coachToken"] = {
      {"type", "http"}, {"scheme", "bearer"},
      {"description", "the coach token printed by `pingpong serve` (or --coach-token)"}};
  return doc;
}

}  // namespace

const api::json& openapi_document() {
  static const api::json doc = build_document();
  return doc;
}

}  // namespace pingpong::http
