# skytopia::nav: occupancy grid, A*, path smoothing, geodesic distance, episode sampler and the
# privileged expert, and the waypoint tracker waypoint policies share with it.
add_library(skytopia_nav
  occupancy_grid.cpp
  planner.cpp
  difficulty.cpp
  episode_plan.cpp
  episode_sampler.cpp
  expert_agent.cpp
  waypoint_tracker.cpp
)
target_link_libraries(skytopia_nav
  PUBLIC skytopia_core skytopia_scene skytopia_eval Eigen3::Eigen)
