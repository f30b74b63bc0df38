# skytopia::nav: occupancy grid, A*, path smoothing, geodesic distance, episode sampler and the
# privileged expert, the reactive depth agent, the waypoint tracker waypoint policies share with it, and the scene cache
# (a scene with its grid and renderer) that every flight loads its scene from.
add_library(skytopia_nav
  occupancy_grid.cpp
  planner.cpp
  difficulty.cpp
  episode_plan.cpp
  episode_sampler.cpp
  expert_agent.cpp
  reactive_agent.cpp
  scene_cache.cpp
  waypoint_tracker.cpp
)
target_link_libraries(skytopia_nav
  PUBLIC skytopia_core skytopia_scene skytopia_render skytopia_eval Eigen3::Eigen)
