#include "server/api/json_util.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace pingpong::api {

FieldError::FieldError(std::string field, std::string reason)
    : std::runtime_error(field + ": " + reason), field_(std::move(field)),
      reason_(std::move(reason)) {}

json parse_json(std::string_view text, const std::string& what) {
  try {
    return json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::exception& e) {
    // Syntax errors, and numbers out of double's range (1e999) which cannot be finite.
    std::string msg = e.what();
    // nlohmann's messages start with "[json.exception.parse_error.101] "; keep the rest.
    if (const auto pos = msg.find("] "); pos != std::string::npos) msg = msg.substr(pos + 2);
    throw FieldError(what, "invalid JSON: " + msg);
  }
}

namespace {
std::string type_name(const json& v) {
  if (v.is_number()) return "a number";
  if (v.is_boolean()) return "a boolean";
  if (v.is_string()) return "a string";
  if (v.is_array()) return "an array";
  if (v.is_object()) return "an object";
  return "null";
}
std::string fmt(double x) {
  std::ostringstream o;
  o << x;
  return o.str();
}
}  // namespace

double as_number(const json& value, const std::string& field, double min, double max) {
  if (!value.is_number()) throw FieldError(field, "must be a number, got " + type_name(value));
  const double x = value.get<double>();
  if (!std::isfinite(x)) throw FieldError(field, "must be finite");
  if (x < min || x > max) {
    throw FieldError(field, "must be within [" + fmt(min) + ", " + fmt(max) + "], got " + fmt(x));
  }
  return x;
}

template <int N>
Eigen::Matrix<double, N, 1> as_vector(const json& value, const std::string& field) {
  if (!value.is_array() || value.size() != static_cast<std::size_t>(N)) {
    throw FieldError(field, "must be an array of " + std::to_string(N) + " numbers");
  }
  Eigen::Matrix<double, N, 1> out;
  for (int i = 0; i < N; ++i) {
    const std::string at = field + "[" + std::to_string(i) + "]";
    const json& x = value[static_cast<std::size_t>(i)];
    if (!x.is_number()) throw FieldError(at, "must be a number, got " + type_name(x));
    out[i] = x.get<double>();
    if (!std::isfinite(out[i])) throw FieldError(at, "must be finite");
  }
  return out;
}
template Eigen::Matrix<double, 2, 1> as_vector<2>(const json&, const std::string&);
template Eigen::Matrix<double, 3, 1> as_vector<3>(const json&, const std::string&);

physics::Vec3 as_vec3(const json& value, const std::string& field) {
  return as_vector<3>(value, field);
}

ObjectReader::ObjectReader(const json& value, std::string path)
    : value_(value), path_(std::move(path)) {
  if (!value_.is_object()) throw FieldError(path_, "must be an object, got " + type_name(value_));
}

std::string ObjectReader::path_of(const std::string& key) const {
  return path_.empty() || path_ == "request" ? key : path_ + "." + key;
}

bool ObjectReader::has(const std::string& key) const { return value_.contains(key); }

const json* ObjectReader::get(const std::string& key) {
  read_.insert(key);
  const auto it = value_.find(key);
  return it == value_.end() ? nullptr : &*it;
}

const json& ObjectReader::require(const std::string& key) {
  const json* v = get(key);
  if (v == nullptr) throw FieldError(path_of(key), "is required");
  return *v;
}

double ObjectReader::number(const std::string& key, double fallback, double min, double max) {
  const json* v = get(key);
  return v == nullptr ? fallback : as_number(*v, path_of(key), min, max);
}

double ObjectReader::required_number(const std::string& key, double min, double max) {
  return as_number(require(key), path_of(key), min, max);
}

std::int64_t ObjectReader::integer(const std::string& key, std::int64_t fallback,
                                   std::int64_t min, std::int64_t max) {
  const json* v = get(key);
  if (v == nullptr) return fallback;
  const std::string field = path_of(key);
  if (!v->is_number_integer()) {
    if (v->is_number_float()) {
      const double d = v->get<double>();
      if (std::isfinite(d) && d == std::floor(d) && std::abs(d) < 9e15) {
        const auto i = static_cast<std::int64_t>(d);
        if (i < min || i > max) {
          throw FieldError(field, "must be an integer within [" + std::to_string(min) + ", " +
                                      std::to_string(max) + "]");
        }
        return i;
      }
    }
    throw FieldError(field, "must be an integer, got " + type_name(*v));
  }
  if (v->is_number_unsigned() && v->get<std::uint64_t>() > static_cast<std::uint64_t>(max)) {
    throw FieldError(field, "must be an integer within [" + std::to_string(min) + ", " +
                                std::to_string(max) + "]");
  }
  const auto i = v->get<std::int64_t>();
  if (i < min || i > max) {
    throw FieldError(field, "must be an integer within [" + std::to_string(min) + ", " +
                                std::to_string(max) + "]");
  }
  return i;
}

