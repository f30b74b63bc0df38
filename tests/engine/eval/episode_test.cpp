// Episode files: a round trip keeps every field, and malformed episodes are errors that name them.
#include "engine/eval/episode.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "engine/core/error.h"

namespace skytopia::eval {
namespace {

Episode sample_episode() {
  Episode e;
  e.episode_id = "urban-13/0007";
  e.scene_id = "urban-13";
  e.start_position = {1.5f, 2.25f, 1.9f};
  e.start_yaw = -2.5f;
  e.goal_position = {10.f, 20.f, 1.9f};
  e.goal_yaw = 0.75f;
  e.geodesic_distance = 21.5f;
  e.euclidean_distance = 19.9f;
  e.seed = 0xFFFFFFFFFFFFFFF1ull;
  e.reference_path = {e.start_position, {5.f, 2.25f, 1.9f}, e.goal_position};
  e.subgoals = {{{3.5f, 2.25f, 1.9f}, 0.f, 2.f}, {e.goal_position, 0.75f, 21.5f}};
  return e;
}

TEST(Episode, RoundTripKeepsEveryField) {
  EpisodeSet set;
  set.episodes = {sample_episode(), sample_episode()};
  set.episodes[1].episode_id = "urban-13/0008";
  set.episodes[1].subgoals.clear();
  const EpisodeSet back = parse_episodes(format_episodes(set), "mem.json");
  ASSERT_EQ(back.episodes.size(), 2u);
  const Episode &a = set.episodes[0], &b = back.episodes[0];
  EXPECT_EQ(b.episode_id, a.episode_id);
  EXPECT_EQ(b.scene_id, a.scene_id);
  EXPECT_EQ(b.start_position, a.start_position);
  EXPECT_EQ(b.start_yaw, a.start_yaw);
  EXPECT_EQ(b.goal_position, a.goal_position);
  EXPECT_EQ(b.goal_yaw, a.goal_yaw);
  EXPECT_EQ(b.goal_radius, a.goal_radius);
  EXPECT_EQ(b.geodesic_distance, a.geodesic_distance);
  EXPECT_EQ(b.euclidean_distance, a.euclidean_distance);
  EXPECT_EQ(b.seed, a.seed);
  EXPECT_EQ(b.reference_path, a.reference_path);
  ASSERT_EQ(b.subgoals.size(), 2u);
  EXPECT_EQ(b.subgoals[1].position, a.subgoals[1].position);
  EXPECT_EQ(b.subgoals[0].path_s, a.subgoals[0].path_s);
  EXPECT_TRUE(back.episodes[1].subgoals.empty());
}

TEST(Episode, OneEpisodeIsTheObjectAFileLists) {
  const Episode a = sample_episode();
  const std::string one = format_episode(a);
  const nlohmann::json listed =
      nlohmann::json::parse(format_episodes({{a}, std::nullopt}))["episodes"][0];
  EXPECT_EQ(nlohmann::json::parse(one), listed);
  const Episode b = parse_episode(one, "row 7");
  EXPECT_EQ(format_episode(b), one);
  EXPECT_EQ(b.reference_path, a.reference_path);
  try {
    parse_episode("[1, 2]", "row 7");
    FAIL() << "an array is not an episode";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("row 7"), std::string::npos) << e.what();
  }
}

TEST(Episode, HabitatStyleStartRotationIsWxyz) {
  const nlohmann::json j =
      nlohmann::json::parse(format_episodes({{sample_episode()}, std::nullopt}));
  const nlohmann::json& e = j["episodes"][0];
  // A yaw of -2.5 rad is the quaternion (cos(-1.25), 0, 0, sin(-1.25)).
  EXPECT_NEAR(e["start_rotation"][0].get<double>(), std::cos(-1.25), 1e-6);
  EXPECT_EQ(e["start_rotation"][1].get<double>(), 0.0);
  EXPECT_NEAR(e["start_rotation"][3].get<double>(), std::sin(-1.25), 1e-6);
  EXPECT_NEAR(e["info"]["geodesic_distance"].get<double>(), 21.5, 1e-6);
  EXPECT_NEAR(e["goals"][0]["radius"].get<double>(), 0.5, 1e-6);
}

std::string one(const std::string& body) { return R"({"episodes": [)" + body + "]}"; }

TEST(Episode, MalformedEpisodesNameTheEpisode) {
  std::string good = format_episodes({{sample_episode()}, std::nullopt});
  good = good.substr(good.find('[') + 1);
  good = good.substr(0, good.rfind(']'));
  const std::string missing_goal =
      R"({"episode_id": "x/1", "scene_id": "x", "start_position": [0,0,1], "start_yaw": 0,
          "info": {"geodesic_distance": 3, "euclidean_distance": 2}})";
  try {
    parse_episodes(one(missing_goal), "eps.json");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.input(), "eps.json: episode x/1");
    EXPECT_NE(e.problem().find("goals"), std::string::npos);
  }
  const std::string bad_start =
      R"({"episode_id": "x/2", "scene_id": "x", "start_position": [0,"a",1], "start_yaw": 0})";
  EXPECT_THROW(parse_episodes(one(bad_start), "eps.json"), core::InputError);
  EXPECT_THROW(parse_episodes(one("42"), "eps.json"), core::InputError);
  EXPECT_THROW(parse_episodes("{\"episodes\": 3}", "eps.json"), core::InputError);
  EXPECT_THROW(parse_episodes("not json", "eps.json"), core::InputError);

  std::vector<std::string> errors;
  const EpisodeSet kept =
      parse_episodes_lenient(one(good + "," + missing_goal + ", 7"), "eps.json", &errors);
  EXPECT_EQ(kept.episodes.size(), 1u);
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_NE(errors[0].find("episode x/1"), std::string::npos) << errors[0];
  EXPECT_NE(errors[1].find("episode #2"), std::string::npos) << errors[1];
}

}  // namespace
}  // namespace skytopia::eval
