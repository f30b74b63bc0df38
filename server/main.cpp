// The one `skytopia` binary. Every verb is registered here (server/cli/commands.h); errors follow
// engine/core/error.h: bad input exits 2 with one line naming the input, internal errors exit 1.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>

#include "engine/core/error.h"
#include "server/cli/commands.h"

int main(int argc, char** argv) {
  using namespace skytopia;
  CLI::App app{
      "Skytopia Ground Station: monocular drone navigation in 3D Gaussian Splatting scenes"};
  app.set_version_flag("--version", std::string("skytopia ") + SKYTOPIA_VERSION);
  app.require_subcommand(1);
  server::cli::add_scene_command(app);
  server::cli::add_episodes_command(app);
  server::cli::add_eval_command(app);
  server::cli::add_collect_command(app);
  server::cli::add_serve_command(app);
  server::cli::add_export_command(app);
  server::cli::add_train_command(app);
  server::cli::add_pretrain_encoder_command(app);
  server::cli::add_train_depth_command(app);
  server::cli::add_bench_command(app);
  server::cli::add_probe_command(app);
  server::cli::add_sim_node_command(app);
  server::cli::add_worker_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "skytopia: " << e.what() << " (see --help)\n";
    return core::kExitBadInput;
  } catch (const core::InputError& e) {
    std::cerr << "skytopia: " << e.what() << "\n";
    return core::kExitBadInput;
  } catch (const std::filesystem::filesystem_error& e) {
    // A path the user gave that cannot be created, read or replaced (permissions, a full disk).
    std::cerr << "skytopia: " << e.path1().string() << ": " << e.code().message() << "\n";
    return core::kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "skytopia: internal error: " << e.what() << "\n";
    return core::kExitInternal;
  }
  return core::kExitOk;
}
