// fires/runtime/event_loop.hpp — one thread's event loop: timers on the monotonic clock, watched
// file descriptors and ZeroMQ sockets, a wake-up other threads can trigger, and SIGINT/SIGTERM as
// an event. The node runtime, the launcher and the stream tools (`fires tap`, `record`, ...) run on
// it, so every process of the system handles signals, timers and sockets the same way.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <vector>

#include <zmq.hpp>

namespace fires::runtime {

/// SIGINT and SIGTERM turned into an event: the handler only writes a byte to a pipe (the one
/// self-pipe of the process), which event loops watch (EventLoop::on_stop_signal). SIGPIPE is
/// ignored, so a peer that went away shows as a write error instead of killing the process.
class StopSignals {
 public:
  /// Installs the handlers; later calls do nothing. Throws std::system_error when the pipe cannot
  /// be created.
  static void install();
  static bool installed() { return fd() >= 0; }
  /// Read end of the pipe; -1 before install().
  static int fd();
  /// Drains the pipe; true once SIGINT or SIGTERM has arrived (and from then on).
  static bool received();
};

/// Timers, watched fds/sockets, a wake-up and the stop signals, dispatched on the thread that
/// calls run_once(). Level-triggered: a watch whose fd stays readable is called every round.
class EventLoop {
 public:
  using Callback = std::function<void()>;
  using ReadyCallback = std::function<void(short revents)>;

  /// Throws std::runtime_error when the timerfd or eventfd cannot be created.
  EventLoop();
  ~EventLoop();
  EventLoop(const EventLoop&) = delete;
  EventLoop& operator=(const EventLoop&) = delete;

  /// Periodic timer on absolute deadlines (no drift; after a stall of more than ten periods it
  /// skips ahead instead of firing a burst). Periods below 1 µs are raised to 1 µs. Returns its id.
  int every(double period_s, Callback cb);
  /// One-shot timer (negative delays fire at once). Returns its id.
  int after(double delay_s, Callback cb);
  void cancel(int timer_id);

  /// Calls cb(revents) when fd is ready for `events` (POLLIN/POLLOUT); an empty cb only wakes the
  /// loop. Replaces an earlier watch of the same fd (the new one goes last in the dispatch order).
  void watch_fd(int fd, short events, ReadyCallback cb);
  void unwatch_fd(int fd);
  /// Calls cb(revents) when the socket has a message to read. The socket must outlive the watch.
  void watch_socket(zmq::socket_t& socket, ReadyCallback cb);
  void unwatch_socket(zmq::socket_t& socket);

  /// Called on the loop's thread after wake().
  void on_wake(Callback cb);
  /// Makes the next (or current) run_once() return and call the on_wake callback. Thread-safe and
  /// async-signal-safe.
  void wake();
  /// Called on the loop's thread when SIGINT/SIGTERM arrive; needs StopSignals::install() (before
  /// or after this call) to see them.
  void on_stop_signal(Callback cb);

  /// Waits until something is ready, the next timer is due or max_wait_s passed (< 0: no limit),
  /// then dispatches, in this order: the wake-up, the stop signal, due timers (in id order), then
  /// ready watches in the order they were first added. A callback may add, cancel or remove
  /// timers and watches; a watch removed during the round is not called.
  void run_once(double max_wait_s = -1);
  /// run_once() until stop().
  void run();
  /// Ends run() after the current round.
  void stop() { stopped_ = true; }
  bool stopped() const { return stopped_; }

 private:
  struct Timer {
    std::int64_t deadline = 0;
    std::int64_t period = 0;  // 0 = one-shot
    Callback cb;
  };
  struct Watch {
    std::uint64_t id = 0;
    int fd = -1;
    void* socket = nullptr;
    short events = 0;
    std::shared_ptr<ReadyCallback> cb;
  };
  void add_watch(Watch w);
  void remove_watch(int fd, void* socket);
  void arm_timer_fd();
  void run_due_timers();

  int timer_fd_ = -1;
  int wake_fd_ = -1;
  std::map<int, Timer> timers_;
  int next_timer_id_ = 1;
  std::vector<Watch> watches_;
  std::uint64_t next_watch_id_ = 1;
  // Poll items: wake, signal, timer, then one per watch (rebuilt when the watches change).
  std::vector<zmq::pollitem_t> items_;
  std::vector<std::uint64_t> item_ids_;
  bool items_dirty_ = true;
  int items_signal_fd_ = -1;
  Callback wake_cb_, signal_cb_;
  bool stopped_ = false;
};

}  // namespace fires::runtime
