// Self-supervised pretraining of the video encoder f_φ on the platform's own video, before it is
// frozen for the policy's training (DESIGN.md, Policy: "pretrained self-supervised ... then
// frozen").
//
//   policy::EncoderPretrainSummary s =
//       policy::pretrain_encoder(config.model, data, {.out = "runs/encoder.pt", .steps = 800});
//   policy::train(config, {..., .encoder = "runs/encoder.pt"});
//
// The objective is a motion bottleneck: a small decoder sees frame o_{2k} and must predict frame
// o_{2k+2} (as a change from o_{2k}), with only f_φ's spatially pooled states h̄_k and h̄_{k+1} to
// tell it how the camera moved. No actions or poses are used. Because the states are pooled, the
// only way to lower the loss is to put the clip's ego-motion into them — which is what the inverse
// head reads from pooled states later. `skytopia probe` checks that it worked.
#pragma once

#include <functional>
#include <string>

#include "policy/config.h"
#include "policy/dataset.h"

namespace skytopia::policy {

struct EncoderPretrainOptions {
  std::string out{};  ///< the encoder file written
  int steps = 800;
  int batch = 32;
  double lr = 1e-3;
  int threads = 0;  ///< 0 = all cores
  uint64_t seed = 1;
};

struct EncoderPretrainSummary {
  int steps = 0;
  double first_loss = 0;  ///< mean of the first 20 steps
  double last_loss = 0;   ///< mean of the last 20 steps
  double copy_loss = 0;   ///< the loss of predicting no change, for scale
};

EncoderPretrainSummary pretrain_encoder(
    const ModelConfig& model, const DemoDataset& data, const EncoderPretrainOptions& options,
    const std::function<void(int step, int steps, double loss)>& on_step = {});

}  // namespace skytopia::policy
