// Checks that a decoder refuses a request with a FieldError naming exactly the expected field,
// whose message is "<field>: <reason>" with a non-empty reason. Shared by the API tests.
#pragma once

#include <functional>
#include <string>

#include <gtest/gtest.h>

#include "server/api/json_util.hpp"

namespace pingpong::testing {

inline void expect_field_error(const std::function<void(const api::json&)>& decode,
                               const api::json& request, const std::string& field,
                               const std::string& what) {
  SCOPED_TRACE(what);
  try {
    decode(request);
    ADD_FAILURE() << "no error for " << request.dump();
  } catch (const api::FieldError& e) {
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_FALSE(e.reason().empty());
    EXPECT_EQ(std::string(e.what()), field + ": " + e.reason());
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a FieldError: " << e.what();
  }
}

}  // namespace pingpong::testing
