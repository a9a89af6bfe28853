// Strict JSON decoding with errors that name the field, and the printer (shortest round-trip
// doubles). Shared by every request decoder (CLI and, later, the REST API).
#pragma once

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <set>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "engine/physics/types.hpp"

namespace pingpong::api {

using json = nlohmann::ordered_json;  // keeps members in the order written

// Bad input: `field` is a JSON path such as "ball.velocity[2]"; `reason` says what is wrong.
class FieldError : public std::runtime_error {
 public:
  FieldError(std::string field, std::string reason);
  const std::string& field() const { return field_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string field_;
  std::string reason_;
};

// Parses a whole document; a syntax error becomes a FieldError on `what`.
json parse_json(std::string_view text, const std::string& what = "request");

// Reads the members of one JSON object, each at most once; `finish()` rejects any member that
// was not read (unknown fields are errors, not silently ignored).
class ObjectReader {
 public:
  ObjectReader(const json& value, std::string path);

  bool has(const std::string& key) const;
  const json* get(const std::string& key);  // nullptr when absent
  const json& require(const std::string& key);

  double number(const std::string& key, double fallback, double min, double max);
  double required_number(const std::string& key, double min, double max);
  std::int64_t integer(const std::string& key, std::int64_t fallback, std::int64_t min,
                       std::int64_t max);
  std::uint64_t unsigned_integer(const std::string& key, std::uint64_t fallback);
  bool boolean(const std::string& key, bool fallback);
  std::string string(const std::string& key, const std::string& fallback,
                     std::initializer_list<std::string_view> allowed);
  // The same with the allowed values from a table (the OpenAPI document's enums are these).
  std::string string(const std::string& key, const std::string& fallback,
                     std::span<const std::string_view> allowed);
  physics::Vec3 vec3(const std::string& key, std::optional<physics::Vec3> fallback);

  std::string path_of(const std::string& key) const;
  void finish() const;

 private:
  const json& value_;
  std::string path_;
  std::set<std::string> read_;
};

// Checks that `value` is a finite number within [min, max].
double as_number(const json& value, const std::string& field, double min, double max);
// Checks that `value` is an array of `n` finite numbers.
template <int N>
Eigen::Matrix<double, N, 1> as_vector(const json& value, const std::string& field);
physics::Vec3 as_vec3(const json& value, const std::string& field);

// A ball state object {"position", "velocity", "spin"} with MODEL.md's sanity limits
// (|v| ≤ 100 m/s, |ω| ≤ 2000 rad/s, the position within 20 m of the table and above the floor).
physics::BallState decode_ball(const json& value, const std::string& field);
json encode_ball(const physics::BallState& ball);
json encode_vec(const physics::Vec3& v);

// Serialises compactly, every double in the shortest form that reads back to the same double
// (exact, without the noise of 17 digits), non-finite numbers as null.
std::string dump_json(const json& value);

}  // namespace pingpong::api
