// Representation probes (paper, Table 3 and "Geometry in the learned representation").
//
//   policy::ProbeReport r = policy::run_probes("runs/skytopia/checkpoint.pt", data, {});
//
// Shortcut probe: a 2-layer MLP recovers the two commands of a transition from the frozen
// encoder's pooled states, given the aligned pair (h_k, h_{k+1}), h_k alone (h_{k+1} zeroed, the
// same input size) or h_k with the next state of an unrelated window. A random frozen f_φ is
// acceptable only if the aligned pair beats h_k alone: then its latents carry the motion. The same
// MLP on the true body velocities at the two states' first frames gives the score a feature that
// carries the motion exactly can reach (the probe's ceiling: commands lead the motion they cause).
// On the classical optical flow between the same two frames (policy/optical_flow.h) it gives what
// the pixels themselves show of the motion, without learning: the target of f_φ's pretraining.
//
// Displacement probe: a linear (ridge) probe from the frozen backbone's pooled control tokens to
// the camera's displacement over the next 0.5 s in the body frame (forward, left, yaw). The state
// input is zeroed so that the probe reads what the features take from the image, not the
// velocities in the state.
//
// Depth probe (when the caller gives a DepthSource): a linear (ridge) probe, shared over cells,
// from each frozen backbone view token (state zeroed) to the log depth of its cell of the view.
// The same probe on the cell's own pixels says what appearance alone gives.
//
// Scores are 1 − ℓ1/ℓ1_mean on held-out flights, where ℓ1_mean is the error of predicting the
// training mean: 0 is no better than the mean, 1 is exact. By default every fifth flight is held
// out; with `splits` = S ≥ 2 every probe is fitted S times, fold i holding out the flights whose
// index is i modulo S, and the report gives each score's mean and standard deviation over the
// folds (the paper's Fig. 5a uses 4 episode splits).
//
// Goal-input probe (`goal_probe`): no fitting. The deployed control path samples each window's
// chunk (its Euler steps from fixed noise) once per goal input: the goal vector (point goal), the
// frame 2 s ahead as the goal view (image goal), the goal view of a window from another part of
// the data, and nothing (goal-free). Each is scored against the expert's recorded chunk as above,
// the mean being the windows' mean chunk. When the goal view's score is no better than the
// unrelated view's, the policy does not use what the goal view shows. One more input asks the same
// of the current view: the point goal with another window's view in place of the window's own
// ("blind"). When it scores as well as the goal vector with the right view, the policy's commands
// do not depend on what it sees.
//
// Ceiling probe (`ceiling_probe`): no policy. The shortcut probe's MLP, fitted on privileged
// inputs of every fifth flight held out, says how much of the expert's chunk each input could
// explain at all: the goal vector alone, with the drone's motion, with the view's true depth
// (8 × 8 cells of the renderer's depth plane, or the nearest depth in 16 bands of columns over the
// middle third of the rows, the free space ahead at the drone's height), and with the view's
// pixels (16² colour). It is
// scored against the chunk and against its residual over the goal follower's command
// (ModelConfig::residual). When the true depth adds nothing over the goal vector, no policy can
// learn the detour from what it sees, whatever its vision pathway.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "policy/dataset.h"

