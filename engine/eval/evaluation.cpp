#include "engine/eval/evaluation.h"

#include <cstdio>

#include "engine/core/error.h"

namespace skytopia::eval {

Shard parse_shard(const std::string& text, const std::string& input) {
  if (text.empty()) return {};
  size_t i = 0, n = 0;
  char slash = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%zu%c%zu%c", &i, &slash, &n, &extra) != 3 || slash != '/' ||
      n < 1 || n > 100000 || i >= n)
    throw core::InputError(input, "'" + text + "' is not I/N with 0 <= I < N <= 100000");
  return {i, n};
}

std::vector<PlannedRun> plan_runs(size_t episodes, const std::vector<GoalMode>& modes,
                                  const std::vector<uint64_t>& seeds, Shard shard) {
  std::vector<PlannedRun> out;
  size_t r = 0;
  for (size_t e = 0; e < episodes; ++e)
    for (GoalMode mode : modes)
      for (uint64_t seed : seeds)
        if (shard.has(r++)) out.push_back({e, mode, seed});
  return out;
}

bool may_copy_seeds(bool agent_uses_seed, bool perturbed, bool remote_vehicle,
                    bool fly_every_seed) {
  return !agent_uses_seed && !perturbed && !remote_vehicle && !fly_every_seed;
}

}  // namespace skytopia::eval
