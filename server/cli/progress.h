// A terminal progress bar for long work, drawn on stderr.
//
//   cli::Progress bar("generating", 94);
//   for (...) { work(); bar.step(id); }
//   bar.finish();
//
// On a terminal it redraws one line; elsewhere (CI logs) it prints one line per step, or at most
// one every `log_every_s` seconds (and the last) when that is given.
#pragma once

#include <chrono>
#include <string>

namespace skytopia::server::cli {

class Progress {
 public:
  Progress(std::string label, size_t total, double log_every_s = 0);
  /// Marks one more unit done; `detail` names it.
  void step(const std::string& detail = "");
  void finish();

 private:
  void draw(const std::string& detail);
  std::string label_;
  size_t total_;
  size_t done_ = 0;
  bool tty_;
  double log_every_s_;
  std::chrono::steady_clock::time_point start_;
  double last_log_s_ = -1e9;
};

}  // namespace skytopia::server::cli
