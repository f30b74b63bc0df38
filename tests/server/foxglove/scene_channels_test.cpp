#include "server/foxglove/scene_channels.h"

#include <gtest/gtest.h>

#include <cstring>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/core/error.h"

namespace skytopia::server::foxglove {
namespace {

using nlohmann::json;

// Base64 decoded by the definition (6 bits per digit), apart from the encoder.
std::vector<uint8_t> decode(const std::string& text) {
  const std::string digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<uint8_t> out;
  uint32_t acc = 0;
  int bits = 0;
  for (char c : text) {
    if (c == '=') break;
    acc = acc << 6 | static_cast<uint32_t>(digits.find(c));
    if ((bits += 6) >= 8) out.push_back(static_cast<uint8_t>(acc >> (bits -= 8)));
  }
  return out;
}

TEST(SceneChannelsTest, TwoChannelsWithTheirSchemas) {
  ASSERT_EQ(scene_channels().size(), kSceneChannelKinds);
  EXPECT_EQ(scene_channels()[0].topic, "/map");
  EXPECT_EQ(scene_channels()[1].topic, "/points");
  for (const SceneChannelDef& c : scene_channels()) {
    const json schema = json::parse(scene_schema_json(c.schema));
    EXPECT_EQ(schema["title"], c.schema);
    EXPECT_TRUE(schema["properties"].contains("data"));
    EXPECT_TRUE(schema["properties"].contains("fields"));
  }
  EXPECT_THROW(scene_schema_json("foxglove.Nothing"), core::InternalError);
}

TEST(SceneChannelsTest, TheGridIsTheLayerCellForCellFromItsCorner) {
  const MapLayer m{.origin = {1.f, -2.f},
                   .cell = 0.5f,
                   .nx = 3,
                   .ny = 2,
                   .z = 0.25f,
                   .occupancy = {0, 100, 0, 100, 100, 0}};
  const json j = json::parse(map_json(3'000'000'007, m));
  EXPECT_EQ(j["timestamp"], json({{"sec", 3}, {"nsec", 7}}));
  EXPECT_EQ(j["frame_id"], "world");
  EXPECT_FLOAT_EQ(j["pose"]["position"]["x"].get<float>(), 0.75f);
  EXPECT_FLOAT_EQ(j["pose"]["position"]["y"].get<float>(), -2.25f);
  EXPECT_FLOAT_EQ(j["pose"]["position"]["z"].get<float>(), 0.25f);
  EXPECT_EQ(j["pose"]["orientation"]["w"], 1);
  EXPECT_EQ(j["column_count"], 3);
  EXPECT_EQ(j["row_stride"], 3);
  EXPECT_EQ(j["cell_stride"], 1);
  EXPECT_FLOAT_EQ(j["cell_size"]["x"].get<float>(), 0.5f);
  EXPECT_EQ(j["fields"], json::array({{{"name", "occupancy"}, {"offset", 0}, {"type", 1}}}));
  EXPECT_EQ(decode(j["data"]), m.occupancy);
}

TEST(SceneChannelsTest, AGridOfTheWrongSizeIsABug) {
  EXPECT_THROW(map_json(0, {.nx = 2, .ny = 2, .occupancy = {0, 0, 0}}), core::InternalError);
}

TEST(SceneChannelsTest, ThePointCloudPacksPositionsAndColours) {
  const std::vector<float> points = {1.f,  2.f,  3.f, 1.f, 0.f,  0.5f,  //
                                     -4.f, 5.5f, 0.f, 2.f, -1.f, 0.2f};
  const json j = json::parse(points_json(0, points));
  EXPECT_EQ(j["point_stride"], 16);
  ASSERT_EQ(j["fields"].size(), 7u);
  EXPECT_EQ(j["fields"][2], json({{"name", "z"}, {"offset", 8}, {"type", 7}}));
  EXPECT_EQ(j["fields"][3], json({{"name", "red"}, {"offset", 12}, {"type", 1}}));
  const std::vector<uint8_t> data = decode(j["data"]);
  ASSERT_EQ(data.size(), 32u);
  float xyz[3];
  std::memcpy(xyz, data.data() + 16, sizeof xyz);
  EXPECT_EQ(xyz[0], -4.f);
  EXPECT_EQ(xyz[1], 5.5f);
  EXPECT_EQ(xyz[2], 0.f);
  EXPECT_EQ(std::vector<uint8_t>(data.begin() + 12, data.begin() + 16),
            (std::vector<uint8_t>{255, 0, 128, 255}));
  EXPECT_EQ(std::vector<uint8_t>(data.begin() + 28, data.begin() + 32),
            (std::vector<uint8_t>{255, 0, 51, 255}));  // clamped to 0..1 first
  EXPECT_THROW(points_json(0, std::vector<float>(5)), core::InternalError);
}

}  // namespace
}  // namespace skytopia::server::foxglove
