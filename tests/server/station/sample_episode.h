// A free start and a reachable goal of a catalogue scene, from the episode sampler, for the tests
// that fly the ground station.
#pragma once

#include <cstdint>
#include <string>

#include "engine/eval/episode.h"
#include "engine/nav/episode_sampler.h"
#include "engine/scene/scene_folder.h"
#include "engine/scene/scene_generator.h"

namespace skytopia::testing {

inline eval::Episode sample_episode(const std::string& scene_id, uint64_t seed,
                                    scene::Aabb* bounds = nullptr) {
  const scene::Scene s =
      scene::load_scene(scene::scene_dir(scene_id), scene::kSpecOnly | scene::kSdf);
  nav::SamplerOptions o;
  o.count = 1;
  o.seed = seed;
  if (bounds) *bounds = s.spec.bounds;
  return nav::sample_episodes(s, o).episodes[0];
}

}  // namespace skytopia::testing
