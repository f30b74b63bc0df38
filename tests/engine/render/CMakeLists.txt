sky_test(camera_test SOURCES camera_test.cpp LIBS skytopia_render LABELS unit)
sky_test(tile_rasterizer_test SOURCES tile_rasterizer_test.cpp LIBS skytopia_render skytopia_scene LABELS unit)
sky_test(gl_renderer_test SOURCES gl_renderer_test.cpp LIBS skytopia_render skytopia_scene LABELS integration)
sky_test(top_down_map_test SOURCES top_down_map_test.cpp LIBS skytopia_render skytopia_scene LABELS unit)
