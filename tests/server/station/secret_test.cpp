// same_secret: equal only to the whole, non-empty secret.
#include "server/station/secret.h"

#include <gtest/gtest.h>

#include <string>

namespace skytopia::server::station {
namespace {

TEST(SameSecret, IsEqualOnlyToTheWholeNonEmptySecret) {
  EXPECT_TRUE(same_secret("3f9a0c", "3f9a0c"));
  EXPECT_FALSE(same_secret("3f9a0d", "3f9a0c"));   // the last byte
  EXPECT_FALSE(same_secret("4f9a0c", "3f9a0c"));   // the first
  EXPECT_FALSE(same_secret("3f9a0", "3f9a0c"));    // a prefix
  EXPECT_FALSE(same_secret("3f9a0c0", "3f9a0c"));  // longer
  EXPECT_FALSE(same_secret("", "3f9a0c"));
  EXPECT_FALSE(same_secret("", ""));  // no token: nobody is the operator
  EXPECT_FALSE(same_secret(std::string("3f9a0c\0", 7), "3f9a0c"));  // a NUL is a byte like others
}

}  // namespace
}  // namespace skytopia::server::station
