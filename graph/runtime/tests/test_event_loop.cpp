// The event loop on real fds, sockets, threads and signals: timer order and deadlines, watches
// changed from callbacks, the cross-thread wake-up and SIGTERM as an event.
#include <doctest/doctest.h>
#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <thread>
#include <vector>

#include "fires/runtime/clock.hpp"
#include "fires/runtime/event_loop.hpp"
#include "fires/runtime/wire.hpp"

using namespace fires::runtime;

namespace {
struct Pipe {
  int fd[2] = {-1, -1};
  Pipe() { REQUIRE(::pipe(fd) == 0); }
  ~Pipe() {
    ::close(fd[0]);
    ::close(fd[1]);
  }
  void put() { REQUIRE(::write(fd[1], "x", 1) == 1); }
  void take() {
    char c;
    REQUIRE(::read(fd[0], &c, 1) == 1);
  }
};
}  // namespace

TEST_CASE("timers: periodic on absolute deadlines, one-shot once, cancelled never, due ones in id order") {
  EventLoop loop;
  std::vector<std::int64_t> ticks;
  std::vector<std::string> order;
  const auto t0 = now_ns();
  const int periodic = loop.every(0.01, [&] { ticks.push_back(now_ns()); });
  int once = 0;
  loop.after(0.025, [&] { ++once; });
  const int never = loop.after(0.02, [&] { FAIL("a cancelled timer ran"); });
  loop.cancel(never);
  // Two timers due at the same time run in the order they were made.
  loop.after(0.03, [&] { order.push_back("first"); });
  loop.after(0.03, [&] { order.push_back("second"); });
  // Until the tenth tick (not for a fixed time: a stall of the loaded machine longer than ten
  // periods moves the periodic deadline on, so a time window would hold fewer ticks).
  while (ticks.size() < 10 && now_ns() - t0 < 10'000'000'000) loop.run_once(0.2);
  loop.cancel(periodic);
  REQUIRE(ticks.size() == 10);
  CHECK(once == 1);  // due at 25 ms, before the tenth tick's 100 ms
  CHECK(order == std::vector<std::string>{"first", "second"});
  // No drift: the k-th tick is never early, and the last one is near its deadline: lateness does
  // not accumulate (late ticks run back to back). Idle: within a few ms; 1 s allows a stall.
  for (std::size_t k = 0; k < ticks.size(); ++k) CHECK(ticks[k] - t0 >= static_cast<std::int64_t>(k + 1) * 10'000'000);
  CHECK(ticks.back() - t0 < 100'000'000 + 1'000'000'000);
}

TEST_CASE("run_once waits at most max_wait_s when nothing happens, and until the next timer") {
  EventLoop loop;
  auto t = now_ns();
  loop.run_once(0.03);
  CHECK(ns_to_s(now_ns() - t) >= 0.025);
  bool fired = false;
  loop.after(0.02, [&] { fired = true; });
  t = now_ns();
  loop.run_once();  // no limit: returns when the timer is due
  CHECK(fired);
  CHECK(ns_to_s(now_ns() - t) >= 0.015);
}

TEST_CASE("watches: ready fds are called in order; one removed or replaced by an earlier callback is not") {
  EventLoop loop;
  Pipe a, b, c;
  std::vector<std::string> calls;
  loop.watch_fd(a.fd[0], POLLIN, [&](short revents) {
    CHECK((revents & POLLIN) != 0);
    calls.push_back("a");
    a.take();
    loop.unwatch_fd(b.fd[0]);                                                  // b is ready too: not called now
    loop.watch_fd(c.fd[0], POLLIN, [&](short) { calls.push_back("c-new"); });  // replaces c's watch
  });
  loop.watch_fd(b.fd[0], POLLIN, [&](short) { calls.push_back("b"); });
  loop.watch_fd(c.fd[0], POLLIN, [&](short) { calls.push_back("c-old"); });
  a.put();
  b.put();
  c.put();
  loop.run_once(1.0);
  CHECK(calls == std::vector<std::string>{"a"});
  calls.clear();
  loop.run_once(1.0);  // level-triggered: c is still readable, now with its new callback
  CHECK(calls == std::vector<std::string>{"c-new"});
}

TEST_CASE("a watch may remove itself; an empty callback only wakes the loop") {
  EventLoop loop;
  Pipe p, q;
  int n = 0;
  loop.watch_fd(p.fd[0], POLLIN, [&](short) {
    ++n;
    loop.unwatch_fd(p.fd[0]);
  });
  loop.watch_fd(q.fd[0], POLLIN, {});
  p.put();
  loop.run_once(1.0);
  loop.run_once(0.01);
  CHECK(n == 1);
  q.put();
  const auto t = now_ns();
  loop.run_once(5.0);
  CHECK(ns_to_s(now_ns() - t) < 1.0);
}

TEST_CASE("ZeroMQ sockets are watched for messages") {
  EventLoop loop;
  zmq::socket_t rx(context(), zmq::socket_type::pair), tx(context(), zmq::socket_type::pair);
  rx.bind("inproc://event-loop-test");
  tx.connect("inproc://event-loop-test");
  std::string got;
  loop.watch_socket(rx, [&](short) {
    zmq::message_t m;
    while (rx.recv(m, zmq::recv_flags::dontwait)) got += m.to_string();
  });
  tx.send(zmq::str_buffer("hello"), zmq::send_flags::none);
  for (int i = 0; i < 50 && got.empty(); ++i) loop.run_once(0.1);
  CHECK(got == "hello");
  loop.unwatch_socket(rx);
  tx.send(zmq::str_buffer("again"), zmq::send_flags::none);
  loop.run_once(0.05);
  CHECK(got == "hello");
}

TEST_CASE("wake() from another thread runs the wake callback on the loop's thread; stop() ends run()") {
  EventLoop loop;
  const auto loop_thread = std::this_thread::get_id();
  bool woke_here = false;
  loop.on_wake([&] {
    woke_here = std::this_thread::get_id() == loop_thread;
    loop.stop();
  });
  std::thread other([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    loop.wake();
  });
  const auto t = now_ns();
  loop.run();
  other.join();
  CHECK(woke_here);
  CHECK(loop.stopped());
  CHECK(ns_to_s(now_ns() - t) < 5.0);
}

TEST_CASE("SIGTERM arrives as an event on every loop watching the stop signals") {
  StopSignals::install();
  StopSignals::install();  // idempotent
  REQUIRE(StopSignals::installed());
  EventLoop loop;
  int seen = 0;
  loop.on_stop_signal([&] { ++seen; });
  loop.run_once(0.01);
  CHECK(seen == 0);
  REQUIRE(::raise(SIGTERM) == 0);  // the handler only writes to the pipe: the test process lives on
  loop.run_once(1.0);
  CHECK(seen == 1);
  CHECK(StopSignals::received());  // and stays received
  CHECK(StopSignals::received());
}
