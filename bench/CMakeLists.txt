find_package(benchmark REQUIRED)

add_executable(bench_scene bench_scene.cpp)
target_link_libraries(bench_scene PRIVATE skytopia_scene benchmark::benchmark)
set_target_properties(bench_scene PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)

# The naive OpenGL baseline bench_render measures the renderers against: depth-sorted instanced
# quads without tiles, as browser splat viewers draw them.
find_package(OpenGL REQUIRED COMPONENTS OpenGL)
add_library(naive_splat_gl STATIC naive_splat_gl.cpp)
target_link_libraries(naive_splat_gl PUBLIC skytopia_render PRIVATE OpenGL::OpenGL)

add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE naive_splat_gl skytopia_render skytopia_scene CLI11::CLI11)
set_target_properties(bench_render PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)

add_executable(bench_sim bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE skytopia_nav skytopia_eval skytopia_physics skytopia_render skytopia_scene CLI11::CLI11)
set_target_properties(bench_sim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)

# The DDS camera topic between two processes (bench_dds.cpp says what it prints).
add_executable(bench_dds bench_dds.cpp)
target_link_libraries(bench_dds PRIVATE skytopia_dds skytopia_scene skytopia_render CLI11::CLI11)
set_target_properties(bench_dds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)

# `skytopia export` of a recorded 60 s flight to MCAP (bench_mcap.cpp says what it prints).
add_executable(bench_mcap bench_mcap.cpp)
target_link_libraries(bench_mcap PRIVATE skytopia_mcap skytopia_render benchmark::benchmark)
set_target_properties(bench_mcap PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)

# Soak of a `skytopia serve` process: one operator flying back to back, N viewers (soak_station.cpp
# says what it prints).
add_executable(soak_station soak_station.cpp)
target_link_libraries(soak_station PRIVATE skytopia_station CLI11::CLI11)
target_compile_definitions(soak_station PRIVATE SKYTOPIA_BIN="$<TARGET_FILE:skytopia>")
add_dependencies(soak_station skytopia)
set_target_properties(soak_station PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
