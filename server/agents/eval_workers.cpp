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

// Flies one job with RunCache::fly, exactly as a local eval does (one cache per run settings).
// Returns the result's JSON, or empty with `error` set.
std::string fly_job(const dds::EpisodeJob& j,
                    std::map<std::string, std::unique_ptr<RunCache>>* caches, std::string* error) {
  const std::string source = "job " + dds::text(j.job_id);
  try {
    const std::string settings_text = dds::text(j.options_json);
    const RunSettings settings = parse_settings(settings_text, source);
    auto& cache = (*caches)[settings_text];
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
    return eval::format_episode_result(cache->fly(run, *cache->agent(run)));
  } catch (const core::InputError& e) {
    *error = e.what();
  } catch (const std::exception& e) {
    *error = std::string("internal error: ") + e.what();
  }
  return "";
}

void answer(dds::Writer<dds::EpisodeResult>& results, const dds::EpisodeJob& j,
            const std::string& worker, const std::string& json, const std::string& error) {
  const std::string id = dds::text(j.job_id), evaluation = dds::text(j.evaluation);
  dds::EpisodeResult r{};
  r.job_id = dds::str(id);
  r.evaluation = dds::str(evaluation);
  r.worker = dds::str(worker);
  r.attempt = j.attempt;
  r.error = dds::str(error);
  r.json = dds::str(json);
  results.write(r);
}

// One distribute() call: the runs, who has which job, and the loop's stages.
class Coordinator {
 public:
  Coordinator(const std::vector<RunSpec>& runs, const CoordinatorOptions& options,
              const std::function<void(size_t, const RunOutcome&)>& on_result)
      : runs_(runs),
        options_(options),
        on_result_(on_result),
        participant_({.domain = options.domain}),
        jobs_(participant_, topics_.jobs, dds::Qos::kReliable),
        workers_(participant_, topics_.workers, dds::Qos::kReliable),
        results_(participant_, topics_.results, dds::Qos::kReliable),
        evaluation_(unique_id("eval-")),
        settings_(format_settings(options.settings)),
        attempts_(runs.size(), 0),
        outcomes_(runs.size()),
        done_(runs.size(), false) {
    for (const RunSpec& r : runs) episode_json_.push_back(eval::format_episode(r.episode));
    for (size_t i = 0; i < runs.size(); ++i) pending_.push_back(i);
  }

  std::vector<RunOutcome> run(CoordinatorReport* report) {
    while (finished_ < runs_.size()) {
      const Clock::time_point now = Clock::now();
      std::set<std::string> idle = take_heartbeats(now);
      take_results(&idle);
      drop_lost_workers(now, &idle);
      hand_out(idle, now);
      check_workers_seen(now);
      // Until a result comes, or 20 ms for the heartbeats (they come twice a second).
      if (finished_ < runs_.size()) results_.wait(milliseconds(20));
    }
    report_.workers = contributors_.size();
    if (report) *report = report_;
    return outcomes_;
  }

 private:
  struct Out {
    size_t run;
    Clock::time_point sent;
  };

  // Heartbeats: who is alive, and who is idle.
  std::set<std::string> take_heartbeats(Clock::time_point now) {
    std::set<std::string> idle;
    dds::Sample<dds::WorkerStatus> status;
    while (workers_.take(&status, milliseconds(0))) {
      const std::string w = dds::text(status.value.worker);
      last_seen_[w] = now;
      last_any_ = now;
      if (dds::text(status.value.job_id).empty())
        idle.insert(w);
      else
        idle.erase(w);
    }
    return idle;
  }

  // Results: the first one of each run counts. A worker that answered its job is free for the
  // next one now, without waiting for its next heartbeat (one job at a time).
  void take_results(std::set<std::string>* idle) {
    dds::Sample<dds::EpisodeResult> result;
    while (results_.take(&result, milliseconds(0))) {
      if (dds::text(result.value.evaluation) != evaluation_) continue;
      const std::string job = dds::text(result.value.job_id);
      const std::string w = dds::text(result.value.worker);
      const size_t slash = job.rfind('/');
      size_t run = runs_.size();
      if (slash != std::string::npos) run = std::strtoull(job.c_str() + slash + 1, nullptr, 10);
      if (run >= runs_.size()) continue;
      if (auto it = out_.find(w); it != out_.end() && it->second.run == run) {
        out_.erase(it);
        if (last_seen_.count(w)) idle->insert(w);
      }
      if (done_[run]) {
        ++report_.duplicates;
        continue;
      }
      RunOutcome& o = outcomes_[run];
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
      done_[run] = true;
      ++finished_;
      contributors_.insert(w);
      if (on_result_) on_result_(run, o);
    }
  }

