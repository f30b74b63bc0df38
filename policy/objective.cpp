#include "policy/objective.h"

#include <algorithm>
#include <numbers>

#include "policy/flow_matching.h"

namespace skytopia::policy {
namespace {

torch::Tensor from(const std::vector<float>& v, std::vector<int64_t> shape) {
  return torch::from_blob(const_cast<float*>(v.data()), shape, torch::kFloat).clone();
}

}  // namespace

BatchTensors to_tensors(const Batch& b) {
  const int64_t n = b.size, s = b.image_size;
  BatchTensors t;
  t.view = from(b.view, {n, 3, s, s});
  t.clip = from(b.clip, {n, ModelConfig::kClipFrames, 3, s, s});
  t.state = from(b.state, {n, ModelConfig::kStateDims});
  t.modes = from(b.modes, {n, 2});
  t.actions = from(b.actions, {n, ModelConfig::kChunk, kA});
  if (t.modes.select(1, 1).sum().item<float>() > 0) t.goal_view = from(b.goal_view, {n, 3, s, s});
  t.goal_time = from(b.goal_time, {n});
  t.goal_pose = from(b.goal_pose, {n, 3});
  if (!b.depth.empty()) t.depth = from(b.depth, {n, s, s});
  if (b.context_frames > 0) t.context = from(b.context, {n, b.context_frames, 3, s, s});
  if (b.waypoint_count > 0) t.waypoints = from(b.waypoints, {n, b.waypoint_count, 2});
  if (!b.context_actions.empty())
    t.context_actions = from(b.context_actions, {n, b.context_frames, kN, kA});
  return t;
}

BatchTensors observation_tensors(const eval::Observation& o, int image_size, const Normalizer& n) {
  auto view = [&](const render::Frame& frame) {
    torch::Tensor t = torch::empty({1, 3, image_size, image_size});
    resize_to_unit(frame, image_size, t.data_ptr<float>());
    return t;
  };
  BatchTensors t;
  t.view = view(*o.image);
  if (o.image_goal) t.goal_view = view(*o.goal_image);
  const std::array<float, kS> s = policy_state(n, o.state, o.point_goal);
  t.state = torch::from_blob(const_cast<float*>(s.data()), {1, kS}).clone();
  t.modes = torch::tensor({o.point_goal ? 1.f : 0.f, o.image_goal ? 1.f : 0.f}).view({1, 2});
  return t;
}

std::vector<physics::Command> chunk_commands(const torch::Tensor& chunk, const Normalizer& n,
                                             int count) {
  const torch::Tensor c = chunk.to(torch::kFloat).contiguous();
  const float* a = c.data_ptr<float>();
  auto unit = [&](int i, int d) {
    return n.action_from_unit(d, std::clamp(a[i * kA + d], -1.f, 1.f));
  };
  std::vector<physics::Command> out;
  for (int i = 0; i < count; ++i) out.push_back({unit(i, 0), unit(i, 1), unit(i, 2)});
  return out;
}

torch::Tensor action_loss(ActionHead& head, const torch::Tensor& control, const BatchTensors& batch,
                          const TrainConfig& t) {
  const int64_t n = batch.actions.size(0);
  if (head->config.head == HeadKind::kRegression) {
    const torch::Tensor predicted = head->forward(
        torch::zeros_like(batch.actions), torch::zeros({n}), control, batch.state, batch.modes);
    return (predicted - batch.actions).pow(2).mean();
  }
  // noise_samples draws per example; the head conditions each example's draws once.
  const int m = t.noise_samples;
  const torch::Tensor a = batch.actions.repeat_interleave(m, 0);
  const VelocityField v = [&](const torch::Tensor& x, const torch::Tensor& tau) {
    return head->forward(x, tau, control, batch.state, batch.modes);
  };
  return flow_matching_loss(v, a, sample_tau(n * m, t.beta_alpha, t.beta_beta, t.tau_scale),
                            torch::randn_like(a));
}

torch::Tensor goal_pose_units() {
  return torch::tensor({1 / GoalPoseHeadImpl::kMetresPerUnit, 1 / GoalPoseHeadImpl::kMetresPerUnit,
                        1 / std::numbers::pi_v<float>});
}

torch::Tensor goal_pose_loss(GoalPoseHead& head, const torch::Tensor& control,
                             const BatchTensors& batch) {
  const torch::Tensor error =
      (head->forward(control) - batch.goal_pose * goal_pose_units()).abs().mean(1);
  const torch::Tensor image_goal = batch.modes.select(1, 1);
  return (error * image_goal).sum() / image_goal.sum().clamp_min(1);
}

LossTerms skytopia_losses(SkytopiaModel& model, const BatchTensors& batch, const TrainConfig& t) {
  const bool dynamics = t.lambda_fwd > 0 || t.lambda_inv > 0;
  const BackboneOutput z = model->backbone(batch.view, batch.goal_view, batch.state, batch.modes,
                                           dynamics ? model->prediction_queries : torch::Tensor());
  LossTerms l;
  l.act = action_loss(model->head, z.control, batch, t);
  l.fwd = torch::zeros({});
  l.inv = torch::zeros({});
  l.goal = torch::zeros({});
  l.depth = torch::zeros({});
  l.total = l.act;
  if (t.lambda_depth > 0 && batch.depth.defined()) {
    l.depth = (model->depth_head(z.view) - batch.depth).abs().mean();
    l.total = l.total + t.lambda_depth * l.depth;
  }
  if (t.lambda_goal > 0 && batch.goal_view.defined()) {
    l.goal = goal_pose_loss(model->goal_head, z.control, batch);
    l.total = l.total + t.lambda_goal * l.goal;
  }
  if (!dynamics) return l;

  torch::Tensor h;
  {
    torch::NoGradGuard frozen;       // sg[f_φ(o)]
    h = model->encoder(batch.clip);  // [B, 4, L, Dh]
  }
  const torch::Tensor h_now = h.slice(1, 0, kK);
  const torch::Tensor h_next = h.slice(1, 1, kK + 1);
  const torch::Tensor predicted = model->forward_head(h_now, z.prediction);
  if (t.lambda_fwd > 0) {
    l.fwd = (predicted - h_next).abs().mean();
    l.total = l.total + t.lambda_fwd * l.fwd;
  }
  if (t.lambda_inv > 0) {
    const torch::Tensor keep =
        (torch::rand({h_now.size(0), kK, 1, 1}) >= t.state_dropout).to(torch::kFloat);
    const torch::Tensor recovered = model->inverse_head(h_now * keep, predicted);  // [B, 2K, 3]
    l.inv = (recovered - batch.actions.slice(1, 0, 2 * kK)).abs().mean();
    l.total = l.total + t.lambda_inv * l.inv;
  }
  return l;
}

}  // namespace skytopia::policy
