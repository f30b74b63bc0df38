// `skytopia collect`: expert demonstrations on training scenes, in the format of
// engine/eval/demonstrations.h.
#pragma once

namespace CLI {
class App;
}

namespace skytopia::server {

void add_collect_command(CLI::App& app);

}  // namespace skytopia::server
