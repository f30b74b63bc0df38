#include "engine/scene/collision_mesh.h"

#include <gtest/gtest.h>

#include "engine/core/error.h"

namespace skytopia::scene {
namespace {

CollisionMesh unit_triangle() {
  CollisionMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.triangles = {{0, 1, 2}};
  return m;
}

TEST(CollisionMesh, AreaBoundsAppend) {
  CollisionMesh m = unit_triangle();
  EXPECT_DOUBLE_EQ(m.area(), 0.5);
  m.append(unit_triangle());
  ASSERT_EQ(m.triangle_count(), 2u);
  EXPECT_EQ(m.triangles[1], (CollisionMesh::Triangle{3, 4, 5}));
  EXPECT_EQ(m.bounds().max, Eigen::Vector3f(1, 1, 0));
  EXPECT_NO_THROW(m.validate("m"));
}

TEST(CollisionMesh, ValidateRejectsBadIndices) {
  CollisionMesh m = unit_triangle();
  m.triangles[0][2] = 7;
  try {
    m.validate("room.obj");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.input(), "room.obj");
    EXPECT_NE(std::string(e.what()).find("vertex 7"), std::string::npos);
  }
  m = unit_triangle();
  m.triangles[0] = {1, 1, 2};
  EXPECT_THROW(m.validate("m"), core::InputError);
  m = unit_triangle();
  m.vertices[1].x() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(m.validate("m"), core::InputError);
  EXPECT_THROW(CollisionMesh{}.validate("m"), core::InputError);
}

}  // namespace
}  // namespace skytopia::scene
