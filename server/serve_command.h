// `skytopia serve`: the ground station on HTTP and WebSocket.
#pragma once

namespace CLI {
class App;
}

namespace skytopia::server {

void add_serve_command(CLI::App& app);

}  // namespace skytopia::server