std::uint64_t ObjectReader::unsigned_integer(const std::string& key, std::uint64_t fallback) {
  const json* v = get(key);
  if (v == nullptr) return fallback;
  if (v->is_number_unsigned()) return v->get<std::uint64_t>();
  if (v->is_number_integer()) {
    const auto i = v->get<std::int64_t>();
    if (i >= 0) return static_cast<std::uint64_t>(i);
    throw FieldError(path_of(key), "must be a non-negative integer");
  }
  throw FieldError(path_of(key), "must be a non-negative integer, got " + type_name(*v));
}

bool ObjectReader::boolean(const std::string& key, bool fallback) {
  const json* v = get(key);
  if (v == nullptr) return fallback;
  if (!v->is_boolean()) throw FieldError(path_of(key), "must be a boolean, got " + type_name(*v));
  return v->get<bool>();
}

std::string ObjectReader::string(const std::string& key, const std::string& fallback,
                                 std::initializer_list<std::string_view> allowed) {
  return string(key, fallback, std::span<const std::string_view>(allowed.begin(), allowed.size()));
}

std::string ObjectReader::string(const std::string& key, const std::string& fallback,
                                 std::span<const std::string_view> allowed) {
  const json* v = get(key);
  if (v == nullptr) return fallback;
  if (!v->is_string()) throw FieldError(path_of(key), "must be a string, got " + type_name(*v));
  const auto s = v->get<std::string>();
  if (allowed.size() == 0) return s;
  std::string list;
  for (const auto a : allowed) {
    if (a == s) return s;
    list += (list.empty() ? "" : ", ") + std::string("\"") + std::string(a) + "\"";
  }
  throw FieldError(path_of(key), "must be one of " + list + ", got \"" + s + "\"");
}

physics::Vec3 ObjectReader::vec3(const std::string& key, std::optional<physics::Vec3> fallback) {
  const json* v = get(key);
  if (v == nullptr) {
    if (!fallback) throw FieldError(path_of(key), "is required");
    return *fallback;
  }
  return as_vec3(*v, path_of(key));
}

void ObjectReader::finish() const {
  for (const auto& [key, _] : value_.items()) {
    // A member named "" would be named by its (empty) name: name the object instead.
    if (key.empty()) {
      throw FieldError(path_.empty() ? "request" : path_, "has a member with an empty name");
    }
    if (!read_.contains(key)) throw FieldError(path_of(key), "is not a known field");
  }
}

physics::BallState decode_ball(const json& value, const std::string& field) {
  ObjectReader r(value, field);
  physics::BallState b;
  b.position = r.vec3("position", std::nullopt);
  b.velocity = r.vec3("velocity", std::nullopt);
  b.spin = r.vec3("spin", physics::Vec3::Zero());
  r.finish();
  const physics::TableParams table;
  const auto& p = b.position;
  if (std::abs(p.x()) > 20.0 || std::abs(p.y()) > 20.0 || p.z() > 20.0) {
    throw FieldError(field + ".position", "must be within 20 m of the table");
  }
  if (p.z() < table.floor_z) {
    throw FieldError(field + ".position", "is below the floor (z < " + fmt(table.floor_z) + ")");
  }
  if (p.z() < 0.0 && table.on_table(p.x(), p.y())) {
    throw FieldError(field + ".position", "is inside the table (z < 0 over its surface)");
  }
  if (b.velocity.norm() > 100.0) {
    throw FieldError(field + ".velocity", "speed must be at most 100 m/s, got " +
                                              fmt(b.velocity.norm()));
  }
  if (b.spin.norm() > 2000.0) {
    throw FieldError(field + ".spin", "must be at most 2000 rad/s in magnitude, got " +
                                          fmt(b.spin.norm()));
  }
  return b;
}

json encode_vec(const physics::Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

json encode_ball(const physics::BallState& ball) {
  return {{"position", encode_vec(ball.position)},
          {"velocity", encode_vec(ball.velocity)},
          {"spin", encode_vec(ball.spin)}};
}

std::string dump_json(const json& value) {
  // nlohmann prints each double in the shortest form that reads back to the same double (0.3,
  // not 0.29999999999999999), and a NaN or an infinity as null. Invalid UTF-8 (a raw byte of a
  // query or a header echoed in an error) is replaced by U+FFFD rather than thrown: an answer
  // is always valid JSON (found by fuzz_http_router).
  return value.dump(-1, ' ', false, json::error_handler_t::replace);
}

}  // namespace pingpong::api
