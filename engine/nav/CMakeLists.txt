# skytopia::nav: occupancy grid, A*, path smoothing, geodesic distance, episode sampler and the
# privileged expert, the reactive depth agent, the flight map and the navigator that plans on it,
# the waypoint tracker waypoint policies share with the expert, and the scene cache (a scene with
# its grid and renderer) that every flight loads its scene from.
add_library(skytopia_nav
  occupancy_grid.cpp
  planner.cpp
  difficulty.cpp
  episode_plan.cpp
  episode_sampler.cpp
  expert_agent.cpp
  reactive_agent.cpp
  flight_map.cpp
  map_navigator.cpp
  map_picture.cpp
  scene_cache.cpp
  waypoint_tracker.cpp
)
target_link_libraries(skytopia_nav
  PUBLIC skytopia_core skytopia_scene skytopia_render skytopia_eval Eigen3::Eigen)
