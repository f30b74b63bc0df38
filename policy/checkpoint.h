// Checkpoints: the model's weights with the config, the normalisation and the step they belong to.
//
//   policy::save_checkpoint("run/checkpoint.pt", model, meta);    // every module, for resume
//   policy::save_deployed("run/deployed.pt", model, meta);        // backbone and action head only
//   policy::CheckpointMeta meta = policy::read_meta("run/checkpoint.pt");
//   policy::SkytopiaModel m(meta.config.model);
//   policy::load_checkpoint("run/checkpoint.pt", m);
//
// A file is a libtorch archive with "meta" (JSON text) and one nested archive per module:
// "backbone", "head", and in full checkpoints also "prediction_queries", "encoder",
// "forward_head", "inverse_head" and "goal_head" (absent from files older than G_χ, which then
// keeps its initial weights); a baseline's holds "net". Writes go through a temporary file
// and a rename, so a crash never leaves a half-written checkpoint in place of a good one.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "policy/checkpoint_meta.h"
#include "policy/dataset.h"
#include "policy/depth_net.h"
#include "policy/depth_training.h"
#include "policy/model.h"

namespace skytopia::policy {

void save_checkpoint(const std::string& path, SkytopiaModel& model, const CheckpointMeta& meta);
void save_deployed(const std::string& path, SkytopiaModel& model, CheckpointMeta meta);
/// Throws core::InputError naming `path` if it is not a Skytopia checkpoint.
CheckpointMeta read_meta(const std::string& path);
/// Loads every module of a full checkpoint into `model`, which must match its config.
void load_checkpoint(const std::string& path, SkytopiaModel& model);
/// Loads the backbone and the action head from a full or deployed checkpoint. The prediction
/// queries, f_φ, P_ψ and Q_ξ are never read.
void load_control_path(const std::string& path, Backbone& backbone, ActionHead& head);

/// A baseline's network (policy/baselines/): the meta and one nested archive "net". Its full and
/// deployed checkpoints are the same file.
void save_net(const std::string& path, const torch::nn::Module& net, const CheckpointMeta& meta);
/// Loads what save_net wrote into `net`, which must match the checkpoint's config.
void load_net(const std::string& path, torch::nn::Module* net);

/// A pretrained f_φ alone (policy/encoder_pretraining.h), with the model fields that shape it.
void save_encoder(const std::string& path, VideoEncoder& encoder, const ModelConfig& model);
/// Throws core::InputError naming `path` when it is not an encoder file or was made for another
/// image size, patch, width or depth.
void load_encoder(const std::string& path, VideoEncoder& encoder);

/// A monocular depth network (policy/depth_net.h) and what it says of itself: "meta" (JSON with
/// "format": "skytopia-depth-net-1") and "net". read_depth_meta (depth_training.h) reads the meta.
void save_depth_net(const std::string& path, DepthNet& net, const DepthNetMeta& meta);
/// A network of the file's shape with its weights; throws core::InputError naming `path` when
/// it is not a depth-net file.
DepthNet load_depth_net(const std::string& path);

}  // namespace skytopia::policy
