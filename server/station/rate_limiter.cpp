#include "server/station/rate_limiter.h"

#include <algorithm>

namespace skytopia::server::station {

double RateLimiter::refilled(const Bucket& b, Clock::time_point now) const {
  const double seconds = std::chrono::duration<double>(now - b.at).count();
  return std::min(options_.burst, b.tokens + std::max(0.0, seconds) * options_.per_second);
}

bool RateLimiter::allow(uint64_t key, Clock::time_point now) {
  std::lock_guard<std::mutex> lock(mutex_);
  forget_full(now);
  Bucket& b = buckets_.try_emplace(key, Bucket{options_.burst, now}).first->second;
  b.tokens = refilled(b, now);
  b.at = now;
  if (b.tokens < 1.0) return false;
  b.tokens -= 1.0;
  return true;
}

size_t RateLimiter::tracked() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return buckets_.size();
}

// At most once per refill period, so allow() stays O(1) on average.
void RateLimiter::forget_full(Clock::time_point now) {
  if (now - last_prune_ < std::chrono::duration<double>(1.0 / options_.per_second)) return;
  last_prune_ = now;
  std::erase_if(buckets_,
                [&](const auto& kv) { return refilled(kv.second, now) >= options_.burst; });
}

}  // namespace skytopia::server::station
