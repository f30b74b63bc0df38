#include <CLI/CLI.hpp>

#include "server/cli/commands.h"
#include "server/cli/stop_signal.h"
#include "server/dds/sim_node.h"

namespace skytopia::server::cli {

void add_sim_node_command(CLI::App& app) {
  static dds::SimNodeOptions sa;
  CLI::App* s = app.add_subcommand(
      "sim-node",
      "Run the simulator as a DDS vehicle: camera and odometry out, velocity commands in (fly it "
      "with serve --vehicle dds:NAME or eval --vehicle dds:NAME)");
  s->add_option("--scene", sa.scene, "Scene to load first (a reset may name another)")
      ->capture_default_str();
  s->add_option("--name", sa.name, "Vehicle name: its topics are rt/NAME/...")
      ->capture_default_str();
  s->add_option("--domain", sa.domain, "DDS domain id")
      ->check(CLI::Range(0, 230))
      ->capture_default_str();
  s->add_option("--renderer", sa.renderer, "auto, cpu or gl")->capture_default_str();
  s->add_option("--threads", sa.threads, "CPU renderer threads (0: all cores)")
      ->check(CLI::Range(0, 256));
  s->add_option("--jpeg-quality", sa.jpeg_quality, "Quality of the camera topic's JPEG")
      ->check(CLI::Range(10, 100))
      ->capture_default_str();
  s->add_option("--camera-every", sa.camera_every, "Control steps per camera image (1: 50 Hz)")
      ->check(CLI::Range(1, 50))
      ->capture_default_str();
  s->callback([] {
    dds::check_name(sa.name, "--name");
    const std::atomic<bool>& stop = stop_on_signals();
    dds::SimNode node(sa);
    node.run(stop);
  });
}

}  // namespace skytopia::server::cli
