// Evaluation spread over worker processes on a DDS domain: `skytopia eval --workers dds` hands
// each run to a `skytopia worker` as a job and collects the results.
//
//   agents::CoordinatorOptions o{.domain = 0, .settings = settings};
//   std::vector<agents::RunOutcome> out = agents::distribute(runs, o, on_result);
//   ...
//   agents::run_worker({.name = "w1", .domain = 0}, stop);          // in each worker process
//
// The protocol (topics in dds/messages.h, EvalTopics; all reliable):
// - every worker publishes a heartbeat (WorkerStatus) every `heartbeat`, naming the job it runs
//   or none;
// - the coordinator gives a job (EpisodeJob, addressed by worker name) to each idle worker it has
//   no job out with, and sends it again when the worker still reports idle a few heartbeats later
//   (a job written before discovery matched the worker is lost, not queued);
// - a worker runs its job with RunCache::fly, exactly as a local eval does, and publishes the
//   result (EpisodeResult: eval's per-episode JSON, or an error);
// - a worker silent for `worker_timeout` is lost: its job goes back to the front of the queue
//   with attempt + 1. The first result of a run counts; any later one (a lost worker that was only
//   slow) is dropped and counted in duplicates.
// Jobs and results carry the evaluation's id, so several evaluations can share a domain.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "server/agents/eval_runs.h"

namespace skytopia::server::agents {

struct RunOutcome {
  std::optional<eval::EpisodeResult> result;
  std::string json;   ///< the result as eval writes it
  std::string error;  ///< why there is no result
  std::string worker;
};

struct CoordinatorOptions {
  int domain = 0;
  RunSettings settings{};
  std::chrono::milliseconds worker_timeout{5000};
  /// Fail when no worker has been seen for this long.
  std::chrono::milliseconds worker_wait{120000};
};

struct CoordinatorReport {
  size_t workers = 0;     ///< distinct workers that returned results
  size_t reassigned = 0;  ///< jobs handed out again after their worker was lost
  size_t duplicates = 0;  ///< results dropped because their run already had one
};

/// Flies `runs` on the domain's workers. Returns one outcome per run, in order; `on_result` (may
/// be empty) is called as each arrives. Throws core::InputError naming --workers when no worker
/// shows up within worker_wait.
std::vector<RunOutcome> distribute(const std::vector<RunSpec>& runs,
                                   const CoordinatorOptions& options,
                                   const std::function<void(size_t, const RunOutcome&)>& on_result,
                                   CoordinatorReport* report = nullptr);

struct WorkerOptions {
  std::string name{};  ///< unique in the domain
  int domain = 0;
  std::chrono::milliseconds heartbeat{500};
  /// A testing aid: on taking its `stall_on`-th job, stop the heartbeat and hang without
  /// answering, as a machine that froze or lost its network does. 0: never.
  int stall_on = 0;
};

/// Takes jobs addressed to this worker until `stop` is set; prints one line per job on stdout.
void run_worker(const WorkerOptions& options, const std::atomic<bool>& stop);

}  // namespace skytopia::server::agents
