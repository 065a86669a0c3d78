// Supervision: restart with growing delays then give up; health-check kill of a hung node;
// the other nodes keep running; SIGINT stops all in < 2 s with no process left.
#include <doctest/doctest.h>
#include <signal.h>
#include <unistd.h>

#include <regex>

#include "fires/runtime/clock.hpp"
#include "fires/test/process.hpp"

using namespace fires;
using namespace fires::launch;
using namespace fires::runtime;

namespace {
void stop_and_check(test::Running& launch, int expected_code) {
  const auto pids = test::launcher_pids(launch.output());
  const auto t0 = now_ns();
  launch.signal(SIGINT);
  const int code = launch.wait_exit(10);
  const double took = ns_to_s(now_ns() - t0);
  CAPTURE(launch.output());
  CHECK(code == expected_code);
  CHECK(took < 2.0);
  for (const auto& [id, list] : pids)
    for (pid_t p : list) CHECK_MESSAGE(!test::pid_alive(p), id << " (pid " << p << ") survived");
}
}  // namespace

TEST_CASE("a failing node is restarted with exponential backoff, then given up") {
  const auto ns = test::unique_namespace("sup");
  test::Running launch(
      {test::bin("fires"), "launch", test::source("tests/integration/graphs/supervision.yaml"), "--namespace", ns});
  REQUIRE_MESSAGE(launch.wait_for_output("giving up on relay after 3 restart(s)", 30), launch.output());
  const std::string out = launch.output();
  CAPTURE(out);
  // Growing delays, capped by restart_delay_max.
  const auto p1 = out.find("relay exited with code 1; restarting in 0.20 s (restart 1 of 3 within 60.00 s)");
  const auto p2 = out.find("relay exited with code 1; restarting in 0.40 s (restart 2 of 3 within 60.00 s)");
  const auto p3 = out.find("relay exited with code 1; restarting in 0.50 s (restart 3 of 3 within 60.00 s)");
  REQUIRE(p1 != std::string::npos);
  REQUIRE(p2 != std::string::npos);
  REQUIRE(p3 != std::string::npos);
  CHECK(p1 < p2);
  CHECK(p2 < p3);
  const auto pids = test::launcher_pids(out);
  CHECK(pids.at("relay").size() == 4);
  // Downstream saw the restarts on the data path.
  CHECK(out.find("[sink] warning: input 'in': upstream relay/out restarted") != std::string::npos);
  // The others keep running after the give-up.
  ::usleep(500'000);
  CHECK(test::pid_alive(pids.at("counter").back()));
  CHECK(test::pid_alive(pids.at("sink").back()));
  CHECK(launch.running());
  for (pid_t p : pids.at("relay")) CHECK_FALSE(test::pid_alive(p));
  stop_and_check(launch, 1);  // a node failed for good: non-zero exit
}

TEST_CASE("a hung node is killed by the health check and restarted") {
  const auto ns = test::unique_namespace("hang");
  test::Running launch(
      {test::bin("fires"), "launch", test::source("tests/integration/graphs/hang.yaml"), "--namespace", ns});
  REQUIRE_MESSAGE(launch.wait_for_output("giving up on relay after 1 restart(s)", 30), launch.output());
  const std::string out = launch.output();
  CAPTURE(out);
  CHECK(out.find("fault injection: hanging after 40 messages") != std::string::npos);
  std::regex killed(R"(relay: no heartbeat for 1\.[0-9]+ s; killing it)");
  CHECK(std::distance(std::sregex_iterator(out.begin(), out.end(), killed), std::sregex_iterator()) == 2);
  CHECK(out.find("relay was killed by the health check (no heartbeat for 1.00 s); restarting in 0.10 s (restart 1 of 1 "
                 "within 60.00 s)") != std::string::npos);
  const auto pids = test::launcher_pids(out);
  CHECK(pids.at("relay").size() == 2);
  CHECK(test::pid_alive(pids.at("counter").back()));
  CHECK(test::pid_alive(pids.at("sink").back()));
  stop_and_check(launch, 1);
}

TEST_CASE("a critical node that fails for good stops the graph with exit code 1") {
  const auto ns = test::unique_namespace("crit");
  // The supervision graph with the relay made critical and no restarts allowed.
  test::TempDir tmp;
  std::string g = test::read_file(test::source("tests/integration/graphs/supervision.yaml"));
  g.replace(g.find("critical: false"), 15, "critical: true");
  g.replace(g.find("max_restarts: 3"), 15, "max_restarts: 0");
  test::write_file(tmp / "critical.yaml", g);
  test::Running crit({test::bin("fires"), "launch", tmp / "critical.yaml", "--namespace", ns});
  const int code = crit.wait_exit(30);
  CAPTURE(crit.output());
  CHECK(code == 1);
  CHECK(crit.output().find("relay is critical; stopping the graph") != std::string::npos);
  for (const auto& [id, list] : test::launcher_pids(crit.output()))
    for (pid_t p : list) CHECK(!test::pid_alive(p));
}

TEST_CASE("a node that exits with code 2 (bad parameter or usage) is not restarted") {
  const auto ns = test::unique_namespace("bad");
  // The supervision graph with the relay's fault reported as exit code 2: restarting cannot help.
  test::TempDir tmp;
  std::string g = test::read_file(test::source("tests/integration/graphs/supervision.yaml"));
  g.replace(g.find("fail_after: 40}"), 15, "fail_after: 40, fail_code: 2}");
  test::write_file(tmp / "bad-usage.yaml", g);
  test::Running launch({test::bin("fires"), "launch", tmp / "bad-usage.yaml", "--namespace", ns});
  REQUIRE_MESSAGE(launch.wait_for_output("relay exited with code 2", 30), launch.output());
  ::usleep(1'000'000);  // longer than restart_delay_max (0.5 s): a restart would have happened by now
  const std::string out = launch.output();
  CAPTURE(out);
  CHECK(out.find("relay exited with code 2 (bad parameter or usage: it would fail the same way again); not "
                 "restarting it") != std::string::npos);
  CHECK(out.find("restarting in") == std::string::npos);
  const auto pids = test::launcher_pids(out);
  CHECK(pids.at("relay").size() == 1);
  // Not critical: the rest keeps running.
  CHECK(test::pid_alive(pids.at("counter").back()));
  CHECK(test::pid_alive(pids.at("sink").back()));
  stop_and_check(launch, 1);
}
