#include "engine/scene/catalogue.h"

#include <gtest/gtest.h>

#include <map>
#include <set>

namespace skytopia::scene {
namespace {

TEST(Catalogue, HoldsThePapersNinetyFourScenes) {
  const auto& all = catalogue();
  ASSERT_EQ(all.size(), 94u);
  std::map<Family, int> per_family, ood_per_family;
  for (const auto& e : all) {
    ++per_family[e.family];
    if (e.split == Split::kOod) ++ood_per_family[e.family];
  }
  EXPECT_EQ(per_family[Family::kIndoor], 18);
  EXPECT_EQ(per_family[Family::kUrban], 48);
  EXPECT_EQ(per_family[Family::kVegetation], 28);
  EXPECT_EQ(ood_per_family[Family::kIndoor], 1);
  EXPECT_EQ(ood_per_family[Family::kUrban], 2);
  EXPECT_EQ(ood_per_family[Family::kVegetation], 2);
}

TEST(Catalogue, IdsAreOrderedUniqueAndStable) {
  const auto& all = catalogue();
  EXPECT_EQ(all.front().id, "indoor-01");
  EXPECT_EQ(all[17].id, "indoor-18");
  EXPECT_EQ(all[18].id, "urban-01");
  EXPECT_EQ(all[65].id, "urban-48");
  EXPECT_EQ(all[66].id, "vegetation-01");
  EXPECT_EQ(all.back().id, "vegetation-28");
  std::set<std::string> ids;
  std::set<uint64_t> seeds;
  for (const auto& e : all) {
    ids.insert(e.id);
    seeds.insert(e.seed);
    EXPECT_EQ(e.id.rfind(std::string(family_name(e.family)) + "-", 0), 0u) << e.id;
    EXPECT_EQ(e.seed, catalogue_seed(e.id));
  }
  EXPECT_EQ(ids.size(), 94u);
  EXPECT_EQ(seeds.size(), 94u);
  // The seed rule is part of the scene's identity: changing it changes every scene.
  EXPECT_EQ(catalogue_seed("indoor-01"), 0xFE58C5CC3CC2B61Dull);
  EXPECT_EQ(catalogue_seed(""), 0xC7046105275136FCull);  // FNV-1a-64 of "skytopia/" alone
}

TEST(Catalogue, OodScenesAreTheFixedFive) {
  std::vector<std::string> ood;
  for (const auto& e : catalogue()) {
    if (e.split == Split::kOod) ood.push_back(e.id);
  }
  EXPECT_EQ(ood, (std::vector<std::string>{"indoor-07", "urban-13", "urban-41", "vegetation-09",
                                           "vegetation-24"}));
}

TEST(Catalogue, FindScene) {
  const CatalogueEntry* e = find_scene("urban-13");
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->family, Family::kUrban);
  EXPECT_EQ(e->split, Split::kOod);
  EXPECT_EQ(e, &catalogue()[18 + 12]);
  EXPECT_EQ(find_scene("vegetation-01")->split, Split::kTrain);
  EXPECT_EQ(find_scene("urban-49"), nullptr);
  EXPECT_EQ(find_scene("indoor-1"), nullptr);
  EXPECT_EQ(find_scene(""), nullptr);
  EXPECT_EQ(find_scene("URBAN-01"), nullptr);
}

TEST(Catalogue, Names) {
  EXPECT_EQ(family_name(Family::kIndoor), "indoor");
  EXPECT_EQ(family_name(Family::kUrban), "urban");
  EXPECT_EQ(family_name(Family::kVegetation), "vegetation");
  EXPECT_EQ(split_name(Split::kTrain), "train");
  EXPECT_EQ(split_name(Split::kOod), "ood");
}

}  // namespace
}  // namespace skytopia::scene
