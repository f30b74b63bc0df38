# skytopia::server: the `skytopia` command line and the ground-station server. Everything but main()
# is the skytopia_server library, so tests can link the pieces they exercise.
find_package(SQLite3 REQUIRED)
add_library(skytopia_server STATIC
  progress.cpp
  scene_args.cpp
  scene_commands.cpp
  render_commands.cpp
  agents.cpp
  eval_commands.cpp
  collect_command.cpp
  # ground station
  topic_bus.cpp
  episode_store.cpp
  http_server.cpp
  ground_station.cpp
  serve_command.cpp
)
# The built web client `serve` offers by default.
set_source_files_properties(serve_command.cpp PROPERTIES
  COMPILE_DEFINITIONS SKYTOPIA_WEB_DIR="${PROJECT_SOURCE_DIR}/web/dist")
target_link_libraries(skytopia_server
  PUBLIC skytopia_scene skytopia_render skytopia_physics skytopia_eval skytopia_nav
         CLI11::CLI11 nlohmann_json::nlohmann_json SQLite::SQLite3 Threads::Threads)

add_executable(skytopia main.cpp)
target_compile_definitions(skytopia PRIVATE SKYTOPIA_VERSION="${PROJECT_VERSION}")
target_link_libraries(skytopia PRIVATE skytopia_server)
