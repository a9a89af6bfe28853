// A clock the store's tests set (StoreOptions::clock): every time the store asks, it answers
// `now`.
#pragma once

#include <chrono>

#include "server/store/store.hpp"

namespace pingpong::store::testing {

struct TestClock {
  std::chrono::system_clock::time_point now =
      std::chrono::sys_days{std::chrono::year{2026} / 12 / 1} + std::chrono::hours{9};
  StoreOptions options() {
    StoreOptions o;
    o.clock = [this] { return now; };
    return o;
  }
};

}  // namespace pingpong::store::testing
