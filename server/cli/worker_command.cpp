#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cctype>
#include <string>

#include "server/agents/eval_workers.h"
#include "server/cli/commands.h"
#include "server/cli/stop_signal.h"

namespace skytopia::server::cli {

namespace {

struct WorkerArgs {
  std::string name;
  int domain = 0;
  int stall_on = 0;
};

// host_pid, made a valid DDS name.
std::string default_worker_name() {
  char host[64] = {0};
  gethostname(host, sizeof host - 1);
  std::string h;
  for (const char* c = host; *c; ++c) h += std::isalnum(static_cast<unsigned char>(*c)) ? *c : '_';
  if (h.empty() || !std::isalpha(static_cast<unsigned char>(h[0]))) h = "w" + h;
  return h + "_" + std::to_string(getpid());
}

}  // namespace

void add_worker_command(CLI::App& app) {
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
    if (wa.name.empty()) wa.name = default_worker_name();
    const std::atomic<bool>& stop = stop_on_signals();
    agents::run_worker({.name = wa.name, .domain = wa.domain, .stall_on = wa.stall_on}, stop);
  });
}

}  // namespace skytopia::server::cli
