# skytopia::server::agents: every agent by name (the expert, the goal follower, the installed
# policies), one evaluation run flown the same way everywhere, and the DDS workers that fly them.
add_library(skytopia_agents STATIC
  agents.cpp
  eval_runs.cpp
  eval_workers.cpp
)
# Where the bundled policies are.
set_source_files_properties(agents.cpp PROPERTIES COMPILE_DEFINITIONS
  "SKYTOPIA_ASSETS_DIR=\"${PROJECT_SOURCE_DIR}/assets\"")
target_link_libraries(skytopia_agents
  PUBLIC skytopia_eval skytopia_nav skytopia_scene skytopia_render skytopia_dds
  PRIVATE skytopia_policy skytopia_baselines nlohmann_json::nlohmann_json)
