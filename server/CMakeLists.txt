# skytopia::server: the `skytopia` command line (and, later, the ground-station server).
add_executable(skytopia
  main.cpp
  scene_commands.cpp
  render_commands.cpp
  progress.cpp
)
target_compile_definitions(skytopia PRIVATE SKYTOPIA_VERSION="${PROJECT_VERSION}")
target_link_libraries(skytopia PRIVATE skytopia_scene skytopia_render CLI11::CLI11 nlohmann_json::nlohmann_json)
