// The platform's 94 procedural scenes: 18 indoor, 48 urban and 28 vegetation, as in the paper.
//
//   for (const scene::CatalogueEntry& e : scene::catalogue()) {
//     if (e.split == scene::Split::kOod) continue;  // held out: never trained on
//     auto plan = scene::procedural::plan_scene(e.family, e.seed);
//   }
//   const scene::CatalogueEntry* e = scene::find_scene("urban-13");  // nullptr if unknown
//
// Ids are `<family>-NN`, numbered from 01 within each family, listed indoor, urban, vegetation.
// Seeds follow one fixed rule, seed = FNV-1a-64("skytopia/" + id), so an id always means the same
// scene. Five scenes are out-of-distribution (OOD): indoor-07, urban-13, urban-41, vegetation-09
// and vegetation-24; the rest are for training.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace skytopia::scene {

/// The catalogue's version: bumped whenever generation changes what any scene looks like or where
/// its obstacles are. Scene folders and frozen benchmark files carry it; a cached scene of another
/// version is regenerated, and a benchmark of another version is refused. Version 1 was the
/// catalogue before versions were recorded; 2 has cluttered layouts, baked light and a sky.
inline constexpr int kCatalogueVersion = 2;

/// The procedural scene families.
enum class Family { kIndoor, kUrban, kVegetation };

/// "indoor", "urban" or "vegetation".
std::string_view family_name(Family f);

/// Whether a scene may be trained on (kTrain) or is held out for evaluation (kOod).
enum class Split { kTrain, kOod };

/// "train" or "ood".
std::string_view split_name(Split s);

struct CatalogueEntry {
  std::string id;  ///< e.g. "urban-07"
  Family family;
  uint64_t seed;
  Split split;
};

/// All 94 scenes, in a fixed order (see the file comment).
const std::vector<CatalogueEntry>& catalogue();

/// The entry with this id, or nullptr if there is none.
const CatalogueEntry* find_scene(std::string_view id);

/// The seed rule: FNV-1a-64 of "skytopia/" + id.
uint64_t catalogue_seed(std::string_view id);

}  // namespace skytopia::scene
