// A trained Skytopia policy as an eval::Agent, so eval, serve and compare can fly it.
//
//   policy::SkytopiaAgent agent({.checkpoint = "assets/policy/skytopia.pt"});
//   runner.run(episode, agent, eval::GoalMode::kImage, seed);
//
// Each query resizes the 256² view (and the goal view in image-goal mode) to the model's
// resolution, normalises the state, samples the 7-command chunk in 4 Euler steps and converts it
// back to m/s and rad/s with the checkpoint's extrema; the runner executes the chunk, then asks
// again. With real-time chunking the last `rtc_frozen` commands of a chunk are held back as if
// they ran while the next query computes: the next chunk keeps them (frozen) and inpaints the rest.
// Noise comes from the episode seed, so a run is reproducible.
//
// This header is torch-free; the model lives behind it.
#pragma once

#include <memory>
#include <string>

#include "engine/eval/agent.h"

namespace skytopia::policy {

struct SkytopiaAgentOptions {
  std::string checkpoint;  ///< full or deployed checkpoint
  int rtc_frozen = 0;      ///< 0: execute whole chunks; 1..3: real-time chunking
  int threads = 0;         ///< torch intra-op threads; 0 leaves the process setting alone
};

class SkytopiaAgent : public eval::Agent {
 public:
  /// Throws core::InputError naming the checkpoint when it cannot be read.
  explicit SkytopiaAgent(SkytopiaAgentOptions options);
  ~SkytopiaAgent() override;
  /// The config's name ("skytopia", or an ablation's).
  std::string name() const override;
  /// Only the flow-matching head samples; the regression head (w/ RH) ignores the noise.
  bool uses_seed() const override;
  void reset(const eval::Episode& episode, eval::GoalMode mode, uint64_t seed) override;
  std::vector<physics::Command> act(const eval::Observation& observation) override;

 private:
  struct Model;
  std::unique_ptr<Model> model_;
  SkytopiaAgentOptions options_;
};

}  // namespace skytopia::policy
