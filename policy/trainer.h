// `skytopia train`: the Skytopia policy, an ablation or a baseline on collected demonstrations.
//
//   policy::TrainOptions o{.data_dir = "data/train", .out_dir = "runs/skytopia"};
//   policy::TrainSummary s = policy::train(policy::read_config("policy/configs/skytopia.json"), o,
//                                          on_progress);
//   // a baseline: the same loop with its own Learner (policy/baselines/baselines.h)
//   policy::baselines::train_policy(bc_config, o, on_progress);   // any method (baselines.h)
//
// RUN/ receives config.json, loss.csv (one row per step, a validation row every eval_every steps;
// its columns after the total are the Learner's terms: act, fwd, inv for Skytopia),
// checkpoint.pt and optimizer.pt (every checkpoint_every steps and at the end) and deployed.pt
// (what inference needs: for Skytopia the backbone and the action head only). Run it again with the
// same RUN to resume from the last checkpoint; a RUN trained with another config is refused unless
// `fresh`. Every step's data and noise are drawn from (seed, step), so a resumed run continues the
// same sequence. `init` starts a new run from another run's weights instead of random ones (step 0,
// a fresh optimizer).
//
// Optimisation: AdamW β = (0.9, 0.95), ε = 1e-8, one learning rate per parameter group (Skytopia:
// backbone with both query groups; action head; P_ψ and Q_ξ), linear warm-up then a cosine decay
// to lr_min, gradient norm clipped. f_φ is never in the optimizer.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "policy/config.h"

namespace skytopia::policy {

struct TrainOptions {
  std::string data_dir{};
  std::string out_dir{};
  int steps = 0;       ///< overrides config.train.steps when positive
  bool fresh = false;  ///< start over even if RUN holds a checkpoint
  /// Stop (with a checkpoint) after this many steps of this invocation, when positive; the
  /// schedule still spans all steps, so a run can be trained in pieces.
  int stop_after = 0;
  int eval_every = 250;    ///< validation losses on held-out flights
  int holdout_every = 10;  ///< every Nth flight is held out for validation (0: none)
  std::string command{};   ///< recorded in the checkpoint's provenance
  /// A pretrained f_φ (skytopia pretrain-encoder) for a fresh run; empty keeps the seeded random
  /// one. A resumed run keeps the encoder its checkpoint holds.
  std::string encoder{};
  /// A full checkpoint whose weights (f_φ included) and normalisation start a fresh run, for
  /// fine-tuning; its model sizes must equal the config's. Ignored when the run resumes.
  std::string init{};
};

/// One logged loss term.
struct LossValue {
  std::string name{};
  double value = 0;
};

struct TrainProgress {
  int step = 0;  ///< steps done
  int steps = 0;
  double loss = 0;
  std::vector<LossValue> terms{};  ///< the Learner's terms, after the total
  double lr = 0;                   ///< the backbone group's
  double grad_norm = 0;            ///< before clipping
  bool loading = false;            ///< still decoding the demonstrations (step counts flights then)
};

struct TrainSummary {
  int steps = 0;
  int resumed_from = 0;
  int train_flights = 0, val_flights = 0;
  size_t train_examples = 0;
  double seconds = 0;
  std::vector<LossValue> val{};  ///< validation terms at the end; empty without held-out flights
  std::string checkpoint, deployed;
  /// The validation value of term `name`; 0 when there is none.
  double val_of(const std::string& name) const;
};

class Learner;
using LearnerFactory = std::function<std::unique_ptr<Learner>(const Config&)>;

/// Trains the Learner that `make` builds for `config` (the default builds Skytopia's). `make` runs
/// after the seed is set, so its initial weights are the seed's.
TrainSummary train(const Config& config, const TrainOptions& options,
                   const std::function<void(const TrainProgress&)>& on_progress = {},
                   const LearnerFactory& make = {});

/// The learning rate at `step` of `steps`: linear warm-up from 0 to `peak` over `warmup` steps,
/// then cosine decay to `floor`.
double scheduled_lr(double peak, double floor, int warmup, int steps, int step);

}  // namespace skytopia::policy
