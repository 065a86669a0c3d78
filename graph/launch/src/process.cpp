#include "fires/launch/process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>

#include "fires/runtime/clock.hpp"

extern char** environ;

namespace fires::launch {

int exit_code_of(int st) {
  if (WIFEXITED(st)) return WEXITSTATUS(st);
  if (WIFSIGNALED(st)) return 128 + WTERMSIG(st);
  return 255;
}

std::string describe_status(int st) {
  if (WIFEXITED(st)) return "exited with code " + std::to_string(WEXITSTATUS(st));
  if (WIFSIGNALED(st)) {
    const char* name = sigabbrev_np(WTERMSIG(st));
    return std::string("killed by SIG") + (name ? name : std::to_string(WTERMSIG(st)).c_str());
  }
  return "ended with status " + std::to_string(st);
}

namespace {
void set_nonblocking_cloexec(int fd) {
  fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
  fcntl(fd, F_SETFD, FD_CLOEXEC);
}
}  // namespace

Subprocess::Subprocess(const SpawnOptions& o) {
  if (o.argv.empty()) throw std::invalid_argument("Subprocess: empty argv");
  int out[2] = {-1, -1}, err[2] = {-1, -1};
  if (o.capture_stdout && pipe(out) != 0) throw std::system_error(errno, std::generic_category(), "pipe");
  if (o.capture_stderr && !o.merge_stderr && pipe(err) != 0)
    throw std::system_error(errno, std::generic_category(), "pipe");

  // Everything the child needs is prepared before fork: only async-signal-safe calls after it.
  std::vector<std::string> env_strings;
  for (char** e = environ; *e; ++e) {
    std::string s(*e);
    const auto eq = s.find('=');
    if (eq != std::string::npos && o.env.count(s.substr(0, eq))) continue;
    env_strings.push_back(std::move(s));
  }
  for (const auto& [k, v] : o.env) env_strings.push_back(k + "=" + v);
  std::vector<char*> envp, argv;
  for (auto& s : env_strings) envp.push_back(s.data());
  envp.push_back(nullptr);
  std::vector<std::string> args = o.argv;
  for (auto& s : args) argv.push_back(s.data());
  argv.push_back(nullptr);
  const pid_t parent = getpid();
  const bool merge = o.merge_stderr;

  const pid_t pid = fork();
  if (pid < 0) throw std::system_error(errno, std::generic_category(), "fork");
  if (pid == 0) {
    if (o.new_process_group) setpgid(0, 0);
    if (o.die_with_parent) {
      prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (getppid() != parent) _exit(1);
    }
    // Reset signal dispositions the parent may have changed.
    ::signal(SIGPIPE, SIG_DFL);
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    int devnull = open("/dev/null", O_RDONLY);
    if (devnull >= 0) dup2(devnull, 0);
    if (out[1] >= 0) dup2(out[1], 1);
    if (merge && out[1] >= 0)
      dup2(out[1], 2);
    else if (err[1] >= 0)
      dup2(err[1], 2);
    // Close every other descriptor (sockets of the parent's ZeroMQ context among them).
    for (int fd = 3; fd < 1024; ++fd) close(fd);
    if (std::strchr(argv[0], '/'))
      execve(argv[0], argv.data(), envp.data());
    else {
      environ = envp.data();
      execvp(argv[0], argv.data());
    }
    const char* msg = "cannot execute ";
    (void)!write(2, msg, std::strlen(msg));
    (void)!write(2, argv[0], std::strlen(argv[0]));
    const char* why = std::strerror(errno);
    (void)!write(2, ": ", 2);
    (void)!write(2, why, std::strlen(why));
    (void)!write(2, "\n", 1);
    _exit(127);
  }
  pid_ = pid;
  group_ = o.new_process_group;
  reaped_ = false;
  if (group_) setpgid(pid, pid);  // also from the parent side, so signal() works at once
  if (out[1] >= 0) close(out[1]);
  if (err[1] >= 0) close(err[1]);
  out_fd_ = out[0];
  err_fd_ = err[0];
  if (out_fd_ >= 0) set_nonblocking_cloexec(out_fd_);
  if (err_fd_ >= 0) set_nonblocking_cloexec(err_fd_);
}

Subprocess::Subprocess(Subprocess&& o) noexcept { *this = std::move(o); }

Subprocess& Subprocess::operator=(Subprocess&& o) noexcept {
  if (this != &o) {
    this->~Subprocess();
    pid_ = o.pid_;
    group_ = o.group_;
    reaped_ = o.reaped_;
    status_ = o.status_;
    out_fd_ = o.out_fd_;
    err_fd_ = o.err_fd_;
    o.pid_ = -1;
    o.reaped_ = true;
    o.out_fd_ = o.err_fd_ = -1;
  }
  return *this;
}

Subprocess::~Subprocess() {
  if (pid_ > 0 && !reaped_) {
    signal(SIGKILL);
    int st = 0;
    while (waitpid(pid_, &st, 0) < 0 && errno == EINTR) {
    }
    reaped_ = true;
  }
  close_stdout();
  close_stderr();
  pid_ = -1;
}

void Subprocess::close_stdout() {
  if (out_fd_ >= 0) close(out_fd_);
  out_fd_ = -1;
}
void Subprocess::close_stderr() {
  if (err_fd_ >= 0) close(err_fd_);
  err_fd_ = -1;
}

bool Subprocess::running() {
  if (reaped_) return false;
  int st = 0;
  const pid_t r = waitpid(pid_, &st, WNOHANG);
  if (r == pid_) {
    reaped_ = true;
    status_ = st;
    return false;
  }
  return true;
}

std::optional<int> Subprocess::wait_for(double timeout_s) {
  const auto deadline = runtime::now_ns() + runtime::s_to_ns(timeout_s);
  while (running()) {
    if (runtime::now_ns() >= deadline) return std::nullopt;
    usleep(2000);
  }
  return status_;
}

void Subprocess::signal(int sig) const {
  if (pid_ <= 0 || reaped_) return;
  if (group_ && ::kill(-pid_, sig) == 0) return;
  ::kill(pid_, sig);
}

bool read_available(int fd, std::string& buf) {
  char chunk[65536];
  for (;;) {
    const ssize_t n = read(fd, chunk, sizeof chunk);
    if (n > 0) {
      buf.append(chunk, static_cast<std::size_t>(n));
      continue;
    }
    if (n == 0) return false;
    if (errno == EINTR) continue;
    return errno == EAGAIN || errno == EWOULDBLOCK;
  }
}

RunResult run_capture(const std::vector<std::string>& argv, double timeout_s,
                      const std::map<std::string, std::string>& env) {
  SpawnOptions o;
  o.argv = argv;
  o.env = env;
  Subprocess p(o);
  RunResult r;
  const auto deadline = runtime::now_ns() + runtime::s_to_ns(timeout_s);
  bool out_open = true, err_open = true;
  while (out_open || err_open) {
    const auto left_ms = (deadline - runtime::now_ns()) / 1'000'000;
    if (left_ms <= 0) {
      r.timed_out = true;
      break;
    }
    pollfd fds[2] = {{p.stdout_fd(), POLLIN, 0}, {p.stderr_fd(), POLLIN, 0}};
    if (!out_open) fds[0].fd = -1;
    if (!err_open) fds[1].fd = -1;
    ::poll(fds, 2, static_cast<int>(std::min<std::int64_t>(left_ms, 100)));
    if (out_open && fds[0].revents) out_open = read_available(p.stdout_fd(), r.out);
    if (err_open && fds[1].revents) err_open = read_available(p.stderr_fd(), r.err);
  }
  if (r.timed_out) {
    p.signal(SIGKILL);
    r.status = p.wait_for(5).value_or(SIGKILL);
    return r;
  }
  auto st = p.wait_for(std::max(0.0, runtime::ns_to_s(deadline - runtime::now_ns())));
  if (!st) {
    r.timed_out = true;
    p.signal(SIGKILL);
    st = p.wait_for(5);
  }
  r.status = st.value_or(SIGKILL);
  return r;
}

}  // namespace fires::launch
