// The camera topic over DDS: 256² JPEG views of a catalogue scene published at --rate Hz on a
// best-effort topic (as the bridge and the sim-node do), received by a second process on the
// shipped loopback configuration. It prints the frames sent and received, the payload, the
// throughput and the latency from publish to receipt (both processes read the same clock).
//
//   build/bench/bench_dds --seconds 10 --rate 50 --scene indoor-01
//
// The evaluation speed-up with worker processes is measured by bench/bench_eval_workers.sh.
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "engine/render/camera.h"
#include "engine/render/image_io.h"
#include "engine/render/renderer.h"
#include "engine/scene/catalogue.h"
#include "engine/scene/scene_generator.h"
#include "server/dds/dds.h"
#include "server/dds/messages.h"

namespace {

using namespace skytopia;
using namespace skytopia::server;
using Clock = std::chrono::steady_clock;

constexpr const char* kTopic = "rt/bench/camera/compressed";

int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// The receiving process: counts frames and latencies until no frame came for 2 s after the first.
int receive(int domain, int write_fd) {
  dds::Participant p({.domain = domain});
  dds::Reader<dds::CompressedImage> r(p, kTopic, dds::Qos::kSensor);
  std::vector<double> latency_ms;
  size_t bytes = 0;
  dds::Sample<dds::CompressedImage> s;
  const char ready = 'r';
  if (write(write_fd, &ready, 1) != 1) return 1;
  const auto give_up = Clock::now() + std::chrono::seconds(60);
  while (Clock::now() < give_up) {
    if (!r.take(&s, std::chrono::milliseconds(latency_ms.empty() ? 500 : 2000))) {
      if (latency_ms.empty()) continue;
      break;
    }
    const int64_t sent =
        static_cast<int64_t>(s.value.header.stamp.sec) * 1000000000 + s.value.header.stamp.nanosec;
    latency_ms.push_back((now_ns() - sent) / 1e6);
    bytes += s.value.data._length;
  }
  std::sort(latency_ms.begin(), latency_ms.end());
  const auto pct = [&](double q) {
    return latency_ms.empty() ? 0.0
                              : latency_ms[std::min(latency_ms.size() - 1,
                                                    static_cast<size_t>(q * latency_ms.size()))];
  };
  char line[256];
  const int n =
      std::snprintf(line, sizeof line, "%zu %zu %.3f %.3f %.3f %.3f\n", latency_ms.size(), bytes,
                    pct(0.5), pct(0.9), pct(0.99), latency_ms.empty() ? 0.0 : latency_ms.back());
  return write(write_fd, line, n) == n ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"DDS camera topic: throughput and latency between two processes on loopback"};
  double seconds = 10.0, rate = 50.0;
  int quality = 80, domain = 90;
  std::string scene_id = "indoor-01";
  app.add_option("--seconds", seconds, "How long to publish")->check(CLI::Range(1.0, 600.0));
  app.add_option("--rate", rate, "Frames per second")->check(CLI::Range(1.0, 1000.0));
  app.add_option("--quality", quality, "JPEG quality")->check(CLI::Range(10, 100));
  app.add_option("--scene", scene_id, "Catalogue scene to render the views from");
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 230));
  CLI11_PARSE(app, argc, argv);

  int fds[2];
  if (pipe(fds) != 0) return 1;
  const pid_t child = fork();  // before any DDS or renderer thread exists in this process
  if (child == 0) {
    close(fds[0]);
    _exit(receive(domain, fds[1]));
  }
  close(fds[1]);

  // Real views: 50 poses along the scene's diagonal, rendered once, so every frame on the wire
  // is a JPEG of the size the stream really carries.
  const scene::CatalogueEntry* entry = scene::find_scene(scene_id);
  if (!entry) {
    std::fprintf(stderr, "bench_dds: --scene: no catalogue scene %s\n", scene_id.c_str());
    return 2;
  }
  const scene::Scene scene = scene::generate_scene(*entry);
  auto renderer = render::make_renderer(render::Backend::kCpu, 0);
  renderer->set_cloud(scene.gaussians, scene.spec.transform);
  const render::Intrinsics k = render::Intrinsics::from_fov(
      render::kDefaultFovDeg, render::kDefaultSize, render::kDefaultSize);
  std::vector<std::vector<uint8_t>> jpegs;
  size_t total = 0;
  const scene::Aabb& b = scene.spec.bounds;
  for (int i = 0; i < 50; ++i) {
    const float t = 0.1f + 0.8f * i / 49.f;
    const Eigen::Vector3f p(b.min.x() + t * (b.max.x() - b.min.x()),
                            b.min.y() + t * (b.max.y() - b.min.y()),
                            0.5f * (scene.spec.flight_z_min + scene.spec.flight_z_max));
    const Eigen::Quaternionf q(Eigen::AngleAxisf(0.3f * i, Eigen::Vector3f::UnitZ()));
    jpegs.push_back(render::encode_jpeg(
        renderer->render(render::Camera::from_body(k, p, q, render::CameraMount{})), quality));
    total += jpegs.back().size();
  }

  dds::Participant p({.domain = domain});
  dds::Writer<dds::CompressedImage> w(p, kTopic, dds::Qos::kSensor);
  char ready = 0;
  if (read(fds[0], &ready, 1) != 1 || !w.wait_matched(1, std::chrono::seconds(30))) {
    std::fprintf(stderr, "bench_dds: the receiver did not match\n");
    return 1;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const int frames = static_cast<int>(seconds * rate);
  const auto period = std::chrono::duration<double>(1.0 / rate);
  const auto start = Clock::now();
  for (int i = 0; i < frames; ++i) {
    std::this_thread::sleep_until(start + std::chrono::duration_cast<Clock::duration>(i * period));
    const std::vector<uint8_t>& jpeg = jpegs[i % jpegs.size()];
    w.write(dds::compressed_image(jpeg, dds::time_of_ns(now_ns())));
  }
  const double sent_s = std::chrono::duration<double>(Clock::now() - start).count();
  char line[256] = {0};
  const ssize_t n = read(fds[0], line, sizeof line - 1);
  int status = 0;
  waitpid(child, &status, 0);
  size_t got = 0, bytes = 0;
  double p50 = 0, p90 = 0, p99 = 0, worst = 0;
  if (n <= 0 ||
      std::sscanf(line, "%zu %zu %lf %lf %lf %lf", &got, &bytes, &p50, &p90, &p99, &worst) != 6) {
    std::fprintf(stderr, "bench_dds: the receiver reported nothing\n");
    return 1;
  }
  std::printf("camera topic %s, %dx%d JPEG q%d (mean %.1f KB), %.0f Hz for %.1f s, %u cores\n",
              kTopic, render::kDefaultSize, render::kDefaultSize, quality, total / 50.0 / 1024.0,
              rate, sent_s, std::thread::hardware_concurrency());
  std::printf("sent %d  received %zu  lost %.2f%%\n", frames, got,
              frames ? 100.0 * (frames - static_cast<double>(got)) / frames : 0.0);
  std::printf("throughput %.1f frames/s  %.2f MB/s\n", got / sent_s, bytes / sent_s / 1e6);
  std::printf("latency ms: p50 %.3f  p90 %.3f  p99 %.3f  max %.3f\n", p50, p90, p99, worst);
  return 0;
}
