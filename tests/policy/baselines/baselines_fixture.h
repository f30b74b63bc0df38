// What the baseline tests share: tiny configs of every method, a tiny demonstration set, trained
// and untrained runs, and the checks that a run overfits and that an agent flies.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "policy/baselines/baselines.h"
#include "policy/baselines/network.h"
#include "policy/checkpoint.h"
#include "policy/trainer.h"
#include "tests/policy/demo_fixture.h"
#include "tests/policy/tiny_config.h"

namespace skytopia::policy::baselines::testing {

namespace fs = std::filesystem;

inline Config tiny(const std::string& method) {
  Config c = policy::testing::tiny_config();
  c.name = "tiny-" + method;
  c.method = method;
  c.baseline.cnn_width = 4;
  c.baseline.mlp_hidden = 32;
  c.baseline.width = 16;
  c.baseline.layers = 1;
  c.baseline.heads = 2;
  c.baseline.latent = 4;
  c.baseline.unet_width = 8;
  c.baseline.waypoints = 3;
  if (method == "nomad" || method == "vint" || method == "navmorph") c.baseline.context = 2;
  c.baseline.cem_population = 16;
  c.baseline.cem_elites = 4;
  c.baseline.plan_chunks = 2;
  c.baseline.memory_slots = 6;
  c.baseline.memory_top_k = 2;
  return c;
}

// Extrema wider than the unit range, so that normalising a command is not the identity.
inline Normalizer wide_normalizer() {
  Normalizer n;
  n.action_min = {-3, -3, -2};
  n.action_max = {3, 3, 2};
  return n;
}

inline const std::string& demos() {
  static const std::string dir = [] {
    const std::string d = ::testing::TempDir() + "/baseline_demos";
    policy::testing::write_demonstrations(d, 2, 40);
    return d;
  }();
  return dir;
}

inline std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) out.push_back(cell);
  return out;
}

// The mean of loss.csv's `term` column over training rows [from, to).
inline double mean_term(const std::string& log, const std::string& term, int from, int to) {
  std::ifstream in(log);
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = cells(line);
  const size_t column = std::find(header.begin(), header.end(), term) - header.begin();
  EXPECT_LT(column, header.size()) << line;
  double sum = 0;
  int row = 0;
  while (std::getline(in, line)) {
    const std::vector<std::string> c = cells(line);
    if (c[0] == "train" && row >= from && row < to) sum += std::stod(c.at(column));
    row += c[0] == "train";
  }
  return sum / (to - from);
}

// Trains `method` on the tiny set for 200 steps and checks that `term` falls below `ratio` × its
// start (the mean of the first 10 rows against the last 10).
inline void expect_overfits(const std::string& method, const std::string& term, double ratio);

// Trains `method` on the tiny set (once per process) and returns its run folder.
inline std::string trained(const std::string& method, int steps) {
  const std::string out = ::testing::TempDir() + "/run_" + method;
  if (!fs::exists(out + "/deployed.pt"))
    train_policy(tiny(method),
                 {.data_dir = demos(), .out_dir = out, .steps = steps, .holdout_every = 0});
  return out;
}

inline void expect_overfits(const std::string& method, const std::string& term, double ratio) {
  const std::string log = trained(method, 200) + "/loss.csv";
  const double first = mean_term(log, term, 0, 10), last = mean_term(log, term, 190, 200);
  EXPECT_LT(last, ratio * first) << method << " " << term << ": first " << first << " last "
                                 << last;
}

// A fresh network of `method` saved as a deployed checkpoint, with a lopsided action range.
inline std::string untrained(const std::string& method) {
  const std::string path = ::testing::TempDir() + "/untrained_" + method + ".pt";
  torch::manual_seed(5);
  CheckpointMeta meta;
  meta.config = tiny(method);
  meta.normalizer.action_min = {-0.5f, -1.f, -0.8f};
  meta.normalizer.action_max = {2.5f, 1.f, 0.8f};
  meta.deployed = true;
  save_net(path, *make_network(meta.config), meta);
  return path;
}

struct Query {
  render::Frame view = policy::testing::synthetic_view(0.4f, 1.f);
  render::Frame goal = policy::testing::synthetic_view(1.2f, 2.f);
  eval::Observation at(eval::GoalMode mode) const {
    eval::Observation o;
    o.image = &view;
    o.image_goal = mode == eval::GoalMode::kImage;
    o.point_goal = mode == eval::GoalMode::kPoint;
    o.goal_image = o.image_goal ? &goal : nullptr;
    o.state[0] = 0.6f;
    o.state[6] = 3.f;
    o.state[9] = 1.f;
    return o;
  }
};

// Every command finite and within the training set's extrema, `per_query` of them per query.
inline void expect_flies(const std::string& checkpoint, const std::string& name, size_t per_query) {
  const CheckpointMeta meta = read_meta(checkpoint);
  std::unique_ptr<eval::Agent> agent = make_learned_agent({.checkpoint = checkpoint});
  EXPECT_EQ(agent->name(), name);
  const Query q;
  for (eval::GoalMode mode :
       {eval::GoalMode::kPoint, eval::GoalMode::kImage, eval::GoalMode::kFree}) {
    agent->reset({}, mode, 3);
    const std::vector<physics::Command> chunk = agent->act(q.at(mode));
    ASSERT_EQ(chunk.size(), per_query) << eval::goal_mode_name(mode);
    for (const physics::Command& c : chunk) {
      const float v[3] = {c.vx, c.vy, c.yaw_rate};
      for (int d = 0; d < kA; ++d) {
        EXPECT_TRUE(std::isfinite(v[d]));
        EXPECT_GE(v[d], meta.normalizer.action_min[d] - 1e-4f) << "dim " << d;
        EXPECT_LE(v[d], meta.normalizer.action_max[d] + 1e-4f) << "dim " << d;
      }
    }
  }
}

}  // namespace skytopia::policy::baselines::testing
