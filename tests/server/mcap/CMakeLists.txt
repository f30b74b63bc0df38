# Tests for skytopia::server::mcap. mcap_check reads an MCAP file back and checks it against the
# specification, written apart from the writer; the CLI test uses it too. sample_recording.h makes
# recorded flights in a store (the export bench uses it as well).
add_library(sky_mcap_check STATIC mcap_check.cpp)
target_link_libraries(sky_mcap_check PUBLIC skytopia_core)
sky_test(mcap_writer_test SOURCES mcap_writer_test.cpp LIBS skytopia_mcap sky_mcap_check LABELS unit)
sky_test(episode_mcap_test SOURCES episode_mcap_test.cpp LIBS skytopia_mcap sky_mcap_check LABELS unit)
# The same recordings in a database file, for the Node test that reads exports with @mcap/core
# (tests/web/CMakeLists.txt registers it).
add_executable(make_sample_db make_sample_db.cpp)
target_link_libraries(make_sample_db PRIVATE skytopia_station)
