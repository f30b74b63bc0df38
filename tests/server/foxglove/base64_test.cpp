#include "server/foxglove/base64.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace skytopia::server::foxglove {
namespace {

std::string base64(const std::string& text) {
  std::string out = "prefix:";
  append_base64({reinterpret_cast<const uint8_t*>(text.data()), text.size()}, &out);
  return out.substr(7);
}

// RFC 4648's test vectors, section 10.
TEST(Base64Test, TheRfcVectors) {
  EXPECT_EQ(base64(""), "");
  EXPECT_EQ(base64("f"), "Zg==");
  EXPECT_EQ(base64("fo"), "Zm8=");
  EXPECT_EQ(base64("foo"), "Zm9v");
  EXPECT_EQ(base64("foob"), "Zm9vYg==");
  EXPECT_EQ(base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(base64("foobar"), "Zm9vYmFy");
}

TEST(Base64Test, EveryByteValue) {
  std::string all;
  for (int b = 0; b < 256; ++b) all += static_cast<char>(b);
  const std::string text = base64(all);
  EXPECT_EQ(text.size(), 344u);
  EXPECT_EQ(text.substr(0, 8), "AAECAwQF");
  EXPECT_EQ(text.substr(text.size() - 8), "/P3+/w==");
}

}  // namespace
}  // namespace skytopia::server::foxglove
