#include "server/scene_commands.h"

#include <CLI/CLI.hpp>

namespace skytopia::server {

void add_scene_commands(CLI::App& app) {
  CLI::App* scene = app.add_subcommand("scene", "List, generate, import and inspect scenes");
  scene->require_subcommand(1);
}

}  // namespace skytopia::server