  // Lost workers: their jobs go back to the front of the queue.
  void drop_lost_workers(Clock::time_point now, std::set<std::string>* idle) {
    for (auto it = last_seen_.begin(); it != last_seen_.end();) {
      if (now - it->second <= options_.worker_timeout) {
        ++it;
        continue;
      }
      if (auto job = out_.find(it->first); job != out_.end()) {
        const size_t run = job->second.run;
        if (!done_[run]) {
          std::fprintf(stderr,
                       "skytopia: worker %s is silent; its run %zu (%s) goes to another worker\n",
                       it->first.c_str(), run, runs_[run].episode.episode_id.c_str());
          ++attempts_[run];
          pending_.push_front(run);
          ++report_.reassigned;
        }
        out_.erase(job);
      }
      idle->erase(it->first);
      it = last_seen_.erase(it);
    }
  }

  // Idle workers get work; a job the worker never saw is sent again.
  void hand_out(const std::set<std::string>& idle, Clock::time_point now) {
    for (const std::string& w : idle) {
      if (auto job = out_.find(w); job != out_.end()) {
        if (now - job->second.sent > kResendAfter && !done_[job->second.run]) {
          send(w, job->second.run);
          job->second.sent = now;
        }
        continue;
      }
      while (!pending_.empty() && done_[pending_.front()]) pending_.pop_front();
      if (pending_.empty()) break;
      const size_t run = pending_.front();
      pending_.pop_front();
      send(w, run);
      out_[w] = {run, now};
    }
  }

  // With no worker alive: say so after 3 s, and give up after worker_wait.
  void check_workers_seen(Clock::time_point now) {
    if (!last_seen_.empty()) return;
    const int domain = options_.domain;
    if (now - last_any_ > options_.worker_wait)
      throw core::InputError("--workers",
                             "no worker on DDS domain " + std::to_string(domain) + " for " +
                                 std::to_string(options_.worker_wait.count() / 1000) +
                                 " s; start `skytopia worker --domain " + std::to_string(domain) +
                                 "` on this or another machine");
    if (!told_waiting_ && now - last_any_ > std::chrono::seconds(3)) {
      std::fprintf(stderr, "skytopia: waiting for workers on DDS domain %d\n", domain);
      told_waiting_ = true;
    }
  }

  void send(const std::string& worker, size_t run) {
    write_job(jobs_, runs_[run], attempts_[run], evaluation_ + "/" + std::to_string(run),
              evaluation_, worker, episode_json_[run], settings_);
  }

  const std::vector<RunSpec>& runs_;
  const CoordinatorOptions& options_;
  const std::function<void(size_t, const RunOutcome&)>& on_result_;
  dds::Participant participant_;
  const dds::EvalTopics topics_;
  dds::Writer<dds::EpisodeJob> jobs_;
  dds::Reader<dds::WorkerStatus> workers_;
  dds::Reader<dds::EpisodeResult> results_;
  const std::string evaluation_;
  const std::string settings_;
  std::vector<std::string> episode_json_;
  std::deque<size_t> pending_;
  std::vector<uint32_t> attempts_;
  std::vector<RunOutcome> outcomes_;
  std::vector<bool> done_;
  size_t finished_ = 0;
  std::map<std::string, Out> out_;                      // worker → the job it has
  std::map<std::string, Clock::time_point> last_seen_;  // worker → its last heartbeat
  std::set<std::string> contributors_;
  CoordinatorReport report_;
  Clock::time_point last_any_ = Clock::now();
  bool told_waiting_ = false;
};

}  // namespace

std::vector<RunOutcome> distribute(const std::vector<RunSpec>& runs,
                                   const CoordinatorOptions& options,
                                   const std::function<void(size_t, const RunOutcome&)>& on_result,
                                   CoordinatorReport* report) {
  return Coordinator(runs, options, on_result).run(report);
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
    std::string error;
    const std::string json = fly_job(j, &caches, &error);
    answer(results, j, options.name, json, error);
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
