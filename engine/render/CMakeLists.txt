# skytopia::render: cameras, the Renderer interface and its backends.
add_library(skytopia_render
  camera.cpp
)
target_link_libraries(skytopia_render PUBLIC skytopia_core Eigen3::Eigen)
