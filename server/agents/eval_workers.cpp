#include "server/agents/eval_workers.h"

#include <unistd.h>

#include <cstdio>
#include <deque>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <thread>

#include "engine/core/error.h"
#include "engine/eval/results_table.h"
#include "server/dds/dds.h"
#include "server/dds/messages.h"

namespace skytopia::server::agents {

namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

// A worker still idle this long after its job was sent never saw it (four default heartbeats).
constexpr milliseconds kResendAfter{2000};

std::string unique_id(const std::string& prefix) {
  char host[64] = {0};
  gethostname(host, sizeof host - 1);
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s%s-%d-%08x", prefix.c_str(), host, static_cast<int>(getpid()),
                std::random_device{}());
  return buf;
}

// A job for `worker`; the sample points into the strings given and into `run`.
void write_job(dds::Writer<dds::EpisodeJob>& w, const RunSpec& run, uint32_t attempt,
               const std::string& job_id, const std::string& evaluation, const std::string& worker,
               const std::string& episode_json, const std::string& settings) {
  const std::string mode(eval::goal_mode_name(run.mode));
  const std::string no_request;
  dds::EpisodeJob j{};
  j.job_id = dds::str(job_id);
  j.evaluation = dds::str(evaluation);
  j.worker = dds::str(worker);
  j.attempt = attempt;
  j.agent = dds::str(run.agent);
  j.checkpoint = dds::str(run.overrides.checkpoint);
  j.rtc = run.overrides.rtc_frozen;
  j.mode = dds::str(mode);
  j.seed = run.seed;
  j.episode = dds::episode_spec(run.episode, no_request, episode_json);
  j.options_json = dds::str(settings);
  w.write(j);
}

}  // namespace

