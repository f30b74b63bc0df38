// `skytopia episodes sample`, `skytopia eval` and `skytopia collect`: episode files, closed-loop
// evaluation with the paper's protocol, and expert data collection.
#pragma once

namespace CLI {
class App;
}

namespace skytopia::server {

/// Registers the `episodes`, `eval` and `collect` verbs on `app`.
void add_eval_commands(CLI::App& app);

}  // namespace skytopia::server
