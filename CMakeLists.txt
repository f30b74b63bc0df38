cmake_minimum_required(VERSION 3.25)
project(skytopia VERSION 0.1.0 LANGUAGES C CXX)  # C: the DDS types idlc generates

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(SKYTOPIA_BUILD_TESTS "Build the GoogleTest suites" ON)
option(SKYTOPIA_BUILD_BENCH "Build the Google Benchmark binaries" ON)
option(SKYTOPIA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# Parsing torch/torch.h takes about 20 s per translation unit; compiling the torch sources of
# policy/ and of its tests as one unit each parses it once. Turn it off for quick rebuilds of a
# single source.
option(SKYTOPIA_UNITY_TORCH "Compile the torch sources of a target as one translation unit" ON)

# ccache, when it is installed, launches the compilers. Its cache lives outside the clone
# (~/.cache/ccache), and paths are hashed relative to the source folder, so a fresh clone elsewhere
# on the same machine (CI's) recompiles only what changed. SKYTOPIA_CCACHE=OFF turns it off.
option(SKYTOPIA_CCACHE "Launch the compilers through ccache when it is installed" ON)
find_program(SKYTOPIA_CCACHE_PROGRAM ccache)
# (ccache keeps its cache under $HOME unless CCACHE_DIR says where; with neither it is not used.)
if(SKYTOPIA_CCACHE AND SKYTOPIA_CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER AND
   (DEFINED ENV{CCACHE_DIR} OR DEFINED ENV{HOME}))
  set(launcher ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${PROJECT_SOURCE_DIR} CCACHE_NOHASHDIR=1
               ${SKYTOPIA_CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${launcher})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${launcher})
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

add_compile_options(-Wall -Wextra -Wpedantic)
if(SKYTOPIA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
option(SKYTOPIA_TSAN "Build with ThreadSanitizer (the tsan preset builds only the concurrent tests)" OFF)
if(SKYTOPIA_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -Wno-tsan)  # Asio's fences
  add_link_options(-fsanitize=thread)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

# The fuzz preset builds the fuzz targets (tests/fuzz) and only the libraries they test, with
# clang's libFuzzer and ASan + UBSan: no torch, CLI or test suites (of policy/, only its plain
# C++ files).
option(SKYTOPIA_FUZZ "Build only the libFuzzer targets of tests/fuzz (clang)" OFF)
if(SKYTOPIA_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  add_subdirectory(engine)
  add_subdirectory(server/dds)
  add_subdirectory(server/foxglove)
  add_subdirectory(server/station)
  add_subdirectory(policy)
  add_subdirectory(tests/fuzz)
  return()
endif()
find_package(Torch REQUIRED)  # policy/ only; its imported targets must be visible to every linker of it

add_subdirectory(engine)
add_subdirectory(policy)
add_subdirectory(policy/baselines)
add_subdirectory(server)

if(SKYTOPIA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SKYTOPIA_BUILD_BENCH)
  add_subdirectory(bench)
endif()
