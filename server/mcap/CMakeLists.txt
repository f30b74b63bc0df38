# skytopia::server::mcap: MCAP files. The format's writer (mcap_writer, pure: bytes out).
find_package(ZLIB REQUIRED)
add_library(skytopia_mcap STATIC
  mcap_writer.cpp
)
target_link_libraries(skytopia_mcap PUBLIC skytopia_core PRIVATE ZLIB::ZLIB)
