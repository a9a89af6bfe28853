// A token bucket per client for the compute endpoints (POST /api/plan, /api/simulate, starting a
// match or a training session): `rate` tokens a second up to `burst`; a request takes one, and
// a client whose bucket is empty gets 429 with Retry-After. The clock is a parameter, so that
// tests advance a fake one. Memory is bounded: buckets are kept in the order of their last use,
// a bucket idle long enough to have refilled (it is a new client again) is dropped, and past
// `max_clients` the least recently used one is dropped.
#pragma once

#include <boost/asio/ip/address.hpp>

#include <chrono>
#include <cstddef>
#include <functional>
#include <list>
#include <mutex>
#include <string>
#include <unordered_map>

namespace pingpong::http {

struct RateLimit {
  double rate = 20.0;               // [requests/s] refill; must be > 0
  double burst = 40.0;              // bucket size [requests]; ≥ 1
  std::size_t max_clients = 10000;  // buckets kept at most (≈ 100 bytes each)
};

class RateLimiter {
 public:
  using Clock = std::chrono::steady_clock;
  using Now = std::function<Clock::time_point()>;

  explicit RateLimiter(
      RateLimit limit, Now now = [] { return Clock::now(); });

  // Takes a token from `client`'s bucket: 0 when there was one (the request goes on), else the
  // whole seconds until there is one again (rounded up, at least 1: the Retry-After).
  long take(const std::string& client);

  const RateLimit& limit() const { return limit_; }
  std::size_t clients() const;  // buckets held now

 private:
  struct Bucket {
    double tokens = 0.0;
    Clock::time_point last;
    std::list<std::string>::iterator order;
  };

  void evict(Clock::time_point now);  // under mutex_

  RateLimit limit_;
  Now now_;
  mutable std::mutex mutex_;
  std::list<std::string> order_;  // least recently used at the back
  std::unordered_map<std::string, Bucket> buckets_;
};

// The bucket a remote address shares: an IPv4 address (also when IPv4-mapped) by itself, an
// IPv6 address by its /64 (one host usually holds a whole /64).
std::string client_key(const boost::asio::ip::address& address);

}  // namespace pingpong::http
