#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "engine/core/error.h"
#include "engine/eval/demonstrations.h"
#include "policy/depth_training.h"
#include "server/cli/args.h"
#include "server/cli/commands.h"
#include "server/cli/progress.h"

namespace skytopia::server::cli {
namespace {

struct TrainDepthArgs {
  std::string data;
  std::string out;
  policy::DepthTrainOptions options;
};

void run_train_depth(TrainDepthArgs a) {
  make_file_folder(a.out, "depth-net file");
  const std::vector<eval::FlightInfo> flights = eval::list_flights(a.data);
  if (flights.empty()) throw core::InputError(a.data, "holds no demonstrations");
  a.options.out = a.out;
  std::printf("loading %zu flights at %d px (the held-out scenes:", flights.size(),
              a.options.image_size);
  for (const std::string& s : policy::held_out_scenes(flights)) std::printf(" %s", s.c_str());
  std::printf(")\n");
  std::fflush(stdout);            // before the bar on stderr, in a log too
  std::unique_ptr<Progress> bar;  // made at the first step: a resumed run counts what is left
  char detail[64];
  const policy::DepthTrainSummary s =
      policy::train_depth_net(flights, a.data, a.options, [&](const policy::DepthTrainProgress& p) {
        if (!bar) bar = std::make_unique<Progress>("train depth", p.steps - p.step + 1, 10.0);
        std::snprintf(detail, sizeof detail, "step %d, loss %.4f", p.step, p.loss);
        bar->step(detail);
      });
  if (bar) bar->finish();
  if (s.resumed_from > 0) std::printf("resumed from step %d\n", s.resumed_from);
  std::printf(
      "depth net: %d steps on %d flights; training loss %.4f; on %d flights of %zu held-out "
      "scenes %.4f (the per-pixel mean depth: %.4f)\n%s\n",
      s.meta.step, s.train_flights, s.train_loss, s.val_flights, s.meta.val_scenes.size(),
      s.meta.val_loss, s.meta.prior_loss, a.out.c_str());
}

}  // namespace

void add_train_depth_command(CLI::App& app) {
  static TrainDepthArgs ta;
  CLI::App* t = app.add_subcommand(
      "train-depth",
      "Train the monocular depth network that reactive-mono flies by, on the depth planes of "
      "demonstrations");
  t->add_option("--data", ta.data, "Demonstration folder")->required();
  t->add_option("--out", ta.out, "Depth-net file to write; an existing one is resumed")->required();
  t->add_option("--steps", ta.options.steps, "Optimizer steps")
      ->check(CLI::Range(1, 10'000'000))
      ->capture_default_str();
  t->add_option("--batch", ta.options.batch, "Views per step")
      ->check(CLI::Range(2, 4096))
      ->capture_default_str();
  t->add_option("--width", ta.options.width, "Channels at full resolution")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  t->add_option("--image-size", ta.options.image_size, "View side in pixels (a multiple of 16)")
      ->check(CLI::Range(16, 512))
      ->capture_default_str();
  t->add_option("--threads", ta.options.threads, "Torch threads (0 = all cores)")
      ->check(CLI::Range(0, 256));
  t->callback([] { run_train_depth(ta); });
}

}  // namespace skytopia::server::cli
