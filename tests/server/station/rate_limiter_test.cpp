// The token bucket on a clock the test moves: burst, refill, keys apart, and forgetting.
#include "server/station/rate_limiter.h"

#include <gtest/gtest.h>

namespace skytopia::server::station {
namespace {

using std::chrono::milliseconds;

TEST(RateLimiter, AllowsABurstThenTheRate) {
  RateLimiter limit({.burst = 3, .per_second = 2});
  const RateLimiter::Clock::time_point t0{};
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(limit.allow(1, t0)) << i;
  EXPECT_FALSE(limit.allow(1, t0));
  EXPECT_FALSE(limit.allow(1, t0 + milliseconds(400)));  // 0.8 of a token
  EXPECT_TRUE(limit.allow(1, t0 + milliseconds(500)));   // a refused call took nothing
  EXPECT_FALSE(limit.allow(1, t0 + milliseconds(500)));
  // Idle for long, the bucket is full again but never fuller.
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(limit.allow(1, t0 + milliseconds(60000))) << i;
  EXPECT_FALSE(limit.allow(1, t0 + milliseconds(60000)));
}

TEST(RateLimiter, KeysHaveTheirOwnBuckets) {
  RateLimiter limit({.burst = 1, .per_second = 1});
  const RateLimiter::Clock::time_point t0{};
  EXPECT_TRUE(limit.allow(1, t0));
  EXPECT_FALSE(limit.allow(1, t0));
  EXPECT_TRUE(limit.allow(2, t0));
  EXPECT_FALSE(limit.allow(2, t0));
}

TEST(RateLimiter, ForgetsFullBucketsSoMemoryStaysBounded) {
  RateLimiter limit({.burst = 2, .per_second = 4});
  const RateLimiter::Clock::time_point t0{};
  for (uint64_t key = 0; key < 1000; ++key) EXPECT_TRUE(limit.allow(key, t0));
  EXPECT_EQ(limit.tracked(), 1000u);
  // A second later every one of them has refilled: one new call forgets them all.
  EXPECT_TRUE(limit.allow(5000, t0 + milliseconds(1000)));
  EXPECT_EQ(limit.tracked(), 1u);
  // Forgetting changed no answer: key 0 has its full burst, as it would have had.
  EXPECT_TRUE(limit.allow(0, t0 + milliseconds(1000)));
  EXPECT_TRUE(limit.allow(0, t0 + milliseconds(1000)));
  EXPECT_FALSE(limit.allow(0, t0 + milliseconds(1000)));
}

}  // namespace
}  // namespace skytopia::server::station
