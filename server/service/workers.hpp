// The end of a service's worker pool, shared by MatchService and TrainingService.
#pragma once

#include <exception>
#include <iostream>
#include <string_view>
#include <thread>
#include <vector>
#include <spdlog/spdlog.h>

#include "server/store/store.hpp"

namespace pingpong::service {

// Joins the workers (each has seen the shutdown flag), forgets them, then waits for the store's
// queued writes; a failed write is printed on standard error under `service`.
inline void join_workers_and_flush(std::vector<std::thread>& workers, store::Store& store,
                                   std::string_view service) {
  for (auto& t : workers) {
    if (t.joinable()) t.join();
  }
  workers.clear();
  try {
    store.flush();
  } catch (const std::exception& e) {
    spdlog::error("{}: store: {}", service, e.what());
  }
}

}  // namespace pingpong::service
