// `skytopia scene render` and `skytopia scene map`: camera views and top-down maps as PNG files.
#pragma once

namespace CLI {
class App;
}

namespace skytopia::server::cli {

/// Registers `render` and `map` under the `scene` verb.
void add_render_commands(CLI::App& scene);

}  // namespace skytopia::server::cli
