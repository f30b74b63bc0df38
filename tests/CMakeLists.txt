find_package(GTest REQUIRED)
include(GoogleTest)

# Every suite gets the real-world 3DGS fixtures (tests/data, README.md there) and the skytopia binary's path.
set(SKYTOPIA_TESTDATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")

# Each test process gets a scratch folder of its own for ::testing::TempDir().
add_library(sky_test_main STATIC test_main.cpp)
target_link_libraries(sky_test_main PUBLIC GTest::gtest)

# sky_test(NAME SOURCES... LIBS libs... LABELS labels...)
function(sky_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest sky_test_main)
  target_compile_definitions(${name} PRIVATE
    SKYTOPIA_TESTDATA_DIR="${SKYTOPIA_TESTDATA_DIR}"
    SKYTOPIA_BIN="$<TARGET_FILE:skytopia>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  # gtest_discover_tests flattens a PROPERTIES list, so several labels ("unit;slow") are set from an
  # include file that runs after discovery, on every test it found.
  set(labels_file "${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake")
  file(WRITE "${labels_file}" "set_tests_properties(\${${name}_TESTS} PROPERTIES LABELS \"${T_LABELS}\")\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${labels_file}")
endfunction()

add_subdirectory(engine)
add_subdirectory(policy)
add_subdirectory(server)
add_subdirectory(web)
add_subdirectory(fuzz)
