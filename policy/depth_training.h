// Training the monocular depth network (policy/depth_net.h) on the depth planes that `skytopia
// collect` stores beside every frame, and the file it writes.
//
//   policy::DepthTrainSummary s = policy::train_depth_net(
//       eval::list_flights("data/vision"), {.out = "runs/depth/depth.pt", .steps = 1500});
//   policy::DepthNetMeta meta = policy::read_depth_meta("runs/depth/depth.pt");
//
// The flights of every fifth scene (by sorted scene id) are held out, so the validation loss is
// measured on scenes the network never saw, as in flight. The loss is the mean absolute error over
// every pixel in Batch::depth's units; views get training's photometric jitter, noise and blur.
// The prior it is compared with: the training views' mean depth at each pixel (what the camera's
// height and pitch alone give). The file is rewritten every `save_every` steps; run it again with
// the same `out` and it resumes from the saved step (a fresh optimiser on the same schedule).
// This header is torch-free.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "engine/eval/demonstrations.h"

namespace skytopia::policy {

struct DepthTrainOptions {
  std::string out{};  ///< the depth-net file written
  int steps = 1500;
  int batch = 32;
  double lr = 2e-3;  ///< peak; 100 warm-up steps, then a cosine decay
  int image_size = 64;
  int width = 16;   ///< DepthNetConfig::width
  int threads = 0;  ///< 0 = all cores
  int save_every = 250;
  int validation_windows = 512;
  double augment_noise = 0.2, augment_blur = 0.2;  ///< as TrainConfig's
  uint64_t seed = 1;
};

/// What a depth-net file says of itself.
struct DepthNetMeta {
  int image_size = 0, width = 0;
  int step = 0, steps = 0;  ///< trained so far, and asked for
  std::vector<std::string> val_scenes;
  double val_loss = 0, prior_loss = 0;  ///< on the held-out scenes at `step`
  std::string data;                     ///< the folder it was trained on
};

struct DepthTrainSummary {
  DepthNetMeta meta;
  int resumed_from = 0;
  int train_flights = 0, val_flights = 0;
  double train_loss = 0;  ///< mean of the last 20 steps
};

struct DepthTrainProgress {
  int step = 0, steps = 0;
  double loss = 0;
};

/// The flights' scenes sorted; every fifth (the 5th, 10th, ...) is held out. Needs two scenes.
std::vector<std::string> held_out_scenes(const std::vector<eval::FlightInfo>& flights);

/// Throws core::InputError naming `data` when the flights lack depth planes or come from fewer
/// than two scenes, and naming `out` when it holds another kind of file or shape.
DepthTrainSummary train_depth_net(
    const std::vector<eval::FlightInfo>& flights, const std::string& data,
    const DepthTrainOptions& options,
    const std::function<void(const DepthTrainProgress&)>& on_step = {});

/// Throws core::InputError naming `path` when it is not a depth-net file.
DepthNetMeta read_depth_meta(const std::string& path);
/// Whether `path` is a readable depth-net file.
bool is_depth_net_file(const std::string& path);

}  // namespace skytopia::policy
