// The plan pool's admission (pingpong serve --plan-threads N --plan-queue M): at most M requests
// queued for or running on the pool; one more is answered 503 with Retry-After at once, instead
// of waiting behind the others for as long as they take.
#pragma once

#include <atomic>
#include <cstddef>

namespace pingpong::http {

inline constexpr int kRetryAfterPoolFull = 1;  // [s] a plan takes well under a second

class ComputeQueue {
 public:
  explicit ComputeQueue(std::size_t capacity) : capacity_(capacity) {}

  // Takes a place; false when all `capacity` are taken.
  bool try_enter() {
    std::size_t n = used_.load();
    do {
      if (n >= capacity_) return false;
    } while (!used_.compare_exchange_weak(n, n + 1));
    return true;
  }
  void leave() { used_.fetch_sub(1); }

  std::size_t used() const { return used_.load(); }
  std::size_t capacity() const { return capacity_; }

 private:
  std::atomic<std::size_t> used_{0};
  std::size_t capacity_;
};

}  // namespace pingpong::http
