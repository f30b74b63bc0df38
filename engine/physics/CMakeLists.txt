# skytopia::physics: the quadrotor's Bullet rigid body, motor lag, drag, velocity / yaw-rate
# controller with altitude hold, SDF collision and out-of-bounds.
find_package(Bullet REQUIRED)
add_library(skytopia_physics
  quadrotor.cpp
)
target_link_libraries(skytopia_physics
  PUBLIC skytopia_core skytopia_scene Eigen3::Eigen
  PRIVATE ${BULLET_LIBRARIES})
target_include_directories(skytopia_physics SYSTEM PRIVATE ${BULLET_INCLUDE_DIRS})
