#include "server/cli/progress.h"

#include <unistd.h>

#include <cstdio>

namespace skytopia::server::cli {

Progress::Progress(std::string label, size_t total, double log_every_s)
    : label_(std::move(label)),
      total_(total),
      tty_(isatty(fileno(stderr)) != 0),
      log_every_s_(log_every_s),
      start_(std::chrono::steady_clock::now()) {}

void Progress::step(const std::string& detail) {
  ++done_;
  draw(detail);
}

void Progress::draw(const std::string& detail) {
  const double frac = total_ ? static_cast<double>(done_) / static_cast<double>(total_) : 1.0;
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (!tty_ && done_ < total_ && elapsed - last_log_s_ < log_every_s_) return;
  last_log_s_ = elapsed;
  const double eta =
      done_ ? elapsed / static_cast<double>(done_) * static_cast<double>(total_ - done_) : 0;
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(frac * kWidth);
  std::string bar(static_cast<size_t>(filled), '#');
  bar.resize(kWidth, '.');
  std::fprintf(stderr, "%s%s [%s] %zu/%zu %3.0f%% %.0fs elapsed, %.0fs left  %s%s",
               tty_ ? "\r" : "", label_.c_str(), bar.c_str(), done_, total_, 100.0 * frac, elapsed,
               eta, detail.c_str(), tty_ ? "\033[K" : "\n");
  std::fflush(stderr);
}

void Progress::finish() {
  if (tty_) std::fputc('\n', stderr);
}

}  // namespace skytopia::server::cli
