#include "policy/checkpoint.h"

#include <filesystem>

#include "engine/core/error.h"
#include "engine/core/json_reader.h"

namespace skytopia::policy {
namespace {

void write_module(torch::serialize::OutputArchive* out, const std::string& key,
                  const torch::nn::Module& module) {
  torch::serialize::OutputArchive nested;
  module.save(nested);
  out->write(key, nested);
}

void save(const std::string& path, torch::serialize::OutputArchive& archive) {
  const std::string tmp = path + ".tmp";
  try {
    archive.save_to(tmp);
  } catch (const c10::Error& e) {
    throw core::InputError(path, std::string("cannot write: ") + e.what_without_backtrace());
  }
  std::filesystem::rename(tmp, path);
}

torch::serialize::InputArchive open(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw core::InputError(path, "no such checkpoint");
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path);
  } catch (const c10::Error&) {
    throw core::InputError(path, "not a libtorch archive");
  }
  return archive;
}

// Without `required`, a missing key leaves the module as it is.
void read_module(torch::serialize::InputArchive& archive, const std::string& path,
                 const std::string& key, torch::nn::Module* module, bool required = true) {
  torch::serialize::InputArchive nested;
  try {
    if (!archive.try_read(key, nested)) {
      if (!required) return;
      throw core::InputError(path, "has no '" + key + "'");
    }
    module->load(nested);
  } catch (const c10::Error& e) {
    throw core::InputError(
        path, "'" + key + "' does not match its config: " + e.what_without_backtrace());
  }
}

}  // namespace

void save_checkpoint(const std::string& path, SkytopiaModel& model, const CheckpointMeta& meta) {
  torch::serialize::OutputArchive archive;
  archive.write("meta", c10::IValue(meta_json(meta).dump()));
  write_module(&archive, "backbone", *model->backbone);
  write_module(&archive, "head", *model->head);
  archive.write("prediction_queries", model->prediction_queries);
  write_module(&archive, "encoder", *model->encoder);
  write_module(&archive, "forward_head", *model->forward_head);
  write_module(&archive, "inverse_head", *model->inverse_head);
  write_module(&archive, "goal_head", *model->goal_head);
  write_module(&archive, "depth_head", *model->depth_head);
  save(path, archive);
}

void save_deployed(const std::string& path, SkytopiaModel& model, CheckpointMeta meta) {
  meta.deployed = true;
  torch::serialize::OutputArchive archive;
  archive.write("meta", c10::IValue(meta_json(meta).dump()));
  write_module(&archive, "backbone", *model->backbone);
  write_module(&archive, "head", *model->head);
  save(path, archive);
}

CheckpointMeta read_meta(const std::string& path) {
  torch::serialize::InputArchive archive = open(path);
  c10::IValue text;
  if (!archive.try_read("meta", text) || !text.isString())
    throw core::InputError(path, "not a Skytopia checkpoint (no meta)");
  return parse_meta(text.toStringRef(), path);
}

void load_checkpoint(const std::string& path, SkytopiaModel& model) {
  torch::serialize::InputArchive archive = open(path);
  torch::NoGradGuard no_grad;
  read_module(archive, path, "backbone", model->backbone.get());
  read_module(archive, path, "head", model->head.get());
  torch::Tensor queries;
  if (!archive.try_read("prediction_queries", queries))
    throw core::InputError(path, "is a deployed checkpoint; training needs a full one");
  if (!queries.sizes().equals(model->prediction_queries.sizes()))
    throw core::InputError(path, "'prediction_queries' does not match its config");
  model->prediction_queries.copy_(queries);
  read_module(archive, path, "encoder", model->encoder.get());
  read_module(archive, path, "forward_head", model->forward_head.get());
  read_module(archive, path, "inverse_head", model->inverse_head.get());
  // Checkpoints written before G_χ existed have none; it keeps its initial weights then.
  read_module(archive, path, "goal_head", model->goal_head.get(), /*required=*/false);
  read_module(archive, path, "depth_head", model->depth_head.get(), /*required=*/false);
}

void load_control_path(const std::string& path, Backbone& backbone, ActionHead& head) {
  torch::serialize::InputArchive archive = open(path);
  torch::NoGradGuard no_grad;
  read_module(archive, path, "backbone", backbone.get());
  read_module(archive, path, "head", head.get());
}

void save_net(const std::string& path, const torch::nn::Module& net, const CheckpointMeta& meta) {
  torch::serialize::OutputArchive archive;
  archive.write("meta", c10::IValue(meta_json(meta).dump()));
  write_module(&archive, "net", net);
  save(path, archive);
}

