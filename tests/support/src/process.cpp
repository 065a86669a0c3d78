// Child processes for tests (see fires/test/process.hpp).
#include "fires/test/process.hpp"

#include <signal.h>
#include <unistd.h>

#include <fstream>
#include <regex>
#include <sstream>

#include "fires/runtime/clock.hpp"

namespace fires::test {

Running::Running(std::vector<std::string> argv, std::map<std::string, std::string> env) {
  launch::SpawnOptions o;
  o.argv = std::move(argv);
  o.env = std::move(env);
  o.merge_stderr = true;
  proc_ = std::make_unique<launch::Subprocess>(o);
}

Running::~Running() {
  if (proc_ && proc_->running()) {
    proc_->signal(SIGKILL);
    proc_->wait_for(5);
  }
}

void Running::pump() {
  if (proc_->stdout_fd() >= 0 && !launch::read_available(proc_->stdout_fd(), out_)) proc_->close_stdout();
}

bool Running::wait_for_output(const std::string& text, double timeout_s) {
  const auto deadline = runtime::now_ns() + runtime::s_to_ns(timeout_s);
  while (runtime::now_ns() < deadline) {
    pump();
    if (out_.find(text) != std::string::npos) return true;
    if (!proc_->running()) {
      pump();
      return out_.find(text) != std::string::npos;
    }
    ::usleep(5000);
  }
  return false;
}

int Running::wait_exit(double timeout_s) {
  const auto deadline = runtime::now_ns() + runtime::s_to_ns(timeout_s);
  while (proc_->running()) {
    pump();
    if (runtime::now_ns() > deadline) return -1;
    ::usleep(5000);
  }
  pump();
  return launch::exit_code_of(proc_->status());
}

ToolRun run_tool(const std::string& tool, std::vector<std::string> args, double timeout_s) {
  args.insert(args.begin(), bin(tool));
  Running running(args);
  const int code = running.wait_exit(timeout_s);
  return {code, running.output()};
}

bool pid_alive(pid_t pid) {
  if (::kill(pid, 0) != 0) return false;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string s;
  std::getline(stat, s);
  const auto close = s.rfind(')');
  return close == std::string::npos || close + 2 >= s.size() || s[close + 2] != 'Z';
}

std::map<std::string, std::vector<pid_t>> launcher_pids(const std::string& output) {
  std::map<std::string, std::vector<pid_t>> out;
  static const std::regex re(R"(started ([A-Za-z0-9_-]+) \(pid ([0-9]+)\))");
  for (std::sregex_iterator it(output.begin(), output.end(), re), end; it != end; ++it)
    out[(*it)[1]].push_back(static_cast<pid_t>(std::stol((*it)[2])));
  return out;
}

}  // namespace fires::test
