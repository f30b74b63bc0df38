#include "server/mcap/episode_mcap.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <ostream>
#include <streambuf>

#include "engine/core/error.h"
#include "engine/eval/episode.h"
#include "engine/physics/quadrotor.h"
#include "server/mcap/flight_channels.h"

namespace skytopia::server::mcap {
namespace {

using station::EpisodeRow;
using station::StepRow;

// One run as written: its rows, its episode and the ids of its channels.
struct Run {
  const EpisodeRow* row = nullptr;
  eval::Episode episode;
  std::vector<StepRow> steps;
  std::array<uint16_t, kChannelKinds> channel{};
};

// A message to write. Its payload is made when it is written, so that at most one frame is in
// memory; `index` is the step row for per-step kinds, the frame's step for the camera, and -1 for
// the messages logged once per run.
struct Event {
  uint64_t time;
  size_t run;
  ChannelKind kind;
  int index;
};

std::string episode_name(const EpisodeRow& row) { return "episode " + std::to_string(row.id); }

uint64_t log_time(double seconds, const EpisodeRow& row, int step) {
  // 1e10 s is three centuries: any larger time is a corrupt row, not a flight.
  if (!(std::isfinite(seconds) && seconds >= 0.0 && seconds < 1e10))
    throw core::InputError(episode_name(row), "step " + std::to_string(step) + " has time " +
                                                  std::to_string(seconds) + ", not a time");
  return static_cast<uint64_t>(std::llround(seconds * 1e9));
}

// The time of the step a frame was rendered before.
uint64_t frame_time(const Run& run, int step) {
  const auto it = std::lower_bound(run.steps.begin(), run.steps.end(), step,
                                   [](const StepRow& s, int k) { return s.step < k; });
  const double seconds =
      it != run.steps.end() && it->step == step ? it->time : double{step * physics::kControlDt};
  return log_time(seconds, *run.row, step);
}

std::vector<Run> load_runs(const station::EpisodeStore& store, const Recording& recording) {
  std::vector<Run> runs(recording.runs.size());
  for (size_t i = 0; i < runs.size(); ++i) {
    const EpisodeRow& row = recording.runs[i];
    runs[i].row = &row;
    runs[i].episode = eval::parse_episode(row.info.episode_json, episode_name(row));
    runs[i].steps = store.steps(row.id);
  }
  return runs;
}

// One schema per name, then each run's channels in the order of flight_channels().
void add_channels(const Recording& recording, std::vector<Run>* runs, McapWriter* writer) {
  std::map<std::string_view, uint16_t> schemas;
  for (const ChannelDef& c : flight_channels())
    if (!schemas.count(c.schema))
      schemas[c.schema] = writer->add_schema(c.schema, kSchemaEncoding, schema_json(c.schema));
  std::map<std::string, int> runs_of_agent;
  for (Run& run : *runs) {
    const station::EpisodeInfo& info = run.row->info;
    std::string prefix;
    if (recording.prefix_topics) {
      prefix = "/" + info.agent;
      if (runs_of_agent[info.agent]++ > 0) prefix += "-" + std::to_string(run.row->id);
    }
    const std::map<std::string, std::string> metadata = {
        {"episode", std::to_string(run.row->id)}, {"agent", info.agent}, {"scene", info.scene_id}};
    for (const ChannelDef& c : flight_channels())
      run.channel[static_cast<size_t>(c.kind)] = writer->add_channel(
          schemas.at(c.schema), prefix + std::string(c.topic), kMessageEncoding, metadata);
  }
}

void add_events(const station::EpisodeStore& store, const Run& run, size_t r,
                std::vector<Event>* events) {
  const uint64_t start =
      run.steps.empty() ? 0 : log_time(run.steps[0].time, *run.row, run.steps[0].step);
  for (ChannelKind once : {ChannelKind::kGoal, ChannelKind::kPlannedPath, ChannelKind::kTf})
    events->push_back({start, r, once, -1});
  const std::vector<int> frames = store.frame_steps(run.row->id);
  size_t f = 0;
  for (size_t i = 0; i < run.steps.size(); ++i) {
    const StepRow& s = run.steps[i];
    for (; f < frames.size() && frames[f] <= s.step; ++f)
      events->push_back({frame_time(run, frames[f]), r, ChannelKind::kCamera, frames[f]});
    const uint64_t t = log_time(s.time, *run.row, s.step);
    for (ChannelKind kind : {ChannelKind::kTf, ChannelKind::kPose, ChannelKind::kTelemetry})
      events->push_back({t, r, kind, static_cast<int>(i)});
  }
  for (; f < frames.size(); ++f)
    events->push_back({frame_time(run, frames[f]), r, ChannelKind::kCamera, frames[f]});
}

std::string payload(const station::EpisodeStore& store, const Run& run, const Event& e) {
  switch (e.kind) {
    case ChannelKind::kCamera: {
      const std::optional<std::vector<uint8_t>> jpeg = store.frame(run.row->id, e.index);
      SKY_DEMAND(jpeg);  // listed by frame_steps, and the store never deletes a frame
      return camera_json(e.time, *jpeg);
    }
    case ChannelKind::kPose:
      return foxglove::pose_json(e.time, body_state(run.steps[e.index]));
    case ChannelKind::kTf:
      return e.index < 0 ? camera_tf_json(e.time)
                         : foxglove::body_tf_json(e.time, body_state(run.steps[e.index]));
    case ChannelKind::kTelemetry:
      return foxglove::telemetry_json(e.time, body_state(run.steps[e.index]));
    case ChannelKind::kGoal:
      return goal_json(e.time, run.episode);
    case ChannelKind::kPlannedPath:
      return planned_path_json(e.time, run.episode);
  }
  SKY_DEMAND(false);
  return {};
}

// An ostream's bytes appended to a vector, so that a download is not copied out of a string.
class VectorBuffer : public std::streambuf {
 public:
  explicit VectorBuffer(std::vector<uint8_t>* out) : out_(out) {}

