#include "server/probe_command.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>

#include "engine/core/error.h"
#include "engine/eval/demonstrations.h"
#include "policy/probes.h"
#include "server/progress.h"

namespace skytopia::server {
namespace {

struct ProbeArgs {
  std::string checkpoint;
  std::string data;
  int image_size = 64;
  int windows = 3000;
  uint64_t seed = 0;
  std::string encoder;
};

void run_probe(const ProbeArgs& a) {
  const std::vector<eval::FlightInfo> flights = eval::list_flights(a.data);
  if (flights.empty()) throw core::InputError(a.data, "holds no demonstrations");
  Progress bar("loading", flights.size(), 5.0);
  const policy::DemoDataset data(flights, a.image_size,
                                 [&](const eval::FlightInfo& f) { bar.step(f.episode_id); });
  bar.finish();
  const policy::ProbeReport r = policy::run_probes(
      a.checkpoint, data, {.windows = a.windows, .seed = a.seed, .encoder = a.encoder});
  if (!a.encoder.empty()) std::printf("f_phi from %s\n", a.encoder.c_str());
  std::printf("probes of %s on %s: %d training and %d held-out windows (every fifth flight)\n",
              a.checkpoint.c_str(), a.data.c_str(), r.train_windows, r.test_windows);
  std::printf("score: 1 - l1 / l1 of the training mean (0: the mean, 1: exact)\n\n");
  std::printf("| shortcut probe input (frozen f_phi, pooled) | score |\n|---|---:|\n");
  std::printf(
      "| (h_k, h_k+1) | %.3f |\n| h_k alone | %.3f |\n| (h_k, unrelated h_k'+1) | %.3f |\n"
      "| ceiling: true velocities at both states | %.3f |\n"
      "| classical optical flow between the states' first frames | %.3f |\n\n",
      r.aligned, r.alone, r.unrelated, r.ceiling, r.flow);
  std::printf("| displacement probe (linear, backbone z^c, next 0.5 s) | score |\n|---|---:|\n");
  std::printf("| forward | %.3f |\n| left | %.3f |\n| yaw | %.3f |\n| mean | %.3f |\n",
              r.displacement_axes[0], r.displacement_axes[1], r.displacement_axes[2],
              r.displacement);
}

}  // namespace

void add_probe_command(CLI::App& app) {
  static ProbeArgs pa;
  CLI::App* p = app.add_subcommand(
      "probe", "Shortcut and displacement probes of a trained policy's frozen features");
  p->add_option("--checkpoint", pa.checkpoint, "A full checkpoint (RUN/checkpoint.pt)")->required();
  p->add_option("--data", pa.data, "Demonstration folder")->required();
  p->add_option("--image-size", pa.image_size, "The checkpoint's image size")
      ->check(CLI::Range(16, 256))
      ->capture_default_str();
  p->add_option("--windows", pa.windows, "Windows drawn from the demonstrations")
      ->check(CLI::Range(20, 1000000))
      ->capture_default_str();
  p->add_option("--seed", pa.seed, "Probe seed")->capture_default_str();
  p->add_option("--encoder", pa.encoder,
                "Probe this pretrained f_phi (pretrain-encoder) in place of the checkpoint's");
  p->callback([] { run_probe(pa); });
}

}  // namespace skytopia::server
