# skytopia::server::station: the ground station. The topic bus and the recorder's store, the HTTP
# and WebSocket edge with its limits, the flights, the live Foxglove endpoint and the DDS bridge.
# Its agents are handed to it (eval::AgentRoster), so nothing here links policy code.
find_package(SQLite3 REQUIRED)
add_library(skytopia_station STATIC
  topic_bus.cpp
  episode_store.cpp
  flight_recorder.cpp
  http_server.cpp
  static_files.cpp
  rate_limiter.cpp
  secret.cpp
  frame_message.cpp
  scene_assets.cpp
  ground_station.cpp
  ground_station_http.cpp
  ground_station_ws.cpp
  foxglove_live.cpp
  flight_request.cpp
  dds_bridge.cpp
)
# The constants shared with the web client, written once in server/protocol.json (PROTOCOL.md).
set(protocol_file ${CMAKE_CURRENT_SOURCE_DIR}/../protocol.json)
file(READ ${protocol_file} protocol_json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${protocol_file})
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
  ${CMAKE_CURRENT_BINARY_DIR}/generated/server/station/protocol_constants.h @ONLY)
target_include_directories(skytopia_station PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(skytopia_station
  PUBLIC skytopia_foxglove skytopia_eval skytopia_nav skytopia_scene skytopia_render skytopia_dds
         nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE SQLite::SQLite3)
