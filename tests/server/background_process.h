// A `skytopia` process beside a test (a sim-node, a worker): started with its own scene cache,
// its output in files, killed and reaped when the test is done with it.
//
//   testing::Background node(dir_, "node", {"sim-node", "--name", "d1", "--domain", "41"});
//   ASSERT_TRUE(node.wait_for("scene indoor-01", std::chrono::seconds(60))) << node.err();
#pragma once

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

namespace skytopia::testing {

class Background {
 public:
  Background(const std::filesystem::path& dir, const std::string& name,
             const std::vector<std::string>& args)
      : out_(dir / (name + ".out")), err_(dir / (name + ".err")) {
    const std::string cache = (dir / "cache").string();
    pid_ = fork();
    if (pid_ == 0) {
      setenv("SKYTOPIA_CACHE_DIR", cache.c_str(), 1);
      if (!freopen(out_.c_str(), "w", stdout) || !freopen(err_.c_str(), "w", stderr)) _exit(127);
      std::vector<char*> argv{const_cast<char*>(SKYTOPIA_BIN)};
      for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      execv(SKYTOPIA_BIN, argv.data());
      _exit(127);
    }
  }
  ~Background() { stop(SIGKILL); }
  Background(const Background&) = delete;
  Background& operator=(const Background&) = delete;

  /// Waits until its stdout holds `text`; false on timeout or when it exited first.
  bool wait_for(const std::string& text, std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      if (out().find(text) != std::string::npos) return true;
      if (!running()) return out().find(text) != std::string::npos;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }
  bool running() {
    if (pid_ <= 0) return false;
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      exit_status_ = status;
      return false;
    }
    return true;
  }
  /// Sends `sig` and reaps the process; returns its wait status.
  int stop(int sig = SIGTERM) {
    if (pid_ > 0) {
      kill(pid_, sig);
      waitpid(pid_, &exit_status_, 0);
      pid_ = -1;
    }
    return exit_status_;
  }
  std::string out() const { return read(out_); }
  std::string err() const { return read(err_); }

 private:
  static std::string read(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }
  std::filesystem::path out_, err_;
  pid_t pid_ = -1;
  int exit_status_ = 0;
};

}  // namespace skytopia::testing
