# Tests for skytopia::server::foxglove: the Foxglove WebSocket protocol's pure parts, base64 and the
# scene's channels. The flight channels' messages are checked through the MCAP export
# (tests/server/mcap) and the live endpoint (tests/server/station/foxglove_live_test.cpp).
sky_test(ws_protocol_test SOURCES ws_protocol_test.cpp LIBS skytopia_foxglove LABELS unit)
sky_test(base64_test SOURCES base64_test.cpp LIBS skytopia_foxglove LABELS unit)
sky_test(scene_channels_test SOURCES scene_channels_test.cpp LIBS skytopia_foxglove LABELS unit)
