# The skytopia binary as a user runs it (cli_test_util.h starts it).
sky_test(scene_cli_test SOURCES scene_cli_test.cpp LIBS skytopia_core skytopia_render LABELS integration)
sky_test(eval_cli_test SOURCES eval_cli_test.cpp LIBS skytopia_core LABELS integration)
sky_test(collect_cli_test SOURCES collect_cli_test.cpp LIBS skytopia_core LABELS "integration;slow")
sky_test(policy_cli_test SOURCES policy_cli_test.cpp LIBS skytopia_core skytopia_eval LABELS integration)
target_compile_definitions(collect_cli_test PRIVATE
  SKYTOPIA_SHARD_READER="${PROJECT_SOURCE_DIR}/scripts/read_shards.py")
foreach(t scene_cli_test eval_cli_test collect_cli_test policy_cli_test)
  add_dependencies(${t} skytopia)
endforeach()

# Ground-station pieces, linked directly: only the station target, and the agents where a test
# flies them. The Beast test clients are compiled once.
add_library(sky_ws_test_client STATIC ws_test_client.cpp)
target_include_directories(sky_ws_test_client PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sky_ws_test_client PUBLIC Threads::Threads)
sky_test(topic_bus_test SOURCES topic_bus_test.cpp LIBS skytopia_station LABELS unit)
sky_test(episode_store_test SOURCES episode_store_test.cpp LIBS skytopia_station LABELS unit)
sky_test(http_server_test SOURCES http_server_test.cpp LIBS skytopia_station sky_ws_test_client LABELS unit)
sky_test(ground_station_test SOURCES ground_station_test.cpp LIBS skytopia_station skytopia_agents sky_ws_test_client LABELS integration)
target_compile_definitions(ground_station_test PRIVATE
  SKYTOPIA_PROTOCOL_JSON="${PROJECT_SOURCE_DIR}/server/protocol.json")
sky_test(serve_cli_test SOURCES serve_cli_test.cpp LIBS skytopia_station sky_ws_test_client LABELS integration)
add_dependencies(serve_cli_test skytopia)

# DDS: the types and the loopback round trip, then the verbs that use it.
sky_test(dds_test SOURCES dds/dds_test.cpp LIBS skytopia_dds LABELS unit)
sky_test(dds_cli_test SOURCES dds_cli_test.cpp LIBS skytopia_core LABELS integration)
add_dependencies(dds_cli_test skytopia)
sky_test(dds_bridge_test SOURCES dds_bridge_test.cpp LIBS skytopia_station skytopia_agents LABELS integration)
add_dependencies(dds_bridge_test skytopia)

# The edge's pieces on their own, then the hostile-client suite through the real edge.
sky_test(static_files_test SOURCES static_files_test.cpp LIBS skytopia_station LABELS unit)
sky_test(rate_limiter_test SOURCES rate_limiter_test.cpp LIBS skytopia_station LABELS unit)
sky_test(hostile_client_test SOURCES hostile_client_test.cpp LIBS skytopia_station skytopia_agents sky_ws_test_client LABELS integration)
