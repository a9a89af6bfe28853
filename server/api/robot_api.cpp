#include "server/api/robot_api.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace pingpong::api {

namespace {

using robot::Vec3;

std::string fmt(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.5g", x);
  return buf;
}

const char* const kAxisNames[] = {"x", "y", "z"};

// A limit: a finite number in (0, max].
double positive(const json& value, const std::string& field, double max) {
  if (!value.is_number()) throw FieldError(field, "must be a number");
  const double x = value.get<double>();
  if (!std::isfinite(x) || !(x > 0.0) || x > max) {
    throw FieldError(field, "must be in (0, " + fmt(max) + "], got " + fmt(x));
  }
  return x;
}

// Three limits, one per Cartesian axis, each in (0, max].
Vec3 positive3(const json& value, const std::string& field, double max) {
  if (!value.is_array() || value.size() != 3) {
    throw FieldError(field, "must be an array of 3 numbers");
  }
  Vec3 out;
  for (int i = 0; i < 3; ++i) {
    out[i] =
        positive(value[static_cast<std::size_t>(i)], field + "[" + std::to_string(i) + "]", max);
  }
  return out;
}

// A point: three finite coordinates, each within ±kMaxReach.
Vec3 point(const json& value, const std::string& field) {
  const Vec3 p = as_vec3(value, field);
  for (int i = 0; i < 3; ++i) {
    if (std::abs(p[i]) > kMaxReach) {
      throw FieldError(
          field + "[" + std::to_string(i) + "]",
          "must be within [" + fmt(-kMaxReach) + ", " + fmt(kMaxReach) + "], got " + fmt(p[i]));
    }
  }
  return p;
}

json vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

void decode_axis(const json& value, const std::string& field, robot::RotaryAxis* axis) {
  ObjectReader r(value, field);
  if (const json* v = r.get("limit")) {
    axis->limit = positive(*v, r.path_of("limit"), kMaxWristLimit);
  }
  if (const json* v = r.get("max_rate")) {
    axis->max_rate = positive(*v, r.path_of("max_rate"), kMaxAngularRate);
  }
  if (const json* v = r.get("max_acceleration")) {
    axis->max_acceleration = positive(*v, r.path_of("max_acceleration"), kMaxAngularAcceleration);
  }
  axis->error = r.number("error", axis->error, 0.0, kMaxAngleError);
  r.finish();
}

json encode_axis(const robot::RotaryAxis& a) {
  return {{"limit", a.limit},
          {"max_rate", a.max_rate},
          {"max_acceleration", a.max_acceleration},
          {"error", a.error}};
}

// The workspace and the ready pose agree: lower < upper on every axis, on the robot's half of
// the table (y ≤ 0), above its surface (z ≥ 0), the ready pose inside.
void check_geometry(const robot::RobotModel& m, const std::string& field) {
  const auto& w = m.workspace;
  for (int i = 0; i < 3; ++i) {
    if (!(w.lower[i] < w.upper[i])) {
      throw FieldError(field + ".workspace.upper[" + std::to_string(i) + "]",
                       "must be greater than workspace.lower[" + std::to_string(i) + "] (" +
                           fmt(w.lower[i]) + "), got " + fmt(w.upper[i]));
    }
  }
  if (w.upper.y() > 0.0) {
    throw FieldError(field + ".workspace.upper[1]",
                     "must be at most 0 (the robot's half is y ≤ 0), got " + fmt(w.upper.y()));
  }
  if (w.lower.z() < 0.0) {
    throw FieldError(field + ".workspace.lower[2]",
                     "must be at least 0 (the table's surface), got " + fmt(w.lower.z()));
  }
  for (int i = 0; i < 3; ++i) {
    if (m.ready[i] < w.lower[i] || m.ready[i] > w.upper[i]) {
      throw FieldError(field + ".ready", std::string("must lie inside the workspace: its ") +
                                             kAxisNames[i] + " (" + fmt(m.ready[i]) +
                                             ") is outside [" + fmt(w.lower[i]) + ", " +
                                             fmt(w.upper[i]) + "]");
    }
  }
}

bool is_named(const std::string& name) {
  for (const std::string_view n : kNamedRobots) {
    if (n == name) return true;
  }
  return false;
}

}  // namespace

