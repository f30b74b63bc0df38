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
  train_command.cpp
  bench_command.cpp
  probe_command.cpp
  eval_runs.cpp
  benchmarks.cpp
  eval_workers.cpp
  dds_commands.cpp
  # ground station
  topic_bus.cpp
  episode_store.cpp
  http_server.cpp
  static_files.cpp
  rate_limiter.cpp
  frame_message.cpp
  scene_assets.cpp
  ground_station.cpp
  ground_station_http.cpp
  serve_command.cpp
  dds_bridge.cpp
)
# Where the bundled policies and the shipped configs are.
set_source_files_properties(agents.cpp benchmarks.cpp PROPERTIES COMPILE_DEFINITIONS
  "SKYTOPIA_ASSETS_DIR=\"${PROJECT_SOURCE_DIR}/assets\"")
set_source_files_properties(train_command.cpp bench_command.cpp PROPERTIES COMPILE_DEFINITIONS
  "SKYTOPIA_POLICY_CONFIGS=\"${PROJECT_SOURCE_DIR}/policy/configs\"")
# The built web client `serve` offers by default.
set_source_files_properties(serve_command.cpp PROPERTIES COMPILE_DEFINITIONS
  "SKYTOPIA_WEB_DIR=\"${PROJECT_SOURCE_DIR}/web/dist\";SKYTOPIA_VERSION=\"${PROJECT_VERSION}\"")
# The constants shared with the web client, written once in protocol.json (see PROTOCOL.md).
file(READ protocol.json protocol_json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS protocol.json)
foreach(key frame_magic frame_header_bytes max_message_bytes control_rate_hz min_speed max_speed
            max_compare_agents)
  string(JSON ${key} GET "${protocol_json}" ${key})
endforeach()
foreach(list client_ops operator_ops server_ops)
  string(JSON n LENGTH "${protocol_json}" ${list})
  set(${list}_count ${n})
  set(${list} "")
  math(EXPR last "${n} - 1")
  foreach(i RANGE ${last})
    string(JSON op GET "${protocol_json}" ${list} ${i})
    list(APPEND ${list} "\"${op}\"")
  endforeach()
  list(JOIN ${list} ", " ${list})
endforeach()
configure_file(protocol_constants.h.in
  ${CMAKE_CURRENT_BINARY_DIR}/generated/server/protocol_constants.h @ONLY)
target_include_directories(skytopia_server PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(skytopia_server
  PUBLIC skytopia_scene skytopia_render skytopia_physics skytopia_eval skytopia_nav skytopia_policy skytopia_baselines skytopia_dds
         CLI11::CLI11 nlohmann_json::nlohmann_json SQLite::SQLite3 Threads::Threads)

add_executable(skytopia main.cpp)
target_compile_definitions(skytopia PRIVATE SKYTOPIA_VERSION="${PROJECT_VERSION}")
target_link_libraries(skytopia PRIVATE skytopia_server)
