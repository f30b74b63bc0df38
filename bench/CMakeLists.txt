find_package(benchmark REQUIRED)

add_executable(bench_scene bench_scene.cpp)
target_link_libraries(bench_scene PRIVATE skytopia_scene benchmark::benchmark)
set_target_properties(bench_scene PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
