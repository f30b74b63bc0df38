#include "server/station/ground_station.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>

#include "engine/core/error.h"
#include "engine/core/rng.h"
#include "engine/eval/episode_runner.h"
#include "engine/eval/results_table.h"
#include "engine/nav/difficulty.h"
#include "engine/nav/episode_plan.h"
#include "engine/nav/occupancy_grid.h"
#include "engine/nav/planner.h"
#include "engine/render/image_io.h"
#include "engine/render/renderer.h"
#include "engine/render/top_down_map.h"
#include "engine/scene/catalogue.h"
#include "engine/scene/scene_generator.h"
#include "server/dds/dds.h"
#include "server/dds/remote_vehicle.h"
#include "server/station/flight_recorder.h"
#include "server/station/frame_message.h"
#include "server/station/ground_station_parts.h"
#include "server/station/protocol_constants.h"
#include "server/station/scene_assets.h"
#include "server/station/secret.h"

namespace skytopia::server::station {

namespace {

using nlohmann::json;
using station::error_message;
using station::in_heading_frame;
using Clock = std::chrono::steady_clock;

// Scenes the station keeps loaded for its flights; a flight still holds one that was dropped.
constexpr size_t kScenesHeld = 8;
// Gaussian centres on a Foxglove client's /points: as many as the browser's 3D view shows.
constexpr size_t kFoxglovePoints = 30000;

json vec(const Eigen::Vector3f& v) { return json::array({v.x(), v.y(), v.z()}); }

// InputError naming "speed" unless it is 0 (as fast as possible) or within the protocol's range.
void check_speed(double speed) {
  if (!(speed == 0.0 || (speed >= protocol::kMinSpeed && speed <= protocol::kMaxSpeed)))
    throw core::InputError("speed", "must be 0 (as fast as possible) or 0.25..64");
}

// The checks every flight request gets, planned or flown again from a record.
void check_mode_and_speed(const FlightRequest& r) {
  if (!eval::parse_goal_mode(r.mode))
    throw core::InputError("mode", "'" + r.mode + "' is not point, image or free");
  check_speed(r.speed);
}

uint64_t now_us() {
  return static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(
                                   std::chrono::system_clock::now().time_since_epoch())
                                   .count());
}

// A flight's step as its telemetry message.
Telemetry telemetry(const std::string& flight, const eval::StepRecord& rec) {
  Telemetry t;
  t.flight = flight;
  t.step = rec.step;
  t.time = rec.step * physics::kControlDt;
  t.position = rec.state.position;
  t.orientation = rec.state.orientation;
  t.velocity = rec.state.velocity;
  const Eigen::Vector2f vh = in_heading_frame(rec.state.heading(), t.velocity.x(), t.velocity.y());
  t.v_forward = vh.x(), t.v_left = vh.y();
  t.command_vx = rec.command.vx;
  t.command_vy = rec.command.vy;
  t.command_yaw_rate = rec.command.yaw_rate;
  t.clearance = rec.clearance;
  t.goal_distance = rec.goal_distance;
  return t;
}

}  // namespace

GroundStation::GroundStation(StationOptions options, EpisodeStore* store)
    : options_(std::move(options)),
      store_(store),
      scenes_({.backend = render::parse_backend(options_.renderer),
               .threads = options_.render_threads,
               .capacity = kScenesHeld}),
      view_limit_({.burst = options_.view_burst, .per_second = options_.views_per_second}),
      viewer_views_(view_limit_.options()) {
  SKY_DEMAND(options_.agents.check && options_.agents.make);
  if (!options_.vehicle.empty()) {
    dds::check_name(options_.vehicle, "--vehicle");
    participant_ =
        std::make_unique<dds::Participant>(dds::ParticipantOptions{.domain = options_.dds_domain});
  }
  recorder_sub_ = bus_.subscribe(
      {Topic::kFrame, Topic::kTelemetry, Topic::kPlannedPath, Topic::kFlightEvent}, 1 << 14);
  fanout_sub_ = bus_.subscribe(
      {Topic::kFrame, Topic::kTelemetry, Topic::kPlannedPath, Topic::kFlightEvent}, 1 << 10);
  // Comparison ids must stay unique across restarts: they group rows in the store.
  if (store_)
    if (const std::vector<ComparisonRow> last = store_->comparisons(1); !last.empty())
      next_comparison_ = std::atoi(last[0].comparison.c_str() + 1) + 1;
  recorder_ = std::thread([this] { record(); });
  fanout_ = std::thread([this] { fan_out(); });
  foxglove_ = std::make_unique<FoxgloveLive>(
      &bus_,
      FoxgloveLiveOptions{.name = "skytopia " + options_.version,
                          .session_id = std::to_string(now_us()),
                          .metadata = {{"version", options_.version}, {"role", "viewer"}},
                          .scene_layers = [this](const std::string& id) { return layers(id); }});
}

