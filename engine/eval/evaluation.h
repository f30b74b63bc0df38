// Which runs an evaluation flies, and which a process of it flies: the plan `skytopia eval`
// follows, apart from flying.
//
//   eval::Shard s = eval::parse_shard("1/4", "--shard");        // this process: runs 1, 5, 9, ...
//   for (const eval::PlannedRun& r : eval::plan_runs(episodes.size(), modes, seeds, s))
//     fly(episodes[r.episode], r.mode, r.seed);
//
// The runs of an evaluation are episodes × modes × seeds, in that order; run r belongs to shard
// r mod N, so N shards split it deterministically and evenly, and together fly each run once.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/eval/agent.h"

namespace skytopia::eval {

struct Shard {
  size_t index = 0, count = 1;
  bool has(size_t run) const { return run % count == index; }
};

/// "I/N" with 0 ≤ I < N ≤ 100000; empty text is the whole evaluation. Throws core::InputError
/// naming `input` otherwise.
Shard parse_shard(const std::string& text, const std::string& input);

struct PlannedRun {
  size_t episode = 0;  ///< index into the episode list
  GoalMode mode = GoalMode::kPoint;
  uint64_t seed = 0;
};

/// The runs of `shard`, in the order of the whole evaluation.
std::vector<PlannedRun> plan_runs(size_t episodes, const std::vector<GoalMode>& modes,
                                  const std::vector<uint64_t>& seeds, Shard shard);

/// Whether an agent's later seeds may be copied from its first: only when the agent draws nothing
/// from its seed (Agent::uses_seed) and nothing else is seeded either: no image perturbation and a
/// vehicle simulated here, not a remote one. `fly_every_seed` (eval --fly-every-seed) forbids it.
bool may_copy_seeds(bool agent_uses_seed, bool perturbed, bool remote_vehicle, bool fly_every_seed);

}  // namespace skytopia::eval
