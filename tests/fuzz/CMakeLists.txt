# One fuzz target per parser that reads what a user or a client gives us (docs/testing.md,
# "Fuzzing"). Each <name>.cpp defines LLVMFuzzerTestOneInput, and corpus/<name>/ holds its seeds
# and every input that ever crashed it.
#   The fuzz preset (SKYTOPIA_FUZZ, clang): fuzz_<name> is a libFuzzer binary with ASan and UBSan;
#     scripts/fuzz.sh runs the campaign.
#   The test builds: fuzz_<name> replays its corpus once (replay_main.cpp), a unit test, so every
#     finding stays a regression test in the dev and asan suites.
add_library(sky_fuzz_input STATIC fuzz_input.cpp)
target_include_directories(sky_fuzz_input PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sky_fuzz_input PUBLIC skytopia_core)

function(sky_fuzz name)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  if(SKYTOPIA_FUZZ)
    add_executable(fuzz_${name} ${name}.cpp)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_${name} ${name}.cpp replay_main.cpp)
    add_test(NAME fuzz_replay.${name}
             COMMAND fuzz_${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    set_tests_properties(fuzz_replay.${name} PROPERTIES LABELS unit)
  endif()
  target_link_libraries(fuzz_${name} PRIVATE sky_fuzz_input ${F_LIBS})
endfunction()

sky_fuzz(gaussian_ply LIBS skytopia_scene)
sky_fuzz(splat LIBS skytopia_scene)
sky_fuzz(mesh_obj LIBS skytopia_scene)
sky_fuzz(mesh_ply LIBS skytopia_scene)
sky_fuzz(scene_json LIBS skytopia_scene)
sky_fuzz(episodes LIBS skytopia_eval)
sky_fuzz(demonstrations LIBS skytopia_eval)
sky_fuzz(ws_request LIBS skytopia_station)
sky_fuzz(foxglove_ws LIBS skytopia_foxglove)
sky_fuzz(http_target LIBS skytopia_station)
sky_fuzz(dds_messages LIBS skytopia_dds)
sky_fuzz(checkpoint_meta LIBS skytopia_policy_files)
