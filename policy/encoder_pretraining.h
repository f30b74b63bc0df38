// Self-supervised pretraining of the video encoder f_φ on the platform's own video, before it is
// frozen for the policy's training (DESIGN.md, Policy: "pretrained self-supervised ... then
// frozen").
//
//   policy::EncoderPretrainSummary s =
//       policy::pretrain_encoder(config.model, data, {.out = "runs/encoder.pt", .steps = 800});
//   policy::train(config, {..., .encoder = "runs/encoder.pt"});
//
// The objective: classical optical flow (policy/optical_flow.h), computed from the pixels alone,
// between the first frames of h_k and h_{k+1}. No actions or poses are used.
//  - Per token: a linear read-out of the token pair (h_k[l], h_{k+1}[l]) predicts its cell's flow
//    (u, v) and the moments x·u, y·v, y·u, x·v of the cell's centre (x, y). Because the read-out
//    is linear and shared over cells, the mean over cells, which is what the pooled states hold,
//    gives the frame's affine motion field: yaw, climb and forward flight.
//  - Pooled: a small MLP on (h̄_k, h̄_{k+1}), the inverse head's input later, predicts the
//    global flow (an affine field and four quadrant translations).
// Targets are standardised and clipped at 4 spreads. `skytopia probe` checks the result. (Two
// objectives tried before, a decoder predicting o_{2k+2} from o_{2k} through the pooled states,
// and the pooled read-out alone, left the pooled states without the motion at 300–650 steps.)
#pragma once

#include <functional>
#include <string>

#include "policy/config.h"
#include "policy/dataset.h"

namespace skytopia::policy {

struct EncoderPretrainOptions {
  std::string out{};  ///< the encoder file written
  int steps = 1500;
  int batch = 32;
  double lr = 1e-3;  ///< peak; 100 warm-up steps, then a cosine decay
  int threads = 0;   ///< 0 = all cores
  uint64_t seed = 1;
};

struct EncoderPretrainSummary {
  int steps = 0;
  double first_loss = 0;  ///< mean of the first 20 steps
  double last_loss = 0;   ///< mean of the last 20 steps
  double mean_loss = 0;   ///< the loss of predicting the mean flow, for scale
};

EncoderPretrainSummary pretrain_encoder(
    const ModelConfig& model, const DemoDataset& data, const EncoderPretrainOptions& options,
    const std::function<void(int step, int steps, double loss)>& on_step = {});

}  // namespace skytopia::policy