namespace skytopia::policy {

/// The log depth (metres) of the view that `step` of `flight` (the dataset's order) starts with,
/// per cell of a grid × grid partition, row-major. The caller renders it: probes do no I/O.
using DepthSource = std::function<std::vector<float>(int flight, int step, int grid)>;

struct ProbeOptions {
  int windows = 3000;   ///< examples drawn (each gives K transitions to the shortcut probe)
  int mlp_steps = 400;  ///< Adam steps of the shortcut probe's MLP
  double ridge = 1e-2;  ///< the displacement and depth probes' L2 weight (features standardised)
  uint64_t seed = 0;
  std::string encoder{};  ///< probe this pretrained f_φ instead of the checkpoint's
  DepthSource depth{};    ///< when set, the depth probe runs too
  int splits = 1;         ///< 1: every fifth flight held out; S ≥ 2: S folds
};

/// One fit of every probe (or the mean or standard deviation of several).
struct ProbeScores {
  double aligned = 0, alone = 0, unrelated = 0;  ///< shortcut probe
  double ceiling = 0;  ///< the shortcut probe on the true velocities instead of f_φ's states
  double flow = 0;  ///< the shortcut probe on the classical flow between the states' first frames
  double displacement = 0;  ///< mean over forward, left, yaw
  double displacement_axes[3] = {0, 0, 0};
  double depth = 0;         ///< backbone view tokens → their cell's log depth
  double depth_pixels = 0;  ///< the cell's pixels → its log depth
};

struct ProbeReport {
  int windows = 0;  ///< windows drawn that have the displacement ahead
  int splits = 1;
  int train_windows = 0, test_windows = 0;  ///< of the first fold
  bool has_depth = false;
  ProbeScores mean, sd;  ///< over the folds; sd is 0 with one split
};

/// The goal-input probe's scores, over every window drawn.
struct GoalProbeScores {
  int windows = 0;
  bool deployed = false;  ///< the checkpoint holds only the control path (no other probe runs)
  double point = 0;       ///< m^p = 1: the goal vector
  double image = 0;       ///< m^g = 1: the frame 2 s ahead
  double unrelated = 0;   ///< m^g = 1: another window's goal view
  double none = 0;        ///< goal-free
  double blind = 0;       ///< m^p = 1, another window's current view (point − blind: the eyes)
  /// For a full checkpoint that trained G_χ: its mean absolute error, in its units, locating the
  /// view 2 s ahead when it is given that view and when it is given the unrelated one, and the
  /// error of always answering the windows' median. Equal image and unrelated errors mean z^c
  /// carries no more of the goal view's pose than the current view alone gives.
  struct GoalPoseErrors {
    double image = 0, unrelated = 0, median = 0;
  };
  std::optional<GoalPoseErrors> goal_pose;
};

/// One input of the ceiling probe and its held-out scores against the expert's chunk and against
/// the chunk's residual over the goal follower's command.
struct CeilingRow {
  std::string input;
  double chunk = 0, residual = 0;
};
struct CeilingScores {
  int train_windows = 0, test_windows = 0;
  std::vector<CeilingRow> rows;
};

/// `data` must carry the depth planes (ExampleExtras::depth); throws core::InputError when it
/// does not, when it has fewer than 10 flights, or when `windows` < 20. Uses options.windows,
/// mlp_steps and seed.
CeilingScores ceiling_probe(const DemoDataset& data, const ProbeOptions& options);

/// The depth-rule probe (`depth_rule_probe`): no fitting. The reactive depth agent's rule
/// (engine/nav/reactive_agent.h) is applied to the depth that a checkpoint's D_δ, or a depth net,
/// predicts from each window's view, and its command scored against the same rule on the stored
/// true depth (the reactive labels), with the goal and goal-free. The rule on an empty view (no
/// obstacles) is the floor: where the prediction scores no better, D_δ does not see the geometry
/// the rule needs. The rule on the true depth through the same path (D_δ's units) is the check:
/// close to 1.
struct DepthRuleScores {
  int windows = 0;
  double predicted = 0, open = 0, truth = 0;                 ///< with the goal vector
  double predicted_free = 0, open_free = 0, truth_free = 0;  ///< without a goal
};
/// `checkpoint`: a depth-net file (policy/depth_training.h), whose network predicts the depth, or a
/// full checkpoint that trained D_δ (train.lambda_depth > 0). `data` at its image size and with
/// ExampleExtras::reactive_labels and depth; throws core::InputError otherwise, or when `windows`
/// < 2.
/// ExampleExtras::subgoal_distance for probing a policy checkpoint: its train.goal_vectors' (0 for
/// the episode's goal, and for files that are not policy checkpoints).
float probe_subgoal_distance(const std::string& checkpoint);

DepthRuleScores depth_rule_probe(const std::string& checkpoint, const DemoDataset& data,
                                 int windows);

/// Works on a full or a deployed checkpoint. `data` must be at its image size, with the goal
/// vectors the policy trained on (probe_subgoal_distance); throws core::InputError when it is
/// not, or when `windows` < 2.
GoalProbeScores goal_probe(const std::string& checkpoint, const DemoDataset& data, int windows,
                           uint64_t seed);

/// `data` must be at the checkpoint's image size. Throws core::InputError when the checkpoint is a
/// deployed one (it has no encoder), the data has fewer than 10 flights, or `splits` is not in
/// [1, 10].
ProbeReport run_probes(const std::string& checkpoint, const DemoDataset& data,
                       const ProbeOptions& options);

}  // namespace skytopia::policy
