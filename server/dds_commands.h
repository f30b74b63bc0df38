// The DDS verbs: `skytopia sim-node` (the simulator as a DDS vehicle) and `skytopia worker`
// (evaluation jobs from the domain).
#pragma once

namespace CLI {
class App;
}

namespace skytopia::server {

void add_dds_commands(CLI::App& app);

}  // namespace skytopia::server