 protected:
  int_type overflow(int_type c) override {
    if (!traits_type::eq_int_type(c, traits_type::eof()))
      out_->push_back(static_cast<uint8_t>(traits_type::to_char_type(c)));
    return traits_type::not_eof(c);
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    out_->insert(out_->end(), s, s + n);
    return n;
  }

 private:
  std::vector<uint8_t>* out_;
};

}  // namespace

Recording episode_recording(const station::EpisodeStore& store, int64_t id) {
  std::optional<EpisodeRow> row = store.episode(id);
  if (!row)
    throw core::InputError("episode " + std::to_string(id), "no such episode in " + store.path());
  return {{std::move(*row)}, false};
}

Recording comparison_recording(const station::EpisodeStore& store, const std::string& comparison) {
  std::vector<EpisodeRow> rows;
  if (!comparison.empty()) rows = store.list({.comparison = comparison});
  if (rows.empty())
    throw core::InputError("comparison " + comparison, "no such comparison in " + store.path());
  std::reverse(rows.begin(), rows.end());  // list() is newest first
  return {std::move(rows), true};
}

void write_recording(const station::EpisodeStore& store, const Recording& recording,
                     McapWriter* writer) {
  std::vector<Run> runs = load_runs(store, recording);
  add_channels(recording, &runs, writer);
  std::vector<Event> events;
  for (size_t r = 0; r < runs.size(); ++r) add_events(store, runs[r], r, &events);
  std::stable_sort(events.begin(), events.end(),
                   [](const Event& a, const Event& b) { return a.time < b.time; });
  for (const Event& e : events) {
    const Run& run = runs[e.run];
    writer->add_message(run.channel[static_cast<size_t>(e.kind)], e.time, payload(store, run, e));
  }
}

std::vector<uint8_t> recording_bytes(const station::EpisodeStore& store,
                                     const Recording& recording) {
  std::vector<uint8_t> bytes;
  VectorBuffer buffer(&bytes);
  std::ostream out(&buffer);
  McapWriter writer(&out);
  write_recording(store, recording, &writer);
  writer.finish();
  return bytes;
}

}  // namespace skytopia::server::mcap
