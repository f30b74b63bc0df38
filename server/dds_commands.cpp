#include "server/dds_commands.h"

#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <cstdio>
#include <memory>
#include <string>

#include "engine/core/error.h"
#include "engine/eval/vehicle.h"
#include "engine/render/image_io.h"
#include "server/dds/dds.h"
#include "server/dds/messages.h"
#include "server/eval_workers.h"
#include "server/scene_args.h"

namespace skytopia::server {

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }
void stop_on_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

struct SimNodeArgs {
  std::string scene = "indoor-01";
  std::string name = "drone";
  int domain = 0;
  std::string renderer = "auto";
  int threads = 0;
  int jpeg_quality = 90;
  int camera_every = 1;
};

// The simulator of one vehicle, answering RemoteVehicle's protocol (server/dds/remote_vehicle.h).
class SimNode {
 public:
  explicit SimNode(const SimNodeArgs& a)
      : args_(a),
        participant_({.domain = a.domain}),
        topics_(dds::vehicle_topics(a.name)),
        reset_(participant_, topics_.reset, dds::Qos::kReliable),
        cmd_(participant_, topics_.cmd_vel, dds::Qos::kReliable),
        status_(participant_, topics_.status, dds::Qos::kLatched),
        odom_(participant_, topics_.odom, dds::Qos::kReliable),
        camera_(participant_, topics_.camera, dds::Qos::kSensor),
        renderer_(render::make_renderer(render::parse_backend(a.renderer), a.threads)) {
    load(a.scene);
  }

  void run() {
    publish_status("", "ready", "waiting for a reset on " + topics_.reset);
    std::printf("skytopia sim-node %s: scene %s on DDS domain %d (%s, %s)\n", args_.name.c_str(),
                scene_id_.c_str(), args_.domain, topics_.odom.c_str(), topics_.camera.c_str());
    std::fflush(stdout);
    dds::Sample<dds::EpisodeSpec> spec;
    dds::Sample<dds::Twist> twist;
    while (!g_stop) {
      // Resets before commands. A client sends a reset only once its last command has been
      // answered, so no command of the old episode can wait behind it.
      if (reset_.take(&spec, std::chrono::milliseconds(0))) {
        on_reset(spec.value);
        continue;
      }
      if (cmd_.take(&twist, std::chrono::milliseconds(20)))
        on_command(dds::command_of(twist.value));
    }
  }

 private:
  void load(const std::string& id) {
    scene_ = scene::load_scene(scene_dir(id));
    renderer_->set_cloud(scene_.gaussians, scene_.spec.transform);
    scene_id_ = id;
  }

  void on_reset(const dds::EpisodeSpec& s) {
    const std::string request = dds::text(s.request_id);
    const std::string scene = dds::text(s.scene_id);
    try {
      if (scene != scene_id_) load(scene);
      const Eigen::Vector3f start = Eigen::Vector3d(s.start.x, s.start.y, s.start.z).cast<float>();
      if (physics::check_contact(scene_.sdf, scene_.spec.bounds, start, options_.vehicle.radius) !=
          physics::Contact::kNone)
        throw core::InputError("episode " + dds::text(s.episode_id),
                               "start is in an obstacle or outside the bounds");
      eval::Episode e;
      e.episode_id = dds::text(s.episode_id);
      e.scene_id = scene;
      e.start_position = start;
      e.start_yaw = static_cast<float>(s.start_yaw);
      vehicle_ = std::make_unique<eval::SimVehicle>(scene_, renderer_.get(), options_);
      vehicle_->reset(e);
      step_ = 0;
      stopped_ = false;
      publish_status(request, "ready", "episode " + e.episode_id);
      publish_step();
    } catch (const std::exception& e) {
      // The client's mistake (an unknown scene, a start in a wall): answer it, carry on.
      vehicle_.reset();
      publish_status(request, "error", e.what());
      std::fprintf(stderr, "skytopia sim-node: reset refused: %s\n", e.what());
    }
  }

  void on_command(const physics::Command& c) {
    if (!vehicle_) return;  // no episode yet
    // After a contact the vehicle stays where it stopped; the client ends the episode.
    if (!stopped_) stopped_ = vehicle_->step(c) != physics::Contact::kNone;
    ++step_;
    publish_step();
  }

