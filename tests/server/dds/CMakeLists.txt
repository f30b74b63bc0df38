# Tests for skytopia::server::dds: the types and the loopback round trip between two processes.
sky_test(dds_test SOURCES dds_test.cpp LIBS skytopia_dds LABELS unit)
