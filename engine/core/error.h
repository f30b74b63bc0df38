// The project's error policy, in one place.
//
//   SKY_ASSERT(i < n);                       // a bug in our code; checked in debug builds only
//   SKY_DEMAND(grid.size() == nx * ny * nz); // an invariant; checked in every build
//   throw core::InputError(path, "header claims 2^40 vertices but the file holds 120 bytes");
//
// Three levels, as in Drake:
// 1. Programmer errors assert (SKY_ASSERT). They abort with the failed expression in debug
//    builds and cost nothing in release builds.
// 2. Invariants are demanded (SKY_DEMAND). They are always checked and throw
//    core::InternalError, which the CLI reports with exit code 1.
// 3. Bad user input (a file, a message, a flag) throws core::InputError. Its message names the
//    input and says what was wrong or expected, on one line. The CLI prints it and exits with
//    code 2; the server answers the client with it and keeps running.
// Readers never size memory from an untrusted header before checking it against the bytes
// available.
#pragma once

#include <cassert>
#include <stdexcept>
#include <string>

namespace skytopia::core {

/// Bad input from outside the program. what() is "<input>: <problem>".
class InputError : public std::runtime_error {
 public:
  InputError(const std::string& input, const std::string& problem)
      : std::runtime_error(input + ": " + problem), input_(input), problem_(problem) {}
  const std::string& input() const { return input_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string input_;
  std::string problem_;
};

/// A broken invariant: a bug, reported instead of continuing with corrupt state.
class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

/// Exit codes of every command-line verb.
enum ExitCode : int { kExitOk = 0, kExitInternal = 1, kExitBadInput = 2 };

namespace detail {
[[noreturn]] inline void demand_failed(const char* expr, const char* file, int line) {
  throw InternalError(std::string(file) + ":" + std::to_string(line) +
                      ": invariant failed: " + expr);
}
}  // namespace detail

}  // namespace skytopia::core

#define SKY_ASSERT(cond) assert(cond)
#define SKY_DEMAND(cond)         \
  ((cond) ? static_cast<void>(0) \
          : ::skytopia::core::detail::demand_failed(#cond, __FILE__, __LINE__))