  void publish_step() {
    const dds::Time stamp = dds::step_time(step_);
    const physics::State s = vehicle_->state();
    odom_.write(dds::odometry(s, stamp));
    if (step_ % args_.camera_every != 0) return;
    const std::vector<uint8_t> jpeg = render::encode_jpeg(vehicle_->view(), args_.jpeg_quality);
    camera_.write(dds::compressed_image(jpeg, stamp));
  }

  void publish_status(const std::string& request, const std::string& state,
                      const std::string& detail) {
    dds::VehicleStatus st{};
    st.vehicle = dds::str(args_.name);
    st.request_id = dds::str(request);
    st.scene_id = dds::str(scene_id_);
    st.state = dds::str(state);
    st.detail = dds::str(detail);
    status_.write(st);
  }

  SimNodeArgs args_;
  dds::Participant participant_;
  dds::VehicleTopics topics_;
  dds::Reader<dds::EpisodeSpec> reset_;
  dds::Reader<dds::Twist> cmd_;
  dds::Writer<dds::VehicleStatus> status_;
  dds::Writer<dds::Odometry> odom_;
  dds::Writer<dds::CompressedImage> camera_;
  std::unique_ptr<render::Renderer> renderer_;
  eval::RunnerOptions options_;
  scene::Scene scene_;
  std::string scene_id_;
  std::unique_ptr<eval::SimVehicle> vehicle_;
  int step_ = 0;
  bool stopped_ = false;
};

struct WorkerArgs {
  std::string name;
  int domain = 0;
  int stall_on = 0;
};

}  // namespace

void add_dds_commands(CLI::App& app) {
  static SimNodeArgs sa;
  CLI::App* s = app.add_subcommand(
      "sim-node",
      "Run the simulator as a DDS vehicle: camera and odometry out, velocity commands in (fly it "
      "with serve --vehicle dds:NAME or eval --vehicle dds:NAME)");
  s->add_option("--scene", sa.scene, "Scene to load first (a reset may name another)")
      ->capture_default_str();
  s->add_option("--name", sa.name, "Vehicle name: its topics are rt/NAME/...")
      ->capture_default_str();
  s->add_option("--domain", sa.domain, "DDS domain id")
      ->check(CLI::Range(0, 230))
      ->capture_default_str();
  s->add_option("--renderer", sa.renderer, "auto, cpu or gl")->capture_default_str();
  s->add_option("--threads", sa.threads, "CPU renderer threads (0: all cores)")
      ->check(CLI::Range(0, 256));
  s->add_option("--jpeg-quality", sa.jpeg_quality, "Quality of the camera topic's JPEG")
      ->check(CLI::Range(10, 100))
      ->capture_default_str();
  s->add_option("--camera-every", sa.camera_every, "Control steps per camera image (1: 50 Hz)")
      ->check(CLI::Range(1, 50))
      ->capture_default_str();
  s->callback([] {
    dds::check_name(sa.name, "--name");
    stop_on_signals();
    SimNode node(sa);
    node.run();
  });

  static WorkerArgs wa;
  CLI::App* w = app.add_subcommand(
      "worker",
      "Run evaluation jobs from the DDS domain (skytopia eval --workers dds) until interrupted");
  w->add_option("--name", wa.name, "Worker name, unique in the domain (default: host_pid)");
  w->add_option("--domain", wa.domain, "DDS domain id")
      ->check(CLI::Range(0, 230))
      ->capture_default_str();
  w->add_option("--stall-on", wa.stall_on,
                "Testing aid: hang silently on the N-th job, as a frozen machine does")
      ->check(CLI::Range(0, 1000000));
  w->callback([] {
    if (wa.name.empty()) {
      char host[64] = {0};
      gethostname(host, sizeof host - 1);
      std::string h;
      for (const char* c = host; *c; ++c)
        h += std::isalnum(static_cast<unsigned char>(*c)) ? *c : '_';
      if (h.empty() || !std::isalpha(static_cast<unsigned char>(h[0]))) h = "w" + h;
      wa.name = h + "_" + std::to_string(getpid());
    }
    stop_on_signals();
    run_worker({.name = wa.name, .domain = wa.domain, .stall_on = wa.stall_on}, g_stop);
  });
}

}  // namespace skytopia::server
