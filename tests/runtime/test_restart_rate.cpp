// The launcher's restart limit is a rate (max_restarts within restart_window, docs/runtime.md):
// a node whose faults are spread out is restarted as often as it fails, one that crash-loops
// within the window is still given up.
#include <doctest/doctest.h>
#include <signal.h>

#include <regex>

#include "fires/runtime/clock.hpp"
#include "fires/test/process.hpp"

using namespace fires;

namespace {
std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}
}  // namespace

TEST_CASE("faults spread wider than the window are restarted without limit; a crash loop is given up") {
  SUBCASE("spread out: six faults, one restart allowed per 0.4 s, never given up") {
    const auto ns = test::unique_namespace("rate");
    test::Running launch(
        {test::bin("fires"), "launch", test::source("tests/runtime/graphs/restart-rate.yaml"), "--namespace", ns});
    REQUIRE_MESSAGE(launch.wait_for_output("started relay (pid", 20), launch.output());
    bool six = false;
    for (int i = 0; i < 300 && !six && launch.running(); ++i) {
      six =
          count(launch.output(), "relay exited with code 1; restarting in 0.30 s (restart 1 of 1 within 0.40 s)") >= 6;
      if (!six) ::usleep(100'000);
    }
    const std::string out = launch.output();
    CAPTURE(out);
    CHECK(six);
    CHECK(out.find("giving up") == std::string::npos);
    CHECK(out.find("(restart 2 of") == std::string::npos);
    const auto pids = test::launcher_pids(out);
    CHECK(pids.at("relay").size() >= 6);
    launch.signal(SIGINT);
    CHECK(launch.wait_exit(10) == 0);  // nothing failed for good
    for (const auto& [id, list] : pids)
      for (pid_t p : list) CHECK_MESSAGE(!test::pid_alive(p), id << " (pid " << p << ") survived");
  }
  SUBCASE("a crash loop: the second fault within 30 s is one too many") {
    test::TempDir tmp;
    std::string g = test::read_file(test::source("tests/runtime/graphs/restart-rate.yaml"));
    g.replace(g.find("restart_window: 0.4"), 19, "restart_window: 30");
    test::write_file(tmp / "g.yaml", g);
    const auto ns = test::unique_namespace("loop");
    test::Running launch({test::bin("fires"), "launch", tmp / "g.yaml", "--namespace", ns});
    REQUIRE_MESSAGE(launch.wait_for_output("giving up on relay after 1 restart(s) within 30.00 s", 30),
                    launch.output());
    const std::string out = launch.output();
    CAPTURE(out);
    CHECK(count(out, "relay exited with code 1; restarting") == 1);
    CHECK(test::launcher_pids(out).at("relay").size() == 2);
    launch.signal(SIGINT);
    CHECK(launch.wait_exit(10) == 1);  // a node failed for good
  }
}
