# skytopia::server::mcap: MCAP files. The format's writer (mcap_writer, pure: bytes out), the
# Foxglove channels of a flight (server/foxglove, shared with the live endpoint) fed from the
# store's rows (flight_channels), and recorded episodes written on them (episode_mcap).
find_package(ZLIB REQUIRED)
add_library(skytopia_mcap STATIC
  mcap_writer.cpp
  flight_channels.cpp
  episode_mcap.cpp
)
target_link_libraries(skytopia_mcap
  PUBLIC skytopia_foxglove skytopia_station skytopia_eval skytopia_render skytopia_physics skytopia_core
         nlohmann_json::nlohmann_json
  PRIVATE ZLIB::ZLIB)