GroundStation::~GroundStation() {
  std::vector<std::shared_ptr<Flight>> flights;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& [id, f] : flights_) flights.push_back(f);
  }
  for (auto& f : flights) f->stop = true;
  for (auto& f : flights)
    if (f->thread.joinable()) f->thread.join();
  wait_idle();
  closing_ = true;
  recorder_.join();
  fanout_.join();
}

std::optional<SceneLayers> GroundStation::layers(const std::string& id) {
  if (!scene::find_scene(id)) return std::nullopt;
  const std::shared_ptr<nav::CachedScene> s = scenes_.get(id);  // loaded: a flight in it started
  const nav::OccupancyGrid& grid = s->grid();
  SceneLayers out;
  out.map.origin = grid.origin();
  out.map.cell = grid.cell();
  out.map.nx = grid.nx();
  out.map.ny = grid.ny();
  out.map.z = s->scene.spec.bounds.min.z();
  out.map.occupancy.resize(static_cast<size_t>(grid.nx()) * grid.ny());
  for (int j = 0; j < grid.ny(); ++j)
    for (int i = 0; i < grid.nx(); ++i)
      out.map.occupancy[grid.index(i, j)] = grid.free(i, j) ? 0 : 100;
  out.points = decimated_points(s->scene, kFoxglovePoints);
  return out;
}

bool GroundStation::is_operator(const std::string& token) const {
  return same_secret(token, options_.token);
}

bool GroundStation::view_allowed(const HttpRequest& r) {
  if (!view_limit_.allow(r.connection)) return false;
  return is_operator(r.token) || viewer_views_.allow(0);
}

bool GroundStation::ready(const scene::CatalogueEntry& entry) {
  return scenes_.has(entry.id) || scene::is_cached(entry, scene::default_cache_dir());
}

std::shared_ptr<nav::CachedScene> GroundStation::scene(const std::string& id) {
  // Only the catalogue's: a client never names a folder on this machine.
  if (!scene::find_scene(id)) throw core::InputError("scene", "unknown scene '" + id + "'");
  return scenes_.get(id);
}

GroundStation::SceneViews& GroundStation::views(const std::string& id) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::unique_ptr<SceneViews>& v = views_[id];
  if (!v) v = std::make_unique<SceneViews>();
  return *v;
}

eval::Episode GroundStation::plan(const FlightRequest& r, nav::CachedScene& s) const {
  check_mode_and_speed(r);
  const scene::SceneSpec& spec = s.scene.spec;
  const auto check = [&](const Eigen::Vector3f& p, const std::string& what) {
    if (!p.allFinite()) throw core::InputError(what, "must be finite");
    if (p.x() < spec.bounds.min.x() || p.x() > spec.bounds.max.x() || p.y() < spec.bounds.min.y() ||
        p.y() > spec.bounds.max.y())
      throw core::InputError(what, "is outside the scene bounds");
    if (!s.grid().free_at(p.head<2>()))
      throw core::InputError(what, "is inside an obstacle or too close to one");
  };
  check(r.goal, "goal");
  if (r.goal_yaw && !std::isfinite(*r.goal_yaw)) throw core::InputError("goal_yaw", "not finite");
  if (r.start) check(*r.start, "start");
  const std::optional<Eigen::Vector2f> start =
      r.start ? std::optional(r.start->head<2>().eval())
              : nav::random_start(s.grid(), r.goal.head<2>(), r.seed);
  if (!start) throw core::InputError("start", "no free start reaches the goal");
  std::optional<eval::Episode> planned = nav::plan_episode(
      spec, s.grid(), *start, r.goal.head<2>(), std::isfinite(r.start_yaw) ? r.start_yaw : 0.f);
  if (!planned) throw core::InputError("goal", "is not reachable from the start");
  eval::Episode& e = *planned;
  e.geodesic_distance = std::max(e.geodesic_distance, 1e-3f);
  // The operator's goal heading is the final goal view's.
  if (r.goal_yaw) e.subgoals.back().yaw = e.goal_yaw = *r.goal_yaw;
  e.seed = r.seed;
  return e;
}

