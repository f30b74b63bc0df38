// `skytopia collect`: training flights on train scenes (the expert with DART noise, or a DAgger
// round of a learner, always labelled by the expert), in the shards of
// engine/eval/demonstrations.h.
#pragma once

namespace CLI {
class App;
}

namespace skytopia::server {

void add_collect_command(CLI::App& app);

}  // namespace skytopia::server
