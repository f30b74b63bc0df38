// The training objective L = L_act + λ_fwd·L_fwd + λ_inv·L_inv (paper, Eq. "total").
//
//   policy::BatchTensors t = policy::to_tensors(batch);
//   policy::LossTerms l = policy::skytopia_losses(model, t, config.train);
//   l.total.backward();
//
// L_act: flow matching on the normalised chunk (8 noise samples per example), or mean squared error
// for the regression head. L_fwd: mean absolute error of ĥ_{1..K} against the frozen encoder's
// h_{1..K}. L_inv: mean absolute error of Q_ξ(h_k, ĥ_{k+1}) against the first 2K commands, with h_k
// zeroed with probability state_dropout. A zero λ skips its head entirely (the ablations), and
// with both zero neither f_φ nor P_ψ runs. With λ_goal > 0 (an extension, off by default) the
// total adds λ_goal·L_goal: the goal-pose head G_χ's mean absolute error, over the image-goal
// examples, of where the goal view was taken. With λ_depth > 0 (an extension too) it adds
// λ_depth·L_depth: the depth head D_δ's mean absolute error on o_t's normalised depth.
#pragma once

#include "engine/eval/agent.h"
#include "policy/dataset.h"
#include "policy/model.h"

namespace skytopia::policy {

struct BatchTensors {
  torch::Tensor view, goal_view, clip, state, modes, actions;    ///< shapes as in Batch
  torch::Tensor context, goal_time, waypoints, context_actions;  ///< ExampleExtras, as in Batch
  torch::Tensor goal_pose;                                       ///< [B, 3], as in Batch
  torch::Tensor depth;  ///< [B, S, S], as in Batch; undefined when the batch has none
};
/// Copies a Batch into tensors; goal_view is left undefined when no example has m^g = 1, and
/// context and waypoints when the batch has none.
BatchTensors to_tensors(const Batch& b);

/// One observation as a batch of one, the way training saw it: views resized to `image_size`
/// (goal_view only in image-goal mode), the state through policy_state, modes [m^p, m^g]. clip and
/// actions are left undefined.
BatchTensors observation_tensors(const eval::Observation& o, int image_size, const Normalizer& n);

/// The first `count` commands of a normalised chunk [1, 7, 3], clamped to [-1, 1] and converted
/// back to m/s and rad/s with the training set's extrema.
std::vector<physics::Command> chunk_commands(const torch::Tensor& chunk, const Normalizer& n,
                                             int count);

struct LossTerms {
  torch::Tensor total, act, fwd, inv, goal, depth;  ///< 0 when their λ is 0
};

LossTerms skytopia_losses(SkytopiaModel& model, const BatchTensors& batch, const TrainConfig& t);

/// The flow-matching (or regression) loss alone, from given z^c: shared with the deployed model's
/// tests and the probes.
torch::Tensor action_loss(ActionHead& head, const torch::Tensor& control, const BatchTensors& batch,
                          const TrainConfig& t);

/// [3]: what turns a goal_pose (m, m, rad) into G_χ's units.
torch::Tensor goal_pose_units();

/// L_goal from given z^c: G_χ's mean absolute error against batch.goal_pose in the head's units,
/// averaged over the examples with m^g = 1 (0 when there are none).
torch::Tensor goal_pose_loss(GoalPoseHead& head, const torch::Tensor& control,
                             const BatchTensors& batch);

}  // namespace skytopia::policy
