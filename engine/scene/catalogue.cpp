#include "engine/scene/catalogue.h"

#include <algorithm>
#include <array>

namespace skytopia::scene {
namespace {

struct FamilySpan {
  Family family;
  int count;
};
constexpr std::array<FamilySpan, 3> kFamilies = {
    {{Family::kIndoor, 18}, {Family::kUrban, 48}, {Family::kVegetation, 28}}};

// Spread through each family's list so that no stretch of seeds is over-represented.
constexpr std::array<std::string_view, 5> kOod = {"indoor-07", "urban-13", "urban-41",
                                                  "vegetation-09", "vegetation-24"};

std::vector<CatalogueEntry> build() {
  std::vector<CatalogueEntry> out;
  for (const auto& f : kFamilies) {
    for (int i = 1; i <= f.count; ++i) {
      std::string id =
          std::string(family_name(f.family)) + (i < 10 ? "-0" : "-") + std::to_string(i);
      const bool ood = std::find(kOod.begin(), kOod.end(), id) != kOod.end();
      const uint64_t seed = catalogue_seed(id);
      out.push_back({std::move(id), f.family, seed, ood ? Split::kOod : Split::kTrain});
    }
  }
  return out;
}

}  // namespace

std::string_view family_name(Family f) {
  switch (f) {
    case Family::kIndoor:
      return "indoor";
    case Family::kUrban:
      return "urban";
    case Family::kVegetation:
      return "vegetation";
  }
  return "unknown";
}

std::string_view split_name(Split s) { return s == Split::kOod ? "ood" : "train"; }

uint64_t catalogue_seed(std::string_view id) {
  uint64_t h = 0xCBF29CE484222325ull;
  auto mix = [&h](std::string_view s) {
    for (unsigned char c : s) {
      h ^= c;
      h *= 0x100000001B3ull;
    }
  };
  mix("skytopia/");
  mix(id);
  return h;
}

const std::vector<CatalogueEntry>& catalogue() {
  static const std::vector<CatalogueEntry> entries = build();
  return entries;
}

const CatalogueEntry* find_scene(std::string_view id) {
  for (const auto& e : catalogue()) {
    if (e.id == id) return &e;
  }
  return nullptr;
}

}  // namespace skytopia::scene
