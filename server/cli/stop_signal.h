// Ctrl-C and SIGTERM as a flag, for the verbs that serve until interrupted (sim-node, worker).
//
//   const std::atomic<bool>& stop = cli::stop_on_signals();
//   while (!stop) serve_one();
#pragma once

#include <atomic>

namespace skytopia::server::cli {

/// Installs the handlers (once) and returns the flag they set.
const std::atomic<bool>& stop_on_signals();

}  // namespace skytopia::server::cli
