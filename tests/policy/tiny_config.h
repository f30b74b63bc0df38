// The smallest configs the policy tests train and run, in milliseconds.
#pragma once

#include "policy/config.h"

namespace skytopia::policy::testing {

inline Config tiny_config() {
  Config c;
  c.name = "tiny";
  ModelConfig& m = c.model;
  m.image_size = 16;
  m.patch = 4;
  m.width = 32;
  m.layers = 2;
  m.heads = 2;
  m.queries_per_transition = 2;
  m.control_queries = 4;
  m.encoder_patch = 8;
  m.encoder_width = 16;
  m.encoder_layers = 1;
  m.forward_layers = 1;
  m.inverse_hidden = 32;
  m.head_width = 32;
  m.head_layers = 1;
  TrainConfig& t = c.train;
  t.batch = 8;
  t.noise_samples = 2;
  t.warmup = 10;
  t.lr_backbone = t.lr_action = t.lr_dynamics = 3e-3;
  t.checkpoint_every = 10;
  t.threads = 1;
  return c;
}

}  // namespace skytopia::policy::testing
