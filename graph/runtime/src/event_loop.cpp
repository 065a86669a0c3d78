// The event loop and the process's stop-signal pipe (see event_loop.hpp).
#include "fires/runtime/event_loop.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/eventfd.h>
#include <sys/timerfd.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstring>
#include <stdexcept>
#include <system_error>

#include "fires/runtime/clock.hpp"

namespace fires::runtime {

// ---- stop signals -------------------------------------------------------------------------

namespace {
int g_signal_pipe[2] = {-1, -1};
bool g_signal_seen = false;

void on_stop_signal(int) {
  const char b = 1;
  if (g_signal_pipe[1] >= 0) (void)!::write(g_signal_pipe[1], &b, 1);
}
}  // namespace

void StopSignals::install() {
  if (g_signal_pipe[0] >= 0) return;
  if (::pipe2(g_signal_pipe, O_NONBLOCK | O_CLOEXEC) != 0) {
    g_signal_pipe[0] = g_signal_pipe[1] = -1;
    throw std::system_error(errno, std::generic_category(), "the stop-signal pipe");
  }
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);
}

int StopSignals::fd() { return g_signal_pipe[0]; }

bool StopSignals::received() {
  char buf[16];
  while (g_signal_pipe[0] >= 0 && ::read(g_signal_pipe[0], buf, sizeof buf) > 0) g_signal_seen = true;
  return g_signal_seen;
}

// ---- event loop ---------------------------------------------------------------------------

EventLoop::EventLoop() {
  timer_fd_ = ::timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC);
  wake_fd_ = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (timer_fd_ < 0 || wake_fd_ < 0) {
    const std::string why = std::strerror(errno);
    if (timer_fd_ >= 0) ::close(timer_fd_);
    if (wake_fd_ >= 0) ::close(wake_fd_);
    throw std::runtime_error("timerfd/eventfd: " + why);
  }
}

EventLoop::~EventLoop() {
  ::close(timer_fd_);
  ::close(wake_fd_);
}

int EventLoop::every(double period_s, Callback cb) {
  const auto period = std::max<std::int64_t>(1000, s_to_ns(period_s));
  const int id = next_timer_id_++;
  timers_[id] = Timer{now_ns() + period, period, std::move(cb)};
  return id;
}

int EventLoop::after(double delay_s, Callback cb) {
  const int id = next_timer_id_++;
  timers_[id] = Timer{now_ns() + std::max<std::int64_t>(0, s_to_ns(delay_s)), 0, std::move(cb)};
  return id;
}

void EventLoop::cancel(int timer_id) { timers_.erase(timer_id); }

void EventLoop::add_watch(Watch w) {
  remove_watch(w.fd, w.socket);
  w.id = next_watch_id_++;
  watches_.push_back(std::move(w));
  items_dirty_ = true;
}

void EventLoop::remove_watch(int fd, void* socket) {
  watches_.erase(std::remove_if(watches_.begin(), watches_.end(),
                                [&](const Watch& w) { return w.fd == fd && w.socket == socket; }),
                 watches_.end());
  items_dirty_ = true;
}

void EventLoop::watch_fd(int fd, short events, ReadyCallback cb) {
  add_watch({0, fd, nullptr, events, std::make_shared<ReadyCallback>(std::move(cb))});
}
void EventLoop::unwatch_fd(int fd) { remove_watch(fd, nullptr); }
void EventLoop::watch_socket(zmq::socket_t& socket, ReadyCallback cb) {
  add_watch({0, -1, socket.handle(), ZMQ_POLLIN, std::make_shared<ReadyCallback>(std::move(cb))});
}
void EventLoop::unwatch_socket(zmq::socket_t& socket) { remove_watch(-1, socket.handle()); }

void EventLoop::on_wake(Callback cb) { wake_cb_ = std::move(cb); }

void EventLoop::wake() {
  const std::uint64_t one = 1;
  (void)!::write(wake_fd_, &one, sizeof one);
}

void EventLoop::on_stop_signal(Callback cb) { signal_cb_ = std::move(cb); }

void EventLoop::arm_timer_fd() {
  itimerspec its{};  // all zero: disarmed
  if (!timers_.empty()) {
    std::int64_t next = INT64_MAX;
    for (const auto& [id, t] : timers_) next = std::min(next, t.deadline);
    next = std::max<std::int64_t>(next, 1);
    its.it_value.tv_sec = next / 1'000'000'000;
    its.it_value.tv_nsec = next % 1'000'000'000;
  }
  ::timerfd_settime(timer_fd_, TFD_TIMER_ABSTIME, &its, nullptr);
}

void EventLoop::run_due_timers() {
  const auto now = now_ns();
  std::vector<int> due;
  for (const auto& [id, t] : timers_)
    if (t.deadline <= now) due.push_back(id);
  for (int id : due) {
    auto it = timers_.find(id);
    if (it == timers_.end()) continue;  // cancelled by an earlier callback
    auto cb = it->second.cb;            // the callback may cancel or add timers
    if (it->second.period > 0) {
      it->second.deadline += it->second.period;
      if (it->second.deadline < now - 10 * it->second.period) it->second.deadline = now + it->second.period;
    } else {
      timers_.erase(it);
    }
    cb();
  }
}

void EventLoop::run_once(double max_wait_s) {
  arm_timer_fd();
  enum Slot { kWake, kSignal, kTimer, kFirstWatch };
  const int signal_fd = signal_cb_ ? StopSignals::fd() : -1;
  if (items_dirty_ || signal_fd != items_signal_fd_) {
    items_.clear();
    item_ids_.clear();
    items_.push_back({nullptr, wake_fd_, ZMQ_POLLIN, 0});
    items_.push_back({nullptr, signal_fd, static_cast<short>(signal_fd >= 0 ? ZMQ_POLLIN : 0), 0});
    items_.push_back({nullptr, timer_fd_, ZMQ_POLLIN, 0});
    for (const auto& w : watches_) {
      items_.push_back({w.socket, w.socket ? 0 : w.fd, w.events, 0});
      item_ids_.push_back(w.id);
    }
    items_dirty_ = false;
    items_signal_fd_ = signal_fd;
  }
  // Callbacks may change the watches: items_ is rebuilt only at the start of the next round.
  auto& items = items_;
  const auto& ids = item_ids_;
  const long timeout_ms = max_wait_s < 0 ? -1 : static_cast<long>(max_wait_s * 1000);
  try {
    zmq::poll(items.data(), items.size(), std::chrono::milliseconds(timeout_ms));
  } catch (const zmq::error_t& e) {
    if (e.num() == EINTR) return;
    throw;
  }
  if (items[kWake].revents) {
    std::uint64_t v = 0;
    (void)!::read(wake_fd_, &v, sizeof v);
    if (wake_cb_) wake_cb_();
  }
  if (items[kSignal].revents && StopSignals::received() && signal_cb_) signal_cb_();
  if (items[kTimer].revents) {
    std::uint64_t expirations = 0;
    (void)!::read(timer_fd_, &expirations, sizeof expirations);
  }
  run_due_timers();
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const short revents = items[kFirstWatch + i].revents;
    if (!revents) continue;
    // Look the watch up again: an earlier callback may have removed or replaced it.
    auto it = std::find_if(watches_.begin(), watches_.end(), [&](const Watch& w) { return w.id == ids[i]; });
    if (it == watches_.end()) continue;
    const auto cb = it->cb;  // keeps the callback alive if it removes its own watch
    if (*cb) (*cb)(revents);
  }
}

void EventLoop::run() {
  stopped_ = false;
  while (!stopped_) run_once();
}

}  // namespace fires::runtime
