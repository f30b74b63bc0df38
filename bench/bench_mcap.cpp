// `skytopia export`'s speed on a recorded 60 s flight (issue 31 asks for under 1 s): 3000 steps at
// 50 Hz and a frame before every 2nd step, as the station records at its default frame_every, each
// frame a 256² JPEG at the station's quality 80 of a textured, noisy picture. Each iteration opens
// the database read-only and writes the MCAP file, as the command does.
//
//   cmake --build build/dev --target bench_mcap && build/dev/bench/bench_mcap
//
// Counters: the file's MB, its messages, and the JPEG's bytes. BM_WriterOnly, the writer alone
// on messages made beforehand, shows how much of the export is the format and how much the
// store's reads and the JSON.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "engine/core/rng.h"
#include "engine/render/frame.h"
#include "engine/render/image_io.h"
#include "server/mcap/episode_mcap.h"
#include "server/mcap/flight_channels.h"
#include "server/mcap/mcap_writer.h"
#include "tests/server/mcap/sample_recording.h"

namespace {

using namespace skytopia;
using namespace skytopia::server;
namespace fs = std::filesystem;

constexpr int kSteps = 3000, kFrameEvery = 2;

// Stripes, a gradient and pixel noise: JPEG cannot squeeze it much more than a rendered view.
std::vector<uint8_t> textured_jpeg() {
  render::Frame f;
  f.width = f.height = 256;
  f.rgb.resize(256 * 256 * 3);
  core::Rng rng(31);
  for (int y = 0; y < 256; ++y)
    for (int x = 0; x < 256; ++x)
      for (int c = 0; c < 3; ++c) {
        const float v = 110.f + 60.f * std::sin(0.11f * x + 0.7f * c) * std::cos(0.07f * y) +
                        0.3f * y + rng.uniform(-18.f, 18.f);
        f.rgb[(y * 256 + x) * 3 + c] = static_cast<uint8_t>(std::clamp(v, 0.f, 255.f));
      }
  return render::encode_jpeg(f, 80);
}

struct Fixture {
  fs::path dir;
  std::string db;
  int64_t id = 0;
  size_t jpeg_bytes = 0;
  ~Fixture() {
    std::error_code ec;
    if (!dir.empty()) fs::remove_all(dir, ec);
  }
};

const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture f;
    f.dir = fs::temp_directory_path() / ("bench_mcap_" + std::to_string(getpid()));
    fs::create_directories(f.dir);
    f.db = (f.dir / "episodes.db").string();
    station::EpisodeStore store(f.db);
    const std::vector<uint8_t> jpeg = textured_jpeg();
    f.jpeg_bytes = jpeg.size();
    f.id = testing::record_sample_run(&store,
                                      {.steps = kSteps, .frame_every = kFrameEvery, .jpeg = jpeg});
    return f;
  }();
  return f;
}

void BM_ExportEpisode60s(benchmark::State& state) {
  const Fixture& f = fixture();
  const std::string out = (f.dir / "episode.mcap").string();
  mcap::Summary s;
  for (auto _ : state) {
    const station::EpisodeStore store(f.db, station::EpisodeStore::Access::kReadOnly);
    const mcap::Recording r = mcap::episode_recording(store, f.id);
    s = mcap::write_mcap_file(out,
                              [&](mcap::McapWriter& w) { mcap::write_recording(store, r, &w); });
  }
  state.counters["MB"] = static_cast<double>(s.bytes) / 1e6;
  state.counters["messages"] = static_cast<double>(s.messages);
  state.counters["jpeg_bytes"] = static_cast<double>(f.jpeg_bytes);
}
BENCHMARK(BM_ExportEpisode60s)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

// The writer alone: the export's messages, their JSON made beforehand, into memory.
void BM_WriterOnly(benchmark::State& state) {
  const Fixture& f = fixture();
  const station::EpisodeStore store(f.db, station::EpisodeStore::Access::kReadOnly);
  const std::vector<station::StepRow> steps = store.steps(f.id);
  const std::vector<uint8_t> jpeg = *store.frame(f.id, 0);
  std::vector<std::pair<uint64_t, std::string>> camera, per_step;
  for (const station::StepRow& s : steps) {
    const auto t = static_cast<uint64_t>(std::llround(s.time * 1e9));
    if (s.step % kFrameEvery == 0) camera.emplace_back(t, mcap::camera_json(t, jpeg));
    per_step.emplace_back(t, foxglove::pose_json(t, mcap::body_state(s)));
  }
  for (auto _ : state) {
    std::ostringstream out;
    mcap::McapWriter w(&out);
    const uint16_t schema = w.add_schema("s", "jsonschema", "{}");
    const uint16_t images = w.add_channel(schema, "/camera", "json");
    const uint16_t poses = w.add_channel(schema, "/pose", "json");
    size_t c = 0;
    for (const auto& [t, json] : per_step) {
      if (c < camera.size() && camera[c].first == t) w.add_message(images, t, camera[c++].second);
      for (int k = 0; k < 3; ++k) w.add_message(poses, t, json);  // pose, tf and telemetry's share
    }
    benchmark::DoNotOptimize(w.finish());
  }
}
BENCHMARK(BM_WriterOnly)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
