# Tests for skytopia::nav.
sky_test(occupancy_grid_test SOURCES occupancy_grid_test.cpp LIBS skytopia_nav skytopia_scene LABELS unit)
sky_test(difficulty_test SOURCES difficulty_test.cpp LIBS skytopia_nav LABELS unit)
sky_test(planner_test SOURCES planner_test.cpp LIBS skytopia_nav skytopia_scene LABELS unit)
sky_test(episode_plan_test SOURCES episode_plan_test.cpp LIBS skytopia_nav LABELS unit)
sky_test(episode_sampler_test SOURCES episode_sampler_test.cpp LIBS skytopia_nav skytopia_scene LABELS unit)
sky_test(expert_agent_test SOURCES expert_agent_test.cpp LIBS skytopia_nav skytopia_eval skytopia_scene LABELS integration)
sky_test(waypoint_tracker_test SOURCES waypoint_tracker_test.cpp LIBS skytopia_nav LABELS unit)
sky_test(scene_cache_test SOURCES scene_cache_test.cpp LIBS skytopia_nav skytopia_scene LABELS unit)
