// fires/test/process.hpp — for tests that start real processes: a running child whose output is
// collected, process liveness, the launcher's "started NODE (pid N)" lines; and the launch
// library's process helpers (launch::run_capture, launch::Subprocess) these tests use.
#pragma once

#include <sys/types.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "fires/launch/process.hpp"
#include "fires/test/support.hpp"

namespace fires::test {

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

/// What a finished tool run left: its exit code (-1 on timeout) and stdout+stderr, merged.
struct ToolRun {
  int code = -1;
  std::string output;
};

/// Runs build/bin/`tool` with `args` and waits up to `timeout_s` for it to exit (then kills it).
ToolRun run_tool(const std::string& tool, std::vector<std::string> args, double timeout_s = 120);

/// True while the process exists and is not a zombie.
bool pid_alive(pid_t pid);

/// PIDs printed by the launcher as "started NODE (pid N)", by node id (latest per node).
std::map<std::string, std::vector<pid_t>> launcher_pids(const std::string& output);

}  // namespace fires::test
