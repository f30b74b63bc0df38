# skytopia::server: the `skytopia` command line (and, later, the ground-station server).
add_executable(skytopia
  main.cpp
  progress.cpp
  scene_args.cpp
  scene_commands.cpp
  render_commands.cpp
  agents.cpp
  eval_commands.cpp
  collect_command.cpp
)
target_compile_definitions(skytopia PRIVATE SKYTOPIA_VERSION="${PROJECT_VERSION}")
target_link_libraries(skytopia PRIVATE
  skytopia_scene skytopia_render skytopia_physics skytopia_eval skytopia_nav
  CLI11::CLI11 nlohmann_json::nlohmann_json)