std::vector<RunOutcome> distribute(const std::vector<RunSpec>& runs,
                                   const CoordinatorOptions& options,
                                   const std::function<void(size_t, const RunOutcome&)>& on_result,
                                   CoordinatorReport* report) {
  dds::Participant participant({.domain = options.domain});
  const dds::EvalTopics topics;
  dds::Writer<dds::EpisodeJob> jobs(participant, topics.jobs, dds::Qos::kReliable);
  dds::Reader<dds::WorkerStatus> workers(participant, topics.workers, dds::Qos::kReliable);
  dds::Reader<dds::EpisodeResult> results(participant, topics.results, dds::Qos::kReliable);

  const std::string evaluation = unique_id("eval-");
  const std::string settings = format_settings(options.settings);
  std::vector<std::string> episode_json(runs.size());
  for (size_t i = 0; i < runs.size(); ++i) episode_json[i] = eval::format_episode(runs[i].episode);

  struct Out {
    size_t run;
    Clock::time_point sent;
  };
  std::deque<size_t> pending;
  for (size_t i = 0; i < runs.size(); ++i) pending.push_back(i);
  std::vector<uint32_t> attempts(runs.size(), 0);
  std::vector<RunOutcome> outcomes(runs.size());
  std::vector<bool> done(runs.size(), false);
  size_t finished = 0;
  std::map<std::string, Out> out;                      // worker → the job it has
  std::map<std::string, Clock::time_point> last_seen;  // worker → its last heartbeat
  std::set<std::string> contributors;
  CoordinatorReport rep;
  Clock::time_point last_any = Clock::now();
  bool told_waiting = false;

  const auto send = [&](const std::string& worker, size_t run) {
    write_job(jobs, runs[run], attempts[run], evaluation + "/" + std::to_string(run), evaluation,
              worker, episode_json[run], settings);
  };

  dds::Sample<dds::WorkerStatus> status;
  dds::Sample<dds::EpisodeResult> result;
  while (finished < runs.size()) {
    const Clock::time_point now = Clock::now();
    // Heartbeats: who is alive, and who is idle.
    std::set<std::string> idle;
    while (workers.take(&status, milliseconds(0))) {
      const std::string w = dds::text(status.value.worker);
      last_seen[w] = now;
      last_any = now;
      if (dds::text(status.value.job_id).empty())
        idle.insert(w);
      else
        idle.erase(w);
    }
    // Results: the first one of each run counts.
    while (results.take(&result, milliseconds(0))) {
      if (dds::text(result.value.evaluation) != evaluation) continue;
      const std::string job = dds::text(result.value.job_id);
      const std::string w = dds::text(result.value.worker);
      const size_t slash = job.rfind('/');
      size_t run = runs.size();
      if (slash != std::string::npos) run = std::strtoull(job.c_str() + slash + 1, nullptr, 10);
      if (run >= runs.size()) continue;
      // One job at a time: a worker that answered its job is free for the next one now, without
      // waiting for its next heartbeat.
      auto it = out.find(w);
      if (it != out.end() && it->second.run == run) {
        out.erase(it);
        if (last_seen.count(w)) idle.insert(w);
      }
      if (done[run]) {
        ++rep.duplicates;
        continue;
      }
      RunOutcome& o = outcomes[run];
      o.worker = w;
      o.error = dds::text(result.value.error);
      o.json = dds::text(result.value.json);
      if (o.error.empty()) {
        try {
          o.result = eval::parse_episode_result(o.json, "result of " + job + " from " + w);
        } catch (const core::InputError& e) {
          o.error = e.what();
        }
      }
      done[run] = true;
      ++finished;
      contributors.insert(w);
      if (on_result) on_result(run, o);
    }
    // Lost workers: their jobs go back to the front of the queue.
    for (auto it = last_seen.begin(); it != last_seen.end();) {
      if (now - it->second <= options.worker_timeout) {
        ++it;
        continue;
      }
      auto job = out.find(it->first);
      if (job != out.end()) {
        if (!done[job->second.run]) {
          std::fprintf(
              stderr, "skytopia: worker %s is silent; its run %zu (%s) goes to another worker\n",
              it->first.c_str(), job->second.run, runs[job->second.run].episode.episode_id.c_str());
          ++attempts[job->second.run];
          pending.push_front(job->second.run);
          ++rep.reassigned;
        }
        out.erase(job);
      }
      idle.erase(it->first);
      it = last_seen.erase(it);
    }
    // Idle workers get work; a job the worker never saw is sent again.
    for (const std::string& w : idle) {
      auto job = out.find(w);
      if (job != out.end()) {
        if (now - job->second.sent > kResendAfter && !done[job->second.run]) {
          send(w, job->second.run);
          job->second.sent = now;
        }
        continue;
      }
      while (!pending.empty() && done[pending.front()]) pending.pop_front();
      if (pending.empty()) break;
      const size_t run = pending.front();
      pending.pop_front();
      send(w, run);
      out[w] = {run, now};
    }
    if (last_seen.empty()) {
      if (now - last_any > options.worker_wait)
        throw core::InputError(
            "--workers", "no worker on DDS domain " + std::to_string(options.domain) + " for " +
                             std::to_string(options.worker_wait.count() / 1000) +
                             " s; start `skytopia worker --domain " +
                             std::to_string(options.domain) + "` on this or another machine");
      if (!told_waiting && now - last_any > std::chrono::seconds(3)) {
        std::fprintf(stderr, "skytopia: waiting for workers on DDS domain %d\n", options.domain);
        told_waiting = true;
      }
    }
    // Until a result comes, or 20 ms for the heartbeats (they come twice a second).
    if (finished < runs.size()) results.wait(milliseconds(20));
  }
  rep.workers = contributors.size();
  if (report) *report = rep;
  return outcomes;
}

