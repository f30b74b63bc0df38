#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "policy/baselines/baselines.h"
#include "policy/config.h"
#include "policy/policy_bench.h"
#include "server/cli/commands.h"

namespace skytopia::server::cli {
namespace {

struct BenchArgs {
  std::string config = std::string(SKYTOPIA_POLICY_CONFIGS) + "/skytopia.json";
  std::string checkpoint;
  int iterations = 50;
  int threads = 1;
};

void run_bench_policy(const BenchArgs& a) {
  const policy::Config config = policy::read_config(a.config);
  const policy::PolicyBenchOptions options{
      .checkpoint = a.checkpoint, .iterations = a.iterations, .threads = a.threads};
  const bool skytopia = config.method == "skytopia";
  const policy::PolicyBench b = skytopia ? policy::bench_policy(config, options)
                                         : policy::baselines::bench_network(config, options);
  std::printf("policy %s (%s), image %d², %d torch thread(s), %d timed queries each\n\n",
              b.config_name.c_str(), config.method.c_str(), config.model.image_size, a.threads,
              a.iterations);
  std::printf(
      "| model | goal | parameters | GFLOPs / query | commands / query | latency p50 | latency "
      "p95 |\n");
  std::printf("|---|---|---:|---:|---:|---:|---:|\n");
  for (const policy::PolicyBenchRow& r : b.rows)
    std::printf("| %s | %s | %.2f M | %.3f | %d | %.2f ms | %.2f ms |\n", r.model.c_str(),
                r.goal.c_str(), r.parameters / 1e6, r.flops / 1e9, r.commands, r.p50_ms, r.p95_ms);
  std::printf("\n");
  if (!skytopia) return;  // a baseline has one model: nothing is discarded at deployment
  for (size_t i = 0; i + 1 < b.rows.size(); i += 2) {
    const policy::PolicyBenchRow& d = b.rows[i];
    const policy::PolicyBenchRow& f = b.rows[i + 1];
    std::printf(
        "%s goal: deployment removes %.1f%% of FLOPs (paper: 59.4%%), %.1f%% of "
        "parameters; latency ratio deployed/full %.2f\n",
        d.goal.c_str(), 100.0 * (1 - double(d.flops) / f.flops),
        100.0 * (1 - double(d.parameters) / f.parameters), d.p50_ms / f.p50_ms);
  }
}

}  // namespace

void add_bench_command(CLI::App& app) {
  CLI::App* bench = app.add_subcommand("bench", "Measure costs (see bench/ for the engine's)");
  bench->require_subcommand(1);
  static BenchArgs ba;
  CLI::App* p = bench->add_subcommand(
      "policy",
      "Parameters, FLOPs per query and latency: the deployed Skytopia policy against the full "
      "model, or a baseline (--config policy/configs/bc.json, ...)");
  p->add_option("--config", ba.config, "Policy config")->capture_default_str();
  p->add_option("--checkpoint", ba.checkpoint,
                "Checkpoint of the config's method to load (default: random weights)");
  p->add_option("--iterations", ba.iterations, "Timed queries per row")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  p->add_option("--threads", ba.threads, "Torch threads")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  p->callback([] { run_bench_policy(ba); });
}

}  // namespace skytopia::server::cli
