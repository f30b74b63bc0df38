# skytopia::server::mcap: MCAP files. The format's writer (mcap_writer, pure: bytes out), the
# Foxglove channels and schemas of a flight (flight_channels, shared with the live endpoint), and
# recorded episodes from the station's store written on them (episode_mcap).
find_package(ZLIB REQUIRED)
add_library(skytopia_mcap STATIC
  mcap_writer.cpp
  flight_channels.cpp
  episode_mcap.cpp
)
target_link_libraries(skytopia_mcap
  PUBLIC skytopia_station skytopia_eval skytopia_render skytopia_physics skytopia_core
         nlohmann_json::nlohmann_json
  PRIVATE ZLIB::ZLIB)