void run_worker(const WorkerOptions& options, const std::atomic<bool>& stop) {
  dds::check_name(options.name, "--name");
  dds::Participant participant({.domain = options.domain});
  const dds::EvalTopics topics;
  // The job reader exists before the first heartbeat, so a coordinator that hears it can reach it.
  dds::Reader<dds::EpisodeJob> jobs(participant, topics.jobs, dds::Qos::kReliable);
  dds::Writer<dds::WorkerStatus> heartbeats(participant, topics.workers, dds::Qos::kReliable);
  dds::Writer<dds::EpisodeResult> results(participant, topics.results, dds::Qos::kReliable);

  std::mutex mutex;
  std::string current;  // the job being run, for the heartbeat
  uint32_t done = 0;
  std::atomic<bool> quit{false};
  std::thread beat([&] {
    while (!quit) {
      std::string job;
      uint32_t n;
      {
        std::lock_guard lock(mutex);
        job = current;
        n = done;
      }
      dds::WorkerStatus s{};
      s.worker = dds::str(options.name);
      s.job_id = dds::str(job);
      s.done = n;
      try {
        heartbeats.write(s);
      } catch (const dds::DdsError& e) {
        std::fprintf(stderr, "skytopia worker: %s\n", e.what());
      }
      for (int i = 0; i < 10 && !quit; ++i) std::this_thread::sleep_for(options.heartbeat / 10);
    }
  });

  std::printf("skytopia worker %s: on DDS domain %d, waiting for jobs\n", options.name.c_str(),
              options.domain);
  std::fflush(stdout);
  std::map<std::string, std::unique_ptr<RunCache>> caches;  // by settings
  std::set<std::string> seen;                               // job ids already run
  dds::Sample<dds::EpisodeJob> job;
  while (!stop) {
    if (!jobs.take(&job, milliseconds(100))) continue;
    const dds::EpisodeJob& j = job.value;
    if (dds::text(j.worker) != options.name) continue;
    const std::string id = dds::text(j.job_id);
    const std::string key = id + "#" + std::to_string(j.attempt);
    if (!seen.insert(key).second) continue;  // sent again before our heartbeat said we had it
    {
      std::lock_guard lock(mutex);
      current = id;
    }
    std::printf("worker %s: job %s started\n", options.name.c_str(), id.c_str());
    std::fflush(stdout);
    if (options.stall_on > 0 && static_cast<int>(seen.size()) == options.stall_on) {
      quit = true;
      beat.join();
      std::printf("worker %s: stalling (--stall-on %d)\n", options.name.c_str(), options.stall_on);
      std::fflush(stdout);
      while (!stop) std::this_thread::sleep_for(milliseconds(100));
      return;
    }
    std::string json, error;
    const std::string source = "job " + id;
    try {
      const std::string settings_text = dds::text(j.options_json);
      const RunSettings settings = parse_settings(settings_text, source);
      auto& cache = caches[settings_text];
      if (!cache) cache = std::make_unique<RunCache>(settings);
      RunSpec run;
      run.episode = eval::parse_episode(dds::text(j.episode.json), source);
      run.agent = dds::text(j.agent);
      run.overrides = {.checkpoint = dds::text(j.checkpoint), .rtc_frozen = j.rtc};
      const auto mode = eval::parse_goal_mode(dds::text(j.mode));
      if (!mode) throw core::InputError(source, "mode '" + dds::text(j.mode) + "' is unknown");
      run.mode = *mode;
      run.seed = j.seed;
      check_agent(run.agent, run.overrides);
      json = eval::format_episode_result(cache->fly(run, *cache->agent(run)));
    } catch (const core::InputError& e) {
      error = e.what();
    } catch (const std::exception& e) {
      error = std::string("internal error: ") + e.what();
    }
    dds::EpisodeResult r{};
    const std::string evaluation = dds::text(j.evaluation);
    r.job_id = dds::str(id);
    r.evaluation = dds::str(evaluation);
    r.worker = dds::str(options.name);
    r.attempt = j.attempt;
    r.error = dds::str(error);
    r.json = dds::str(json);
    results.write(r);
    {
      std::lock_guard lock(mutex);
      current.clear();
      ++done;
    }
    std::printf("worker %s: job %s %s\n", options.name.c_str(), id.c_str(),
                error.empty() ? "done" : ("failed: " + error).c_str());
    std::fflush(stdout);
  }
  quit = true;
  beat.join();
}

}  // namespace skytopia::server::agents
