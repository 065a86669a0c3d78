// Helpers for tests that start real processes: locating binaries and data, temp dirs, a
// running process whose output is collected, process liveness.
#pragma once

#include <sys/types.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "fires/launch/process.hpp"

namespace fires::test {

/// build/bin/NAME (from FIRES_BIN_DIR, set by CTest).
std::string bin(const std::string& name);
/// Path inside the source tree.
std::string source(const std::string& rel);
/// ../shared directory with the real meshes, or "" when absent.
std::string shared_dir();

/// A fresh directory removed at scope exit.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::string& path() const { return path_; }
  std::string operator/(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

/// Gives this test process its own FIRES_RUN_DIR (so parallel tests never share endpoints)
/// and returns a namespace name unique within it.
std::string unique_namespace(const std::string& stem = "t");

std::string read_file(const std::string& path);
void write_file(const std::string& path, const std::string& text);

/// A child process whose stdout+stderr are collected as it runs.
class Running {
 public:
  explicit Running(std::vector<std::string> argv, std::map<std::string, std::string> env = {});
  ~Running();
  /// Reads what the child printed so far (non-blocking).
  void pump();
  /// Waits until the output contains `text`; false on timeout or exit first.
  bool wait_for_output(const std::string& text, double timeout_s);
  /// Waits for the exit; returns the exit code or -1 on timeout.
  int wait_exit(double timeout_s);
  void signal(int sig) { proc_->signal(sig); }
  pid_t pid() const { return proc_->pid(); }
  bool running() { return proc_->running(); }
  const std::string& output() {
    pump();
    return out_;
  }

 private:
  std::unique_ptr<launch::Subprocess> proc_;
  std::string out_;
  bool exited_ = false;
  int code_ = -1;
};

/// True while the process exists and is not a zombie.
bool pid_alive(pid_t pid);

/// PIDs printed by the launcher as "started NODE (pid N)", by node id (latest per node).
std::map<std::string, std::vector<pid_t>> launcher_pids(const std::string& output);

}  // namespace fires::test
