// `skytopia scene ...`: list, generate, import and inspect scenes.
#pragma once

namespace CLI {
class App;
}

namespace skytopia::server {

/// Registers the `scene` verb and its sub-verbs on `app`.
void add_scene_commands(CLI::App& app);

}  // namespace skytopia::server
