// The ground station on DDS: its streams as ROS 2 topics, goals taken from the domain, and a
// flight of a vehicle that a sim-node simulates in another process.
#include "server/station/dds_bridge.h"

#include <gtest/gtest.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "engine/core/error.h"
#include "engine/scene/scene_folder.h"
#include "engine/scene/scene_generator.h"
#include "server/agents/agents.h"
#include "server/dds/dds.h"
#include "server/dds/messages.h"
#include "server/dds/remote_vehicle.h"
#include "server/station/ground_station.h"
#include "tests/server/background_process.h"
#include "tests/server/station/sample_episode.h"

namespace skytopia::server::station {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using std::chrono::milliseconds;
using std::chrono::seconds;

class Bridge : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const fs::path cache = fs::path(::testing::TempDir()) / "cache";
    setenv("SKYTOPIA_CACHE_DIR", cache.c_str(), 1);
    episode_ = new eval::Episode(skytopia::testing::sample_episode("indoor-01", 5));
  }
  static void TearDownTestSuite() { delete episode_; }

  FlightRequest request() const {
    FlightRequest r;
    r.scene = "indoor-01";
    r.agent = "expert";
    r.start = episode_->start_position;
    r.goal = episode_->goal_position;
    r.speed = 0;
    return r;
  }
  // Events of the station's events topic until one of `kind` (or the timeout).
  static std::optional<json> until_event(dds::Reader<dds::FlightEvent>& events,
                                         const std::string& kind) {
    dds::Sample<dds::FlightEvent> e;
    const auto end = std::chrono::steady_clock::now() + seconds(60);
    while (std::chrono::steady_clock::now() < end)
      if (events.take(&e, milliseconds(200)) && dds::text(e.value.kind) == kind) {
        json j = json::parse(dds::text(e.value.json), nullptr, false);
        j["flight_id"] = dds::text(e.value.flight);
        return j;
      }
    return std::nullopt;
  }
  static eval::Episode* episode_;
};
eval::Episode* Bridge::episode_ = nullptr;

TEST_F(Bridge, AFlightIsOnRos2Topics) {
  StationOptions so;
  so.agents = agents::roster();
  so.renderer = "cpu";
  so.render_threads = 1;
  so.frame_every = 10;
  GroundStation station(so, nullptr);
  DdsBridge bridge(station, {.domain = 48});

  dds::Participant ros({.domain = 48});  // what `ros2 topic echo` would be
  const dds::StationTopics t;
  dds::Reader<dds::Odometry> odom(ros, t.odom, dds::Qos::kSensor);
  dds::Reader<dds::CompressedImage> camera(ros, t.camera, dds::Qos::kSensor);
  dds::Reader<dds::PoseStamped> goal(ros, t.goal, dds::Qos::kReliable);
  dds::Reader<dds::Path> plan(ros, t.plan, dds::Qos::kReliable);
  dds::Reader<dds::FlightEvent> events(ros, t.events, dds::Qos::kReliable);
  // Once our readers see the bridge's writers, the writers see them too and nothing is missed.
  ASSERT_TRUE(events.wait_matched(1, seconds(20)) && goal.wait_matched(1, seconds(20)) &&
              plan.wait_matched(1, seconds(20)) && odom.wait_matched(1, seconds(20)));

  station.fly(request());
  const auto started = until_event(events, "started");
  ASSERT_TRUE(started.has_value());
  EXPECT_EQ((*started)["agent"], "expert");
  const auto ended = until_event(events, "ended");
  ASSERT_TRUE(ended.has_value());
  EXPECT_EQ((*ended)["termination"], "success");

  dds::Sample<dds::PoseStamped> g;
  ASSERT_TRUE(goal.take(&g, seconds(5)));
  Eigen::Vector3f p;
  float yaw;
  dds::pose_of(g.value, &p, &yaw);
  EXPECT_LT((p.head<2>() - episode_->goal_position.head<2>()).norm(), 1e-4f);
  dds::Sample<dds::Path> path;
  ASSERT_TRUE(plan.take(&path, seconds(5))) << "no planned path";
  ASSERT_EQ(path.value.poses._length, episode_->reference_path.size());
  const auto& end = path.value.poses._buffer[path.value.poses._length - 1].pose.position;
  EXPECT_NEAR(end.x, episode_->reference_path.back().x(), 1e-5);
  EXPECT_NEAR(end.y, episode_->reference_path.back().y(), 1e-5);
  dds::Sample<dds::Odometry> o;
  ASSERT_TRUE(odom.take(&o, seconds(5))) << "no odometry";
  EXPECT_STREQ(o.value.child_frame_id, "base_link");
  dds::Sample<dds::CompressedImage> c;
  ASSERT_TRUE(camera.take(&c, seconds(5))) << "no frame";
  EXPECT_EQ(dds::text(c.value.format), "jpeg");
  EXPECT_GT(c.value.data._length, 1000u);
}