std::vector<std::shared_ptr<GroundStation::Flight>> GroundStation::launch(
    std::shared_ptr<nav::CachedScene> scene, const eval::Episode& episode, const FlightRequest& r,
    const std::vector<std::string>& agents, const std::string& comparison) {
  reap();  // the flights that ended since the last launch
  std::vector<std::shared_ptr<Flight>> flights;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const std::string& agent : agents) {
      auto f = std::make_shared<Flight>();
      f->request = r;
      f->request.agent = agent;
      f->comparison = comparison;
      f->scene = scene;
      f->speed = r.speed;
      f->episode = episode;
      f->number = static_cast<uint32_t>(next_flight_++);
      f->id = "f" + std::to_string(f->number);
      f->episode.episode_id = "live/" + (comparison.empty() ? f->id : comparison + "/" + f->id);
      flights_[f->id] = f;
      flights.push_back(std::move(f));
    }
    // Under the lock, so that wait_idle cannot find the first run done before it holds its thread.
    flights.front()->thread = std::thread([this, flights] {
      for (const std::shared_ptr<Flight>& f : flights) run_flight(f);
    });
  }
  return flights;
}

std::string GroundStation::fly(const FlightRequest& r) {
  options_.agents.check(r.agent, "agent");
  std::shared_ptr<nav::CachedScene> s = scene(r.scene);
  const eval::Episode e = plan(r, *s);
  return launch(s, e, r, {r.agent}, "").front()->id;
}

Comparison GroundStation::compare(const CompareRequest& c) {
  if (c.agents.size() < 2 || c.agents.size() > protocol::kMaxCompareAgents)
    throw core::InputError("agents", "give 2 to " + std::to_string(protocol::kMaxCompareAgents) +
                                         " agents, not " + std::to_string(c.agents.size()));
  for (const std::string& a : c.agents) options_.agents.check(a, "agents");
  FlightRequest r = c.flight;
  eval::Episode episode;
  std::shared_ptr<nav::CachedScene> s;
  if (c.from) {
    const std::optional<EpisodeRow> row = store_ ? store_->episode(*c.from) : std::nullopt;
    if (!row) throw core::InputError("from", "no recorded episode " + std::to_string(*c.from));
    episode = eval::parse_episode(row->info.episode_json, "episode " + std::to_string(*c.from));
    r.scene = row->info.scene_id;
    r.seed = row->info.seed;
    if (r.mode.empty()) r.mode = row->info.mode;
    check_mode_and_speed(r);
    s = scene(r.scene);
  } else {
    s = scene(r.scene);
    episode = plan(r, *s);
  }
  Comparison out;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    out.id = "c" + std::to_string(next_comparison_++);
  }
  for (const std::shared_ptr<Flight>& f : launch(s, episode, r, c.agents, out.id))
    out.flights.emplace_back(f->request.agent, f->id);
  return out;
}