RobotChoice named_robot(const std::string& name) {
  RobotChoice out;
  if (!robot::robot_by_name(name, &out.model)) {
    throw std::invalid_argument("named_robot: no robot named \"" + name + "\"");
  }
  out.name = name;
  return out;
}

RobotChoice decode_robot(const json& value, const std::string& field) {
  if (value.is_string()) {
    const std::string name = value.get<std::string>();
    if (!is_named(name)) {
      throw FieldError(field, "must be \"paper\", \"wrist\" or an object, got \"" + name + "\"");
    }
    return named_robot(name);
  }
  if (!value.is_object()) {
    throw FieldError(field, "must be \"paper\", \"wrist\" or an object {\"base\", …}");
  }
  ObjectReader r(value, field);
  const json& base = r.require("base");
  if (!base.is_string() || !is_named(base.get<std::string>())) {
    throw FieldError(r.path_of("base"), "must be \"paper\" or \"wrist\"");
  }
  RobotChoice out = named_robot(base.get<std::string>());
  out.name = "custom";
  if (const json* name = r.get("name")) {
    if (!name->is_string() || name->get<std::string>().empty() ||
        name->get<std::string>().size() > 64) {
      throw FieldError(r.path_of("name"), "must be a string of 1 to 64 characters");
    }
    out.name = name->get<std::string>();
  }
  robot::RobotModel& m = out.model;
  if (const json* ws = r.get("workspace")) {
    ObjectReader w(*ws, r.path_of("workspace"));
    if (const json* v = w.get("lower")) m.workspace.lower = point(*v, w.path_of("lower"));
    if (const json* v = w.get("upper")) m.workspace.upper = point(*v, w.path_of("upper"));
    w.finish();
  }
  if (const json* v = r.get("max_velocity")) {
    m.max_velocity = positive3(*v, r.path_of("max_velocity"), kMaxLinearVelocity);
  }
  if (const json* v = r.get("max_acceleration")) {
    m.max_acceleration = positive3(*v, r.path_of("max_acceleration"), kMaxLinearAcceleration);
  }
  if (const json* v = r.get("ready")) m.ready = point(*v, r.path_of("ready"));
  if (const json* wrist = r.get("wrist")) {
    if (!m.has_wrist) {
      throw FieldError(r.path_of("wrist"),
                       "the paper robot has no wrist (\"base\": \"wrist\" has one)");
    }
    ObjectReader w(*wrist, r.path_of("wrist"));
    if (const json* v = w.get("yaw")) decode_axis(*v, w.path_of("yaw"), &m.wrist.yaw);
    if (const json* v = w.get("pitch")) decode_axis(*v, w.path_of("pitch"), &m.wrist.pitch);
    m.wrist.settle_time = w.number("settle_time", m.wrist.settle_time, 0.0, kMaxSettleTime);
    w.finish();
  }
  r.finish();
  check_geometry(m, field);
  if (is_named(out.name) && m != named_robot(out.name).model) {
    throw FieldError(r.path_of("name"), "\"" + out.name +
                                            "\" is a named robot's; a robot with other limits "
                                            "needs another name");
  }
  return out;
}

json encode_robot(const RobotChoice& robot) {
  const robot::RobotModel& m = robot.model;
  json out;
  out["name"] = robot.name;
  out["base"] = m.has_wrist ? "wrist" : "paper";
  out["workspace"] = {{"lower", vec(m.workspace.lower)}, {"upper", vec(m.workspace.upper)}};
  out["max_velocity"] = vec(m.max_velocity);
  out["max_acceleration"] = vec(m.max_acceleration);
  out["ready"] = vec(m.ready);
  if (m.has_wrist) {
    out["wrist"] = {{"yaw", encode_axis(m.wrist.yaw)},
                    {"pitch", encode_axis(m.wrist.pitch)},
                    {"settle_time", m.wrist.settle_time}};
  }
  return out;
}

json encode_robot_list() {
  return {{"robots",
           json::array({encode_robot(named_robot("paper")), encode_robot(named_robot("wrist"))})},
          {"defaults", {{"plan", kPlanRobot}, {"match", kMatchRobot}, {"training", kMatchRobot}}}};
}

}  // namespace pingpong::api
