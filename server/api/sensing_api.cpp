#include "server/api/sensing_api.hpp"

#include <limits>

namespace pingpong::api {

std::optional<FieldError> sensing_problem(const match::SensingConfig& sensing,
                                          const std::string& prefix) {
  const std::string problem = match::validate(sensing);
  if (problem.empty()) return std::nullopt;
  // "camera.hz: must be > 0 (frames per second)": the field, then the reason.
  const auto colon = problem.find(": ");
  if (colon == std::string::npos) return FieldError(prefix + "sensing", problem);
  return FieldError(prefix + problem.substr(0, colon), problem.substr(colon + 2));
}

match::SensingConfig decode_sensing(const json* sensing, const json* camera,
                                    match::SensingConfig base, const std::string& prefix) {
  match::SensingConfig out = base;
  if (sensing != nullptr) {
    const std::string field = prefix + "sensing";
    if (!sensing->is_string() || !match::parse_sensing(sensing->get<std::string>(), &out.mode)) {
      throw FieldError(field,
                       "must be \"camera\" or \"state\"" +
                           (sensing->is_string() ? ", got \"" + sensing->get<std::string>() + "\""
                                                 : std::string()));
    }
  }
  if (camera != nullptr) {
    const std::string field = prefix + "camera";
    if (out.mode != match::Sensing::kCamera) {
      throw FieldError(field, "only with \"sensing\": \"camera\" (state sensing has no camera)");
    }
    ObjectReader r(*camera, field);
    constexpr double kAny = std::numeric_limits<double>::max();
    out.camera.rate = r.number("hz", out.camera.rate, -kAny, kAny);
    out.camera.sigma = r.number("sigma", out.camera.sigma, -kAny, kAny);
    out.camera.latency = r.number("latency", out.camera.latency, -kAny, kAny);
    r.finish();
  }
  if (auto problem = sensing_problem(out, prefix)) throw *problem;
  return out;
}

json encode_camera(const world::CameraParams& camera) {
  return {{"hz", camera.rate}, {"sigma", camera.sigma}, {"latency", camera.latency}};
}

json camera_or_null(const match::SensingConfig& sensing) {
  return sensing.mode == match::Sensing::kCamera ? encode_camera(sensing.camera) : json(nullptr);
}

json encode_robot_losses(const match::RobotLosses& l) {
  return {{"infeasible", l.infeasible}, {"missed", l.missed}, {"out", l.out}, {"net", l.net}};
}

json encode_estimate_error(const match::EstimateError& e) {
  return {{"position", e.position}, {"velocity", e.velocity}, {"spin", e.spin}};
}

json encode_estimate_error(const std::optional<match::EstimateError>& e) {
  return e ? encode_estimate_error(*e) : json(nullptr);
}

json encode_frames(const std::vector<world::Frame>& frames) {
  json out = json::array();
  for (const auto& f : frames) out.push_back({{"t", f.time_taken}, {"p", encode_vec(f.position)}});
  return out;
}

json encode_track(const std::vector<match::TrackPoint>& track) {
  json out = json::array();
  for (const auto& p : track) {
    out.push_back({{"t", p.time}, {"p", encode_vec(p.position)}, {"sd", encode_vec(p.sd)}});
  }
  return out;
}

}  // namespace pingpong::api