void GroundStation::run_flight(std::shared_ptr<Flight> f) {
  const eval::GoalMode mode = *eval::parse_goal_mode(f->request.mode);
  std::lock_guard<std::mutex> busy(f->scene->rendering);
  const scene::Scene& s = f->scene->scene;
  const json episode_json = json::parse(eval::format_episode(f->episode));
  // The row is made here, not by the recorder, so that the events can name it.
  int64_t record = -1;
  std::string unrecorded;  // why the store could not take the flight (a full disk)
  if (store_) {
    try {
      record = store_->begin({episode_json.dump(), f->episode.episode_id, s.spec.id,
                              f->request.agent, f->request.mode, f->request.seed, f->comparison});
    } catch (const std::exception& e) {
      unrecorded = e.what();
      std::fprintf(stderr, "skytopia serve: recorder: %s\n", e.what());
    }
  }
  json started = {{"episode", episode_json}, {"agent", f->request.agent},
                  {"mode", f->request.mode}, {"seed", f->request.seed},
                  {"scene", s.spec.id},      {"comparison", f->comparison}};
  if (record >= 0) started["record"] = record;
  publish(FlightEvent{f->id, "started", started.dump()});
  publish(PlannedPath{f->id, f->episode.reference_path});
  try {
    if (!unrecorded.empty())
      throw std::runtime_error("recording failed, so the flight was not flown: " + unrecorded);
    std::unique_ptr<eval::Agent> agent = options_.agents.make(f->request.agent, s);
    eval::RunnerOptions ro;
    ro.render_every = options_.frame_every;
    eval::EpisodeRunner runner(s, &f->scene->renderer(), ro);
    std::unique_lock<std::mutex> vehicle_lock;
    std::unique_ptr<dds::RemoteVehicle> remote;
    if (participant_) {
      vehicle_lock = std::unique_lock<std::mutex>(vehicle_busy_);
      remote = std::make_unique<dds::RemoteVehicle>(
          *participant_, s, dds::RemoteVehicleOptions{.name = options_.vehicle});
    }
    // Pacing restarts from the current step whenever the speed changes.
    Clock::time_point anchor = Clock::now();
    int anchor_step = 0;
    double pace = f->speed;
    const eval::EpisodeResult result = runner.run(
        f->episode, *agent, mode, f->request.seed,
        [&](const eval::StepRecord& rec) {
          if (rec.frame) {
            Frame fr;
            fr.flight = f->id;
            fr.step = rec.step - 1;
            fr.width = rec.frame->width;
            fr.height = rec.frame->height;
            fr.render_time_us = now_us();
            fr.jpeg = std::make_shared<const std::vector<uint8_t>>(
                render::encode_jpeg(*rec.frame, options_.jpeg_quality));
            publish(std::move(fr));
          }
          publish(telemetry(f->id, rec));
          const double speed = f->speed;
          if (speed != pace) anchor = Clock::now(), anchor_step = rec.step, pace = speed;
          if (pace > 0.0)
            std::this_thread::sleep_until(
                anchor + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
                             (rec.step - anchor_step) * physics::kControlDt / pace)));
          return !f->stop.load();
        },
        remote.get());
    std::string failure;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      failure = f->recording_failure;
    }
    if (!failure.empty())
      throw std::runtime_error("recording failed, so the flight was stopped: " + failure);
    json ended = json::parse(eval::format_episode_result(result));
    if (record >= 0) ended["record"] = record;
    publish(FlightEvent{f->id, "ended", ended.dump()});
  } catch (const std::exception& e) {
    json error = error_message(e.what());
    if (record >= 0) error["record"] = record;
    publish(FlightEvent{f->id, "error", error.dump()});
  }
  f->done = true;
}

void GroundStation::recording_failed(const std::string& flight, const std::string& why) {
  std::fprintf(stderr, "skytopia serve: recorder: %s\n", why.c_str());
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = flights_.find(flight);
  if (it == flights_.end() || it->second->done) return;
  it->second->recording_failure = why;
  it->second->stop = true;
}

void GroundStation::publish(Message m) {
  ++published_;
  bus_.publish(m);
}

bool GroundStation::stop(const std::string& flight) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = flights_.find(flight);
  if (it == flights_.end() || it->second->done) return false;
  it->second->stop = true;
  return true;
}

bool GroundStation::set_speed(const std::string& flight, double speed) {
  check_speed(speed);
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = flights_.find(flight);
  if (it == flights_.end() || it->second->done) return false;
  it->second->speed = speed;
  return true;
}

