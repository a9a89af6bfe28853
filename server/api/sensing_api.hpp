// The robot's eyes as JSON (issue 16, MODEL §9): how a match or drill senses the incoming ball
// ("sensing": "camera" | "state", "camera": {"hz", "sigma", "latency"}), and what it knew — the
// camera frames, the filter's track, the estimate errors, the match's robot losses. Pure: no I/O.
//
// The checks of the values are the engine's (match::validate of a SensingConfig): the JSON side
// only checks shapes, so the CLI's flags and the requests refuse the same settings with the same
// words.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "engine/match/match.hpp"
#include "engine/match/robot_turn.hpp"
#include "server/api/json_util.hpp"

namespace pingpong::api {

// The engine's first problem with `sensing` as a FieldError (its field named as match::validate
// names it, "camera.hz", after `prefix`), or nothing.
std::optional<FieldError> sensing_problem(const match::SensingConfig& sensing,
                                          const std::string& prefix = "");

// A request's "sensing" and "camera" members (either may be null: absent), on top of `base`
// (the engine's defaults: camera sensing at 200 Hz, σ 2 mm, 10 ms). "sensing": "camera" |
// "state" (FieldError "sensing"); "camera": an object with any of "hz" [Hz], "sigma" [m],
// "latency" [s] (numbers; FieldError "camera.<member>", an unknown member too); a camera with
// "sensing": "state" is refused ("camera": only with camera sensing). The result is validated
// (sensing_problem). `prefix` goes before the fields ("" for a request's own members).
match::SensingConfig decode_sensing(const json* sensing, const json* camera,
                                    match::SensingConfig base = {}, const std::string& prefix = "");

// {"hz", "sigma", "latency"}.
json encode_camera(const world::CameraParams& camera);
// The camera of a sensing config: encode_camera in camera sensing, null in state sensing.
json camera_or_null(const match::SensingConfig& sensing);
// {"infeasible", "missed", "out", "net"}.
json encode_robot_losses(const match::RobotLosses& losses);
// {"position" [m], "velocity" [m/s], "spin" [rad/s]}; null for nullopt.
json encode_estimate_error(const match::EstimateError& error);
json encode_estimate_error(const std::optional<match::EstimateError>& error);
// Camera frames as [{"t" (taken, s from the sender's strike), "p": [x, y, z]}, …].
json encode_frames(const std::vector<world::Frame>& frames);
// The filter's track as [{"t", "p": [x, y, z], "sd": [sx, sy, sz]}, …] (sd per axis, m).
json encode_track(const std::vector<match::TrackPoint>& track);

}  // namespace pingpong::api
