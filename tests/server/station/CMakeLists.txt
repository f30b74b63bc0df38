# Tests for skytopia::server::station, linked directly: only the station target, and the agents
# where a test flies them. The Beast test clients are compiled once (serve_cli_test uses them too).
add_library(sky_ws_test_client STATIC ws_test_client.cpp)
target_include_directories(sky_ws_test_client PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sky_ws_test_client PUBLIC Threads::Threads)
sky_test(topic_bus_test SOURCES topic_bus_test.cpp LIBS skytopia_station LABELS unit)
sky_test(episode_store_test SOURCES episode_store_test.cpp LIBS skytopia_station LABELS unit)
sky_test(flight_recorder_test SOURCES flight_recorder_test.cpp LIBS skytopia_station LABELS unit)
sky_test(http_server_test SOURCES http_server_test.cpp LIBS skytopia_station sky_ws_test_client LABELS unit)
# It downloads a recording as MCAP through the export serve hands the station (server/mcap).
sky_test(ground_station_test SOURCES ground_station_test.cpp LIBS skytopia_station skytopia_mcap sky_mcap_check sky_ws_test_client LABELS integration)
target_compile_definitions(ground_station_test PRIVATE
  SKYTOPIA_PROTOCOL_JSON="${PROJECT_SOURCE_DIR}/server/protocol.json")

# The DDS bridge flies a sim-node started as a child process.
sky_test(dds_bridge_test SOURCES dds_bridge_test.cpp LIBS skytopia_station skytopia_agents LABELS integration)
add_dependencies(dds_bridge_test skytopia)

# The edge's pieces on their own, then the hostile-client suite through the real edge.
sky_test(static_files_test SOURCES static_files_test.cpp LIBS skytopia_station LABELS unit)
sky_test(rate_limiter_test SOURCES rate_limiter_test.cpp LIBS skytopia_station LABELS unit)
sky_test(secret_test SOURCES secret_test.cpp LIBS skytopia_station LABELS unit)
sky_test(scene_assets_test SOURCES scene_assets_test.cpp LIBS skytopia_station LABELS unit)
sky_test(hostile_http_test SOURCES hostile_http_test.cpp LIBS skytopia_station sky_ws_test_client LABELS integration)
sky_test(hostile_client_test SOURCES hostile_client_test.cpp LIBS skytopia_station sky_ws_test_client LABELS integration)
# The live Foxglove endpoint through the real edge, flown by the built-in expert.
sky_test(foxglove_live_test SOURCES foxglove_live_test.cpp LIBS skytopia_station sky_ws_test_client LABELS integration)
