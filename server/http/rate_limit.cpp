#include "server/http/rate_limit.hpp"

#include <algorithm>
#include <cmath>

namespace pingpong::http {

RateLimiter::RateLimiter(RateLimit limit, Now now) : limit_(limit), now_(std::move(now)) {
  limit_.rate = std::max(limit_.rate, 1e-9);
  limit_.burst = std::max(limit_.burst, 1.0);
  limit_.max_clients = std::max<std::size_t>(limit_.max_clients, 1);
}

long RateLimiter::take(const std::string& client) {
  const Clock::time_point now = now_();
  std::lock_guard lock(mutex_);
  evict(now);
  auto it = buckets_.find(client);
  if (it == buckets_.end()) {
    order_.push_front(client);
    it = buckets_.emplace(client, Bucket{limit_.burst, now, order_.begin()}).first;
    if (buckets_.size() > limit_.max_clients) {
      buckets_.erase(order_.back());
      order_.pop_back();
    }
  } else {
    order_.splice(order_.begin(), order_, it->second.order);
  }
  Bucket& b = it->second;
  const double elapsed = std::max(0.0, std::chrono::duration<double>(now - b.last).count());
  b.tokens = std::min(limit_.burst, b.tokens + elapsed * limit_.rate);
  b.last = std::max(b.last, now);
  constexpr double kWhole = 1.0 - 1e-9;  // a token refilled in steps that do not sum exactly
  if (b.tokens >= kWhole) {
    b.tokens = std::max(0.0, b.tokens - 1.0);
    return 0;
  }
  const double wait = (1.0 - b.tokens) / limit_.rate;
  return std::max(1L, static_cast<long>(std::ceil(wait - 1e-9)));
}

void RateLimiter::evict(Clock::time_point now) {
  // A bucket untouched for burst / rate seconds is full again: the same as no bucket. The back
  // of the list is the longest untouched, so the scan stops at the first one still refilling.
  const auto refill = std::chrono::duration<double>(limit_.burst / limit_.rate);
  while (!order_.empty()) {
    const auto it = buckets_.find(order_.back());
    if (now - it->second.last < refill) break;
    buckets_.erase(it);
    order_.pop_back();
  }
}

std::size_t RateLimiter::clients() const {
  std::lock_guard lock(mutex_);
  return buckets_.size();
}

std::string client_key(const boost::asio::ip::address& address) {
  if (address.is_v4()) return address.to_v4().to_string();
  const auto v6 = address.to_v6();
  if (v6.is_v4_mapped()) {
    return boost::asio::ip::make_address_v4(boost::asio::ip::v4_mapped, v6).to_string();
  }
  auto bytes = v6.to_bytes();
  std::fill(bytes.begin() + 8, bytes.end(), 0);
  return boost::asio::ip::address_v6(bytes).to_string() + "/64";
}

}  // namespace pingpong::http
