// Authorization values that the REST router and the WebSocket upgrade must judge alike (both
// call auth::check_bearer): each test runs them against a server whose coach token is `token`.
#pragma once

#include <string>
#include <vector>

namespace pingpong::testing {

struct BearerCase {
  std::string authorization;
  bool coach;  // the value carries the coach token
};

inline std::vector<BearerCase> bearer_cases(const std::string& token) {
  return {
      {"Bearer " + token, true},
      {"bearer " + token, true},
      {"BEARER   " + token, true},
      {"Bearer " + token.substr(0, token.size() - 1), false},  // a prefix
      {"Bearer " + token + "x", false},                        // longer
      {"Bearer", false},
      {"Basic " + token, false},
      {"Bearer" + token, false},
  };
}

}  // namespace pingpong::testing