void load_net(const std::string& path, torch::nn::Module* net) {
  torch::serialize::InputArchive archive = open(path);
  torch::NoGradGuard no_grad;
  read_module(archive, path, "net", net);
}

namespace {
constexpr const char* kEncoderFormat = "skytopia-encoder-1";
nlohmann::json encoder_shape(const ModelConfig& m) {
  return {{"format", kEncoderFormat},           {"image_size", m.image_size},
          {"encoder_patch", m.encoder_patch},   {"encoder_width", m.encoder_width},
          {"encoder_layers", m.encoder_layers}, {"heads", m.heads}};
}
}  // namespace

void save_encoder(const std::string& path, VideoEncoder& encoder, const ModelConfig& model) {
  torch::serialize::OutputArchive archive;
  archive.write("meta", c10::IValue(encoder_shape(model).dump()));
  write_module(&archive, "encoder", *encoder);
  save(path, archive);
}

void load_encoder(const std::string& path, VideoEncoder& encoder) {
  torch::serialize::InputArchive archive = open(path);
  c10::IValue text;
  if (!archive.try_read("meta", text) || !text.isString())
    throw core::InputError(path, "not an encoder file (no meta)");
  const nlohmann::json j = core::parse_json(text.toStringRef(), path + " meta");
  if (j != encoder_shape(encoder->config))
    throw core::InputError(path, "was pretrained for another encoder shape: " + j.dump() +
                                     ", this config needs " +
                                     encoder_shape(encoder->config).dump());
  torch::NoGradGuard no_grad;
  read_module(archive, path, "encoder", encoder.get());
}

namespace {
constexpr const char* kDepthFormat = "skytopia-depth-net-1";
}  // namespace

void save_depth_net(const std::string& path, DepthNet& net, const DepthNetMeta& m) {
  const nlohmann::json j = {
      {"format", kDepthFormat}, {"image_size", m.image_size}, {"width", m.width},
      {"step", m.step},         {"steps", m.steps},           {"val_scenes", m.val_scenes},
      {"val_loss", m.val_loss}, {"prior_loss", m.prior_loss}, {"data", m.data}};
  torch::serialize::OutputArchive archive;
  archive.write("meta", c10::IValue(j.dump()));
  write_module(&archive, "net", *net);
  save(path, archive);
}

namespace {

DepthNetMeta depth_meta(torch::serialize::InputArchive& archive, const std::string& path) {
  c10::IValue text;
  if (!archive.try_read("meta", text) || !text.isString())
    throw core::InputError(path, "not a depth-net file (no meta)");
  const nlohmann::json j = core::parse_json(text.toStringRef(), path + " meta");
  const core::JsonReader r(j, path + " meta");
  if (!r.has("format") || r.str("format") != kDepthFormat)
    throw core::InputError(path, "not a depth-net file (it is no skytopia-depth-net-1)");
  DepthNetMeta m{.image_size = static_cast<int>(r.count("image_size")),
                 .width = static_cast<int>(r.count("width")),
                 .step = static_cast<int>(r.count("step")),
                 .steps = static_cast<int>(r.count("steps")),
                 .val_scenes = {},
                 .val_loss = r.num("val_loss"),
                 .prior_loss = r.num("prior_loss"),
                 .data = r.str("data")};
  if (m.image_size < 16 || m.image_size % 16 != 0 || m.width < 1 || m.width > 256)
    throw core::InputError(path, "has a depth-net shape that cannot be built");
  for (const nlohmann::json& s : r.at("val_scenes"))
    if (s.is_string()) m.val_scenes.push_back(s.get<std::string>());
  return m;
}

}  // namespace

DepthNetMeta read_depth_meta(const std::string& path) {
  torch::serialize::InputArchive archive = open(path);
  return depth_meta(archive, path);
}

bool is_depth_net_file(const std::string& path) {
  try {
    read_depth_meta(path);
    return true;
  } catch (const core::InputError&) {
    return false;
  }
}

DepthNet load_depth_net(const std::string& path) {
  torch::serialize::InputArchive archive = open(path);  // read once, for the meta and the weights
  const DepthNetMeta m = depth_meta(archive, path);
  DepthNet net(DepthNetConfig{.image_size = m.image_size, .width = m.width});
  torch::NoGradGuard no_grad;
  read_module(archive, path, "net", net.get());
  net->eval();
  return net;
}

}  // namespace skytopia::policy