void GroundStation::reap() {
  std::vector<std::shared_ptr<Flight>> finished;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    std::set<std::string> going;  // comparisons with a run still to fly, whose thread goes on
    for (const auto& [id, f] : flights_)
      if (!f->done && !f->comparison.empty()) going.insert(f->comparison);
    for (auto it = flights_.begin(); it != flights_.end();) {
      if (it->second->done && !going.count(it->second->comparison)) {
        finished.push_back(it->second);
        it = flights_.erase(it);
      } else {
        ++it;
      }
    }
  }
  for (auto& f : finished)
    if (f->thread.joinable()) f->thread.join();
}

size_t GroundStation::flights_held() {
  std::lock_guard<std::mutex> lock(mutex_);
  return flights_.size();
}

void GroundStation::wait_idle() {
  for (;;) {
    reap();
    if (flights_held() == 0 && recorded_ + recorder_sub_.dropped() >= published_) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

void GroundStation::record() {
  FlightRecorder recorder(store_, [this](const std::string& flight, const std::string& why) {
    recording_failed(flight, why);
  });
  Message m;
  while (!closing_ || recorder_sub_.size() > 0) {
    if (!recorder_sub_.pop(&m, std::chrono::milliseconds(50))) continue;
    try {
      if (const auto* e = std::get_if<FlightEvent>(&m)) {
        if (e->kind == "started") {
          const json j = json::parse(e->json);
          if (j.contains("record")) recorder.started(e->flight, j["record"].get<int64_t>());
        } else if (!e->recorded) {
          recorder.ended(e->flight, e->kind, e->json);
          FlightEvent done = *e;
          done.recorded = true;
          publish(std::move(done));  // now the browsers hear of it
        }
      } else if (const auto* t = std::get_if<Telemetry>(&m)) {
        recorder.step(*t);
      } else if (const auto* fr = std::get_if<Frame>(&m)) {
        recorder.frame(*fr);
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "skytopia serve: recorder: %s\n", e.what());
    }
    ++recorded_;
  }
}

void GroundStation::fan_out() {
  Message m;
  while (!closing_) {
    if (!fanout_sub_.pop(&m, std::chrono::milliseconds(50))) continue;
    const std::vector<std::shared_ptr<WsConnection>> targets = connections();
    if (targets.empty()) continue;
    if (const auto* fr = std::get_if<Frame>(&m)) {
      // Flight ids are "f<number>"; the number goes into the frame header.
      const FrameHeader h{static_cast<uint32_t>(std::strtoul(fr->flight.c_str() + 1, nullptr, 10)),
                          static_cast<uint32_t>(fr->step), fr->render_time_us};
      std::shared_ptr<const std::vector<uint8_t>> shared =
          std::make_shared<const std::vector<uint8_t>>(encode_frame_message(h, *fr->jpeg));
      for (auto& c : targets) c->send_binary(shared, true);
      continue;
    }
    json j;
    bool droppable = false;
    if (const auto* t = std::get_if<Telemetry>(&m)) {
      const Eigen::Quaternionf& q = t->orientation;
      j = {{"op", "telemetry"},
           {"flight", t->flight},
           {"step", t->step},
           {"t", t->time},
           {"p", vec(t->position)},
           {"q", {q.w(), q.x(), q.y(), q.z()}},
           {"v", vec(t->velocity)},
           {"vb", {t->v_forward, t->v_left}},
           {"cmd", {t->command_vx, t->command_vy, t->command_yaw_rate}},
           {"clearance", t->clearance},
           {"goal_distance", t->goal_distance}};
      droppable = true;
    } else if (const auto* p = std::get_if<PlannedPath>(&m)) {
      json points = json::array();
      for (const Eigen::Vector3f& v : p->points) points.push_back(vec(v));
      j = {{"op", "path"}, {"flight", p->flight}, {"points", points}};
    } else if (const auto* e = std::get_if<FlightEvent>(&m)) {
      // An end reaches the browsers once the recorder has stored it (its recorded copy).
      if (e->kind != "started" && !e->recorded) continue;
      j = {{"op", "event"}, {"flight", e->flight}, {"kind", e->kind}};
      json detail = json::parse(e->json, nullptr, false);
      if (!detail.is_discarded()) j["detail"] = detail;
    }
    const std::string text = j.dump();
    for (auto& c : targets) c->send_text(text, droppable);
  }
}

}  // namespace skytopia::server::station
