// fires/launch/process.hpp — child processes for the launcher, `fires validate` and the
// integration tests: spawn with captured output, own process group, death with the parent.
#pragma once

#include <sys/types.h>

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace fires::launch {

struct SpawnOptions {
  /// argv[0] is the executable path (looked up in PATH when it has no '/').
  std::vector<std::string> argv;
  /// Added to (or replacing in) the inherited environment.
  std::map<std::string, std::string> env;
  /// Pipe the child's stdout / stderr back to us (else inherited).
  bool capture_stdout = true;
  bool capture_stderr = true;
  /// The child's stderr goes into the stdout pipe.
  bool merge_stderr = false;
  /// Put the child in its own process group (signals then reach its children too).
  bool new_process_group = true;
  /// SIGTERM the child when this process dies (PR_SET_PDEATHSIG).
  bool die_with_parent = true;
};

/// Exit code of a wait status: the code for a normal exit, 128 + signal for a kill.
int exit_code_of(int wait_status);
/// "exited with code 1" / "killed by SIGKILL".
std::string describe_status(int wait_status);

class Subprocess {
 public:
  Subprocess() = default;
  /// Starts the child. Throws std::system_error when fork/pipe fail; an exec failure shows as
  /// exit code 127 with the reason on the child's stderr.
  explicit Subprocess(const SpawnOptions& opts);
  Subprocess(Subprocess&& o) noexcept;
  Subprocess& operator=(Subprocess&& o) noexcept;
  Subprocess(const Subprocess&) = delete;
  Subprocess& operator=(const Subprocess&) = delete;
  /// Kills a still-running child (SIGKILL to its group) and reaps it.
  ~Subprocess();

  pid_t pid() const { return pid_; }
  int stdout_fd() const { return out_fd_; }
  int stderr_fd() const { return err_fd_; }
  /// Closes our end of a pipe (after EOF).
  void close_stdout();
  void close_stderr();

  /// Non-blocking reap; true while the child runs. After it returns false, status() is valid.
  bool running();
  /// Waits up to timeout_s; returns the wait status, or nullopt on timeout.
  std::optional<int> wait_for(double timeout_s);
  int status() const { return status_; }
  /// Sends a signal to the child (its whole group when it has one).
  void signal(int sig) const;

 private:
  pid_t pid_ = -1;
  bool group_ = false;
  bool reaped_ = true;
  int status_ = 0;
  int out_fd_ = -1;
  int err_fd_ = -1;
};

struct RunResult {
  int status = 0;
  bool timed_out = false;
  std::string out;
  std::string err;
  int exit_code() const { return exit_code_of(status); }
};

/// Runs a command to completion (killing it after timeout_s), capturing stdout and stderr.
RunResult run_capture(const std::vector<std::string>& argv, double timeout_s,
                      const std::map<std::string, std::string>& env = {});

/// Reads what is available from a non-blocking fd into `buf`; false at EOF or error.
bool read_available(int fd, std::string& buf);

}  // namespace fires::launch
