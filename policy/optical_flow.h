// Classical optical flow between two frames, for f_φ's self-supervised pretraining targets and
// for the probes: no learning, no actions or poses, only the pixels.
//
//   torch::Tensor f = policy::global_flow(from, to);     // [N, 3, S, S] twice → [N, 14]
//   torch::Tensor c = policy::cell_flow(from, to, 8);    // → [N, 64, 2], (u, v) per 8×8 cell
//
// Lucas–Kanade least squares on grey frames blurred by a 5-tap binomial filter: the brightness
// constancy residual I_x·u + I_y·v + I_t, with (u, v) in pixels of the input frame. It is linear in
// the motion, so it holds for shifts of about a pixel or two after the blur, which is what 40 ms
// of flight gives at the policy's resolutions. A cell without texture gets (0, 0).
#pragma once

#include <torch/torch.h>

#include "policy/config.h"

namespace skytopia::policy {

/// global_flow's columns:
///  - 0–5: one affine field over the frame, u = a0 + a1·x + a2·y, v = a3 + a4·x + a5·y, with x, y
///    in [−1, 1] from the left and top edges. A yaw shows in a0, a climb in a3, forward flight as
///    divergence (a1 + a5).
///  - 6–13: cell_flow on a 2×2 grid (top-left, top-right, bottom-left, bottom-right), whose
///    differences show parallax: sideways flight moves near things more.
inline constexpr int kFlowFeatures = 14;

/// from, to [N, 3, S, S] in [0, 1] → [N, kFlowFeatures].
torch::Tensor global_flow(const torch::Tensor& from, const torch::Tensor& to);

/// The first frames of h_k and h_{k+1} for every transition of every clip [B, 8, 3, S, S]: frames
/// 2k and 2k+2, each [B·K, 3, S, S], clip-major.
struct TransitionFrames {
  torch::Tensor from, to;
};
TransitionFrames transition_frames(const torch::Tensor& clip);

/// One translation per cell of a grid × grid partition (S divisible by grid), row-major:
/// [N, grid², 2].
torch::Tensor cell_flow(const torch::Tensor& from, const torch::Tensor& to, int grid);

}  // namespace skytopia::policy
