# Header-only helpers shared by every engine library: the error policy, seeded randomness.
add_library(skytopia_core INTERFACE)
target_include_directories(skytopia_core INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(skytopia_core INTERFACE Eigen3::Eigen nlohmann_json::nlohmann_json)