TEST_F(Bridge, GoalsFromTheDomainStartFlightsAndBadOnesAreAnswered) {
  StationOptions so;
  so.agents = agents::roster();
  so.renderer = "cpu";
  so.render_threads = 1;
  so.default_agent = "expert";
  GroundStation station(so, nullptr);
  DdsBridge bridge(station, {.domain = 49});

  dds::Participant ros({.domain = 49});
  const dds::StationTopics t;
  dds::Writer<dds::PoseStamped> fly_to(ros, t.goal_request, dds::Qos::kReliable);
  dds::Reader<dds::FlightEvent> events(ros, t.events, dds::Qos::kReliable);
  ASSERT_TRUE(fly_to.wait_matched(1, seconds(20)) && events.wait_matched(1, seconds(20)));

  // Far outside the scene: refused with an error event, and the station carries on.
  fly_to.write(dds::pose_stamped({1e4f, 1e4f, 1.f}, 0.f, dds::wall_time()));
  const auto error = until_event(events, "error");
  ASSERT_TRUE(error.has_value());
  EXPECT_NE((*error)["message"].get<std::string>().find("goal"), std::string::npos) << *error;

  fly_to.write(dds::pose_stamped(episode_->goal_position, 0.f, dds::wall_time()));
  const auto started = until_event(events, "started");
  ASSERT_TRUE(started.has_value());
  EXPECT_EQ((*started)["agent"], "expert");
  EXPECT_EQ((*started)["mode"], "point");
}

TEST_F(Bridge, TheStationFliesASimNodesVehicle) {
  // The sim-node runs as its own process, with the same scene cache.
  const fs::path dir = fs::path(::testing::TempDir());
  testing::Background node(
      dir, "node",
      {"sim-node", "--name", "remote1", "--domain", "50", "--threads", "1", "--renderer", "cpu"});
  ASSERT_TRUE(node.wait_for("scene indoor-01", seconds(120))) << node.err();

  StationOptions so;
  so.agents = agents::roster();
  so.renderer = "cpu";
  so.render_threads = 1;
  so.frame_every = 5;
  so.vehicle = "remote1";
  so.dds_domain = 50;
  GroundStation station(so, nullptr);
  // The browser is told which vehicle it flies.
  HttpRequest get_config;
  get_config.method = "GET";
  get_config.target = "/api/config";
  const HttpResponse config = station.http(get_config);
  EXPECT_EQ(json::parse(config.body)["vehicle"], "dds:remote1 (domain 50)");
  Subscription frames = station.bus().subscribe({Topic::kFrame, Topic::kFlightEvent}, 4096);
  station.fly(request());
  station.wait_idle();
  Message m;
  int views = 0;
  std::string termination;
  while (frames.pop(&m, milliseconds(0))) {
    if (std::holds_alternative<Frame>(m)) ++views;
    if (const auto* e = std::get_if<FlightEvent>(&m); e && e->kind == "ended")
      termination = json::parse(e->json)["termination"];
    if (const auto* e = std::get_if<FlightEvent>(&m); e && e->kind == "error")
      FAIL() << e->json << "\n" << node.err();
  }
  EXPECT_EQ(termination, "success");
  EXPECT_GT(views, 10) << "the browser sees the vehicle's camera";
  EXPECT_TRUE(node.running());
}

TEST_F(Bridge, ASimNodeAnswersBadResetsAndCarriesOn) {
  const fs::path dir = fs::path(::testing::TempDir());
  testing::Background node(dir, "node51",
                           {"sim-node", "--name", "remote2", "--domain", "51", "--threads", "1",
                            "--renderer", "cpu", "--camera-every", "5"});
  ASSERT_TRUE(node.wait_for("scene indoor-01", seconds(120))) << node.err();
  const scene::Scene s =
      scene::load_scene(scene::scene_dir("indoor-01"), scene::kSpecOnly | scene::kSdf);
  dds::Participant p({.domain = 51});
  dds::RemoteVehicle drone(p, s, {.name = "remote2", .timeout = milliseconds(20000)});

  eval::Episode unknown = *episode_;
  unknown.scene_id = "no-such-scene";
  try {
    drone.reset(unknown);
    FAIL() << "an unknown scene was accepted";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("vehicle remote2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no-such-scene"), std::string::npos) << e.what();
  }
  eval::Episode in_wall = *episode_;
  in_wall.start_position = {-100.f, -100.f, 1.f};
  EXPECT_THROW(drone.reset(in_wall), core::InputError);

  // Still there, and it flies: a few steps forward move the vehicle forward.
  drone.reset(*episode_);
  const Eigen::Vector3f start = drone.state().position;
  EXPECT_LT((start - episode_->start_position).norm(), 1e-5f);
  const float yaw = episode_->start_yaw;
  for (int i = 0; i < 25; ++i) drone.step({0.5f, 0.f, 0.f});
  const Eigen::Vector3f moved = drone.state().position - start;
  EXPECT_GT(moved.x() * std::cos(yaw) + moved.y() * std::sin(yaw), 0.05f);
  EXPECT_EQ(drone.steps(), 25);
  const render::Frame view = drone.view();  // step 25 is a camera step with --camera-every 5
  EXPECT_EQ(view.width, 256);
  EXPECT_EQ(drone.stale_views(), 0);
  EXPECT_TRUE(node.running());
}

}  // namespace
}  // namespace skytopia::server::station
