# The skytopia binary as a user runs it (cli_test_util.h starts it): one test per verb family.
find_package(SQLite3 REQUIRED)
sky_test(scene_cli_test SOURCES scene_cli_test.cpp LIBS skytopia_core skytopia_render LABELS integration)
sky_test(eval_cli_test SOURCES eval_cli_test.cpp LIBS skytopia_core LABELS integration)
sky_test(collect_cli_test SOURCES collect_cli_test.cpp LIBS skytopia_core LABELS "integration;slow")
sky_test(policy_cli_test SOURCES policy_cli_test.cpp LIBS skytopia_core skytopia_eval skytopia_render LABELS integration)
target_compile_definitions(collect_cli_test PRIVATE
  SKYTOPIA_SHARD_READER="${PROJECT_SOURCE_DIR}/scripts/read_shards.py")
sky_test(serve_cli_test SOURCES serve_cli_test.cpp LIBS skytopia_station sky_ws_test_client SQLite::SQLite3 LABELS integration)
# `export`: recorded episodes as MCAP, read back with the spec checker of tests/server/mcap.
sky_test(export_cli_test SOURCES export_cli_test.cpp LIBS skytopia_station sky_mcap_check SQLite::SQLite3 LABELS integration)
# The DDS verbs: sim-node, worker, and eval over workers and a remote vehicle.
sky_test(dds_cli_test SOURCES dds_cli_test.cpp LIBS skytopia_core LABELS integration)
foreach(t scene_cli_test eval_cli_test collect_cli_test policy_cli_test serve_cli_test dds_cli_test
          export_cli_test)
  add_dependencies(${t} skytopia)
endforeach()
