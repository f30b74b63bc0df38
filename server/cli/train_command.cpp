#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>

#include "engine/core/error.h"
#include "policy/baselines/baselines.h"
#include "policy/config.h"
#include "policy/trainer.h"
#include "server/cli/commands.h"
#include "server/cli/progress.h"

namespace skytopia::server::cli {
namespace {

struct TrainArgs {
  std::string config = std::string(SKYTOPIA_POLICY_CONFIGS) + "/skytopia.json";
  std::string data;
  std::string out;
  int steps = 0;
  int threads = 0;
  int eval_every = 250;
  int stop_after = 0;
  bool fresh = false;
  std::string encoder;
  std::string init;
};

void run_train(const TrainArgs& a, const std::string& command) {
  policy::Config config = policy::read_config(a.config);
  if (a.threads > 0) config.train.threads = a.threads;
  // L_fwd and L_inv are only as good as f_phi's latents, and a random f_phi's carry no motion
  // (docs/policy.md, "Encoder pretraining"); a fresh run that would use one says so as it starts.
  const bool random_encoder = config.method == "skytopia" && a.encoder.empty() && a.init.empty() &&
                              (config.train.lambda_fwd > 0 || config.train.lambda_inv > 0);
  policy::TrainOptions o{.data_dir = a.data,
                         .out_dir = a.out,
                         .steps = a.steps,
                         .fresh = a.fresh,
                         .stop_after = a.stop_after,
                         .eval_every = a.eval_every,
                         .command = command,
                         .encoder = a.encoder,
                         .init = a.init};
  std::unique_ptr<Progress> loading, training;
  auto terms = [](const std::vector<policy::LossValue>& values) {
    std::string text;
    char one[64];
    for (const policy::LossValue& v : values) {
      std::snprintf(one, sizeof one, " %s %.4f", v.name.c_str(), v.value);
      text += one;
    }
    return text;
  };
  char detail[200];
  auto on_progress = [&](const policy::TrainProgress& p) {
    if (p.loading) {
      if (!loading) loading = std::make_unique<Progress>("loading", p.steps, 5.0);
      loading->step();
      return;
    }
    if (!training) {
      if (loading) loading->finish();
      if (random_encoder && p.step == 1)
        std::fprintf(stderr,
                     "note: no --encoder, so f_phi is random and frozen, and its latents carry no "
                     "motion for L_fwd and L_inv to learn from; pretrain one first with `skytopia "
                     "pretrain-encoder --data %s --out F.pt` and pass --encoder F.pt\n",
                     a.data.c_str());
      training = std::make_unique<Progress>("train " + config.name, p.steps - p.step + 1, 10.0);
    }
    std::snprintf(detail, sizeof detail, "step %d loss %.4f%s lr %.2e", p.step, p.loss,
                  terms(p.terms).c_str(), p.lr);
    training->step(detail);
  };
  const policy::TrainSummary s = policy::baselines::train_policy(config, o, on_progress);
  if (training) training->finish();
  std::printf("trained %s: %d steps (resumed at %d) on %zu examples from %d flights, %.0f s\n",
              config.name.c_str(), s.steps, s.resumed_from, s.train_examples, s.train_flights,
              s.seconds);
  if (s.val_flights > 0)
    std::printf("validation on %d held-out flights:%s\n", s.val_flights, terms(s.val).c_str());
  std::printf("checkpoint %s\ndeployed   %s\n", s.checkpoint.c_str(), s.deployed.c_str());
}

}  // namespace

void add_train_command(CLI::App& app) {
  static TrainArgs ta;
  CLI::App* t = app.add_subcommand(
      "train", "Train the Skytopia policy, an ablation or a baseline on demonstrations; resumable");
  t->add_option("--config", ta.config,
                "Policy config (policy/configs/NAME.json; its method picks Skytopia or a baseline)")
      ->capture_default_str();
  t->add_option("--data", ta.data, "Demonstration folder from `skytopia collect`")->required();
  t->add_option("--out", ta.out, "Run folder: checkpoints, loss.csv; resumed if it has one")
      ->required();
  t->add_option("--steps", ta.steps, "Optimizer steps (default: the config's)")
      ->check(CLI::Range(0, 10'000'000));
  t->add_option("--threads", ta.threads, "Torch threads (default: the config's; 0 = all cores)")
      ->check(CLI::Range(0, 256));
  t->add_option("--eval-every", ta.eval_every, "Validation losses every N steps")
      ->check(CLI::Range(1, 10'000'000))
      ->capture_default_str();
  t->add_option("--stop-after", ta.stop_after,
                "Stop after N steps of this invocation (the schedule still spans --steps)")
      ->check(CLI::Range(0, 10'000'000));
  t->add_flag("--fresh", ta.fresh, "Start over even if --out holds a checkpoint");
  t->add_option("--encoder", ta.encoder,
                "Pretrained f_phi for a fresh run (skytopia pretrain-encoder); default: random");
  t->add_option("--init", ta.init,
                "Start a fresh run from this full checkpoint's weights (fine-tuning)");
  t->callback([] {
    std::string command =
        "skytopia train --config " + ta.config + " --data " + ta.data + " --out " + ta.out;
    if (ta.steps > 0) command += " --steps " + std::to_string(ta.steps);
    if (!ta.encoder.empty()) command += " --encoder " + ta.encoder;
    if (!ta.init.empty()) command += " --init " + ta.init;
    run_train(ta, command);
  });
}

}  // namespace skytopia::server::cli
