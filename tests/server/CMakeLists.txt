sky_test(scene_cli_test SOURCES scene_cli_test.cpp LABELS integration)
add_dependencies(scene_cli_test skytopia)
