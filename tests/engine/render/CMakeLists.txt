sky_test(camera_test SOURCES camera_test.cpp LIBS skytopia_render LABELS unit)
