// Shared by the libFuzzer targets: run a decoder on one input and let only the errors a decoder
// may raise (bad input named by field) through. Anything else (another exception, a crash, a
// sanitizer report, a hang past -timeout) is a finding.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <string_view>

#include "server/api/errors.hpp"
#include "server/api/json_util.hpp"
#include "strategies/strategy.hpp"

namespace pingpong::fuzz {

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// A decoder's error must name a field and say why: an empty field or reason is a finding too.
template <typename Fn>
void expect_only_field_errors(Fn&& fn) {
  try {
    fn();
  } catch (const api::FieldError& e) {
    if (e.field().empty() || e.reason().empty()) {
      std::fprintf(stderr, "FieldError without a field or a reason: %s\n", e.what());
      std::abort();
    }
  } catch (const strategies::ParamError& e) {
    if (e.field().empty() || e.reason().empty()) {
      std::fprintf(stderr, "ParamError without a field or a reason: %s\n", e.what());
      std::abort();
    }
  } catch (const api::ApiError& e) {
    if (e.status() < 400 || e.status() > 499) {
      std::fprintf(stderr, "ApiError with status %d on bad input: %s\n", e.status(), e.what());
      std::abort();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "unexpected exception: %s\n", e.what());
    std::abort();
  }
}

// An invariant: `fn` must not throw at all (not even a FieldError or a ParamError).
template <typename Fn>
void must_not_throw(const char* what, Fn&& fn) {
  try {
    fn();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: unexpected exception: %s\n", what, e.what());
    std::abort();
  }
}

// Parses the input as a JSON document (a syntax error is a FieldError) and hands it on.
template <typename Fn>
void with_json(const std::uint8_t* data, std::size_t size, Fn&& fn) {
  expect_only_field_errors([&] {
    const api::json value = api::parse_json(as_text(data, size), "request");
    fn(value);
  });
}

}  // namespace pingpong::fuzz
