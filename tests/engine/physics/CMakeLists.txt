# Tests for skytopia::physics.
sky_test(quadrotor_test SOURCES quadrotor_test.cpp LIBS skytopia_physics skytopia_scene LABELS unit)
sky_test(contact_test SOURCES contact_test.cpp LIBS skytopia_physics skytopia_scene LABELS unit)
