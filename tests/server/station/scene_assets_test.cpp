// What a client reads back from the map answer: the free cells of its largest region.
#include "server/station/scene_assets.h"

#include <gtest/gtest.h>

namespace skytopia::server::station {
namespace {

TEST(LargestRegionCells, AreTheCentresOfTheBiggestRegionRowByRow) {
  // 3 x 2 cells of 0.5 m from (10, 20): region 0 has three cells, region 1 one, one is blocked.
  const nlohmann::json map = {{"grid",
                               {{"origin", {10.0, 20.0}},
                                {"cell", 0.5},
                                {"nx", 3},
                                {"ny", 2},
                                {"region", {1, 0, 0, -1, 0, 1}}}}};
  const std::vector<Eigen::Vector2f> cells = largest_region_cells(map);
  ASSERT_EQ(cells.size(), 3u);
  EXPECT_TRUE(cells[0].isApprox(Eigen::Vector2f(10.5f, 20.0f)));
  EXPECT_TRUE(cells[1].isApprox(Eigen::Vector2f(11.0f, 20.0f)));
  EXPECT_TRUE(cells[2].isApprox(Eigen::Vector2f(10.5f, 20.5f)));
  EXPECT_TRUE(largest_region_cells(
                  {{"grid", {{"origin", {0, 0}}, {"cell", 1}, {"nx", 1}, {"region", {-1}}}}})
                  .empty());
}

}  // namespace
}  // namespace skytopia::server::station
