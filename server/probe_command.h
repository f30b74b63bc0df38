// `skytopia probe`: the shortcut and displacement probes of a trained policy (policy/probes.h).
#pragma once

namespace CLI {
class App;
}

namespace skytopia::server {

void add_probe_command(CLI::App& app);

}  // namespace skytopia::server
