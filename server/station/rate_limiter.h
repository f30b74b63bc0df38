// A token bucket per key (a connection's id): at most `burst` actions at once, then `per_second`.
//
//   station::RateLimiter views({.burst = 8, .per_second = 2});
//   if (!views.allow(request.connection)) return too_many_requests();
//
// A key's bucket starts full. Buckets that have refilled to full are forgotten, which changes no
// answer (a new bucket starts full too), so memory stays bounded by the keys seen in the last
// burst / per_second seconds. Thread-safe. Time is a parameter, so tests need no clock.
#pragma once

#include <chrono>
#include <cstdint>
#include <mutex>
#include <unordered_map>

namespace skytopia::server::station {

class RateLimiter {
 public:
  using Clock = std::chrono::steady_clock;
  struct Options {
    double burst = 8;       ///< actions allowed at once
    double per_second = 2;  ///< sustained rate
  };

  explicit RateLimiter(Options options) : options_(options) {}

  /// Takes one action from `key`'s bucket; false (and nothing taken) when it is empty.
  bool allow(uint64_t key, Clock::time_point now = Clock::now());
  /// Buckets held in memory (full ones are forgotten at most one refill period late).
  size_t tracked() const;
  const Options& options() const { return options_; }

 private:
  struct Bucket {
    double tokens;
    Clock::time_point at;
  };
  double refilled(const Bucket& b, Clock::time_point now) const;
  void forget_full(Clock::time_point now);

  Options options_;
  mutable std::mutex mutex_;
  std::unordered_map<uint64_t, Bucket> buckets_;
  Clock::time_point last_prune_{};
};

}  // namespace skytopia::server::station
