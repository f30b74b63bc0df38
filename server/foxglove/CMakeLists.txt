# skytopia::server::foxglove: what Foxglove and Lichtblick see of a flight, apart from any I/O. The
# channels and JSON schemas of a flight (flight_channels), which the MCAP export (server/mcap) and
# the station's live endpoint share, the scene's map and point cloud (scene_channels, live only),
# and the pure parts of the Foxglove WebSocket protocol (ws_protocol). It links no station code, so
# both of those can link it.
add_library(skytopia_foxglove STATIC
  base64.cpp
  flight_channels.cpp
  scene_channels.cpp
  ws_protocol.cpp
)
target_link_libraries(skytopia_foxglove
  PUBLIC skytopia_eval skytopia_render skytopia_core nlohmann_json::nlohmann_json)
