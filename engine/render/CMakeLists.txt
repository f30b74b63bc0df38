# skytopia::render: cameras, the Renderer interface and its backends (CPU tile rasterizer, OpenGL
# through EGL), the per-pixel reference the tests hold them to, images and the top-down map.
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
# Debian's libopencv-{core,imgcodecs,imgproc}-dev ship no CMake package (only the full libopencv-dev
# does), so the three libraries are found directly.
find_path(OPENCV_INCLUDE_DIR opencv2/imgcodecs.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(module core imgcodecs imgproc)
  find_library(OPENCV_${module}_LIBRARY opencv_${module} REQUIRED)
  list(APPEND OPENCV_LIBRARIES ${OPENCV_${module}_LIBRARY})
endforeach()

add_library(skytopia_render
  camera.cpp
  frame.cpp
  renderer.cpp
  tile_rasterizer.cpp
  reference_renderer.cpp
  image_io.cpp
  top_down_map.cpp
  depth_picture.cpp
  # GL backend
  gl_context.cpp
  gl_renderer.cpp
)
target_link_libraries(skytopia_render
  PUBLIC skytopia_core skytopia_scene Eigen3::Eigen
  PRIVATE OpenGL::OpenGL OpenGL::EGL ${OPENCV_LIBRARIES} Threads::Threads)
target_include_directories(skytopia_render SYSTEM PRIVATE ${OPENCV_INCLUDE_DIR})

# -O3 (CMake's Release default) makes the tile rasterizer about 15% slower than -O2 here
# (bench_render, indoor-01 at 256², 2 threads: ~73 against ~86 fps), so it is held at -O2.
set_source_files_properties(tile_rasterizer.cpp PROPERTIES
  COMPILE_OPTIONS "$<$<CONFIG:Release>:-O2>")
