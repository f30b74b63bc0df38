#include "server/station/dds_bridge.h"

#include <cstdio>
#include <nlohmann/json.hpp>
#include <variant>

#include "engine/core/error.h"
#include "server/dds/dds.h"
#include "server/dds/messages.h"

namespace skytopia::server::station {

struct DdsBridge::Endpoints {
  explicit Endpoints(int domain)
      : participant({.domain = domain}),
        camera(participant, topics.camera, dds::Qos::kSensor),
        odom(participant, topics.odom, dds::Qos::kSensor),
        cmd_vel(participant, topics.cmd_vel, dds::Qos::kSensor),
        goal(participant, topics.goal, dds::Qos::kReliable),
        plan(participant, topics.plan, dds::Qos::kReliable),
        events(participant, topics.events, dds::Qos::kReliable),
        fly_to(participant, topics.goal_request, dds::Qos::kReliable) {}
  dds::StationTopics topics;
  dds::Participant participant;
  dds::Writer<dds::CompressedImage> camera;
  dds::Writer<dds::Odometry> odom;
  dds::Writer<dds::Twist> cmd_vel;
  dds::Writer<dds::PoseStamped> goal;
  dds::Writer<dds::Path> plan;
  dds::Writer<dds::FlightEvent> events;
  dds::Reader<dds::PoseStamped> fly_to;

  void event(const std::string& flight, const std::string& kind, const std::string& json) {
    dds::FlightEvent e{};
    e.header.stamp = dds::wall_time();
    e.header.frame_id = const_cast<char*>(dds::kWorldFrame);
    e.flight = dds::str(flight);
    e.kind = dds::str(kind);
    e.json = dds::str(json);
    events.write(e);
  }
};

DdsBridge::DdsBridge(GroundStation& station, BridgeOptions options)
    : station_(station),
      options_(options),
      dds_(std::make_unique<Endpoints>(options.domain)),
      sub_(station.bus().subscribe(
          {Topic::kFrame, Topic::kTelemetry, Topic::kPlannedPath, Topic::kFlightEvent}, 256)) {
  publisher_ = std::thread([this] { publish_loop(); });
  if (options_.accept_goals) goals_ = std::thread([this] { goal_loop(); });
}

DdsBridge::~DdsBridge() {
  quit_ = true;
  if (publisher_.joinable()) publisher_.join();
  if (goals_.joinable()) goals_.join();
}

void DdsBridge::publish_loop() {
  Message m;
  while (!quit_ && !sub_.closed()) {
    if (!sub_.pop(&m, std::chrono::milliseconds(100))) continue;
    try {
      if (const Frame* f = std::get_if<Frame>(&m)) {
        dds_->camera.write(dds::compressed_image(
            *f->jpeg, dds::time_of_ns(static_cast<int64_t>(f->render_time_us) * 1000)));
      } else if (const Telemetry* t = std::get_if<Telemetry>(&m)) {
        physics::State s;
        s.position = t->position;
        s.orientation = t->orientation;
        s.velocity = t->velocity;
        const dds::Time now = dds::wall_time();
        dds_->odom.write(dds::odometry(s, now));
        dds_->cmd_vel.write(dds::twist({t->command_vx, t->command_vy, t->command_yaw_rate}));
      } else if (const PlannedPath* path = std::get_if<PlannedPath>(&m)) {
        const dds::RosPath plan = dds::ros_path(path->points, dds::wall_time());
        dds_->plan.write(plan.message);
      } else if (const FlightEvent* e = std::get_if<FlightEvent>(&m)) {
        if (e->recorded) continue;  // the recorder's copy of an end already sent
        dds_->event(e->flight, e->kind, e->json);
        if (e->kind != "started") continue;
        const nlohmann::json j = nlohmann::json::parse(e->json, nullptr, false);
        if (j.is_discarded() || !j.contains("episode")) continue;
        const auto& goal = j["episode"]["goals"][0];
        const auto& p = goal["position"];
        dds_->goal.write(dds::pose_stamped(
            Eigen::Vector3f(p[0].get<float>(), p[1].get<float>(), p[2].get<float>()),
            goal.value("yaw", 0.f), dds::wall_time()));
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "skytopia serve: DDS bridge: %s\n", e.what());
    }
  }
}

void DdsBridge::goal_loop() {
  dds::Sample<dds::PoseStamped> s;
  while (!quit_) {
    if (!dds_->fly_to.take(&s, std::chrono::milliseconds(100))) continue;
    FlightRequest r;
    r.scene = station_.options().default_scene;
    r.agent = station_.options().default_agent;
    float yaw = 0.f;
    dds::pose_of(s.value, &r.goal, &yaw);
    r.goal_yaw = yaw;
    try {
      const std::string flight = station_.fly(r);
      std::printf("skytopia serve: DDS goal (%.2f, %.2f): flight %s\n", r.goal.x(), r.goal.y(),
                  flight.c_str());
      std::fflush(stdout);
    } catch (const std::exception& e) {
      // A bad goal is the sender's mistake: tell the domain, carry on.
      dds_->event(
          "", "error",
          nlohmann::json{{"message", std::string(e.what())}, {"topic", dds_->topics.goal_request}}
              .dump());
    }
  }
}

}  // namespace skytopia::server::station
