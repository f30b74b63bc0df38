#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>
#include <vector>

#include "engine/core/error.h"
#include "engine/eval/demonstrations.h"
#include "policy/config.h"
#include "policy/dataset.h"
#include "policy/encoder_pretraining.h"
#include "server/cli/args.h"
#include "server/cli/commands.h"
#include "server/cli/progress.h"

namespace skytopia::server::cli {
namespace {

struct PretrainArgs {
  std::string config = std::string(SKYTOPIA_POLICY_CONFIGS) + "/skytopia.json";
  std::string data;
  std::string out;
  int steps = 1500;
  int threads = 0;
};

void run_pretrain(const PretrainArgs& a) {
  const policy::Config config = policy::read_config(a.config);
  make_file_folder(a.out, "encoder file");
  const std::vector<eval::FlightInfo> flights = eval::list_flights(a.data);
  if (flights.empty()) throw core::InputError(a.data, "holds no demonstrations");
  Progress loading("loading", flights.size(), 5.0);
  const policy::DemoDataset data(flights, config.model.image_size,
                                 [&](const eval::FlightInfo& f) { loading.step(f.episode_id); });
  loading.finish();
  Progress bar("pretrain f_phi", a.steps, 10.0);
  char detail[64];
  const policy::EncoderPretrainSummary s = policy::pretrain_encoder(
      config.model, data, {.out = a.out, .steps = a.steps, .threads = a.threads},
      [&](int, int, double loss) {
        std::snprintf(detail, sizeof detail, "loss %.5f", loss);
        bar.step(detail);
      });
  bar.finish();
  std::printf(
      "pretrained f_phi: %d steps, flow loss %.5f -> %.5f (predicting the mean flow: %.5f)\n%s\n",
      s.steps, s.first_loss, s.last_loss, s.mean_loss, a.out.c_str());
}

}  // namespace

void add_pretrain_encoder_command(CLI::App& app) {
  static PretrainArgs pa;
  CLI::App* p = app.add_subcommand(
      "pretrain-encoder",
      "Pretrain the video encoder f_phi self-supervised on demonstration video, to freeze it");
  p->add_option("--config", pa.config, "Policy config (its model shapes f_phi)")
      ->capture_default_str();
  p->add_option("--data", pa.data, "Demonstration folder")->required();
  p->add_option("--out", pa.out, "Encoder file to write (pass it to train --encoder)")->required();
  p->add_option("--steps", pa.steps, "Optimizer steps")
      ->check(CLI::Range(1, 10'000'000))
      ->capture_default_str();
  p->add_option("--threads", pa.threads, "Torch threads (0 = all cores)")
      ->check(CLI::Range(0, 256));
  p->callback([] { run_pretrain(pa); });
}

}  // namespace skytopia::server::cli
