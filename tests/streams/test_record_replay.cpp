// fires launch --record / fires info / fires replay with real processes:
//  - 10 s of the demo chain at 500 Hz plus a 300 KB/message stream at 100 Hz are recorded with
//    nothing lost (stored == what the publishers say they published); a replay standing in for
//    both sources feeds fresh sinks the same payloads in the same order, with the same timing;
//  - a replay in place of a source makes the downstream node's outputs byte-identical to the
//    live run's; standalone `fires replay` publishes under the recorded node ids.
#include <doctest/doctest.h>

#include <signal.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>

#include "fires/runtime/clock.hpp"
#include "stream_test_util.hpp"
#include "fires/test/process.hpp"

using namespace fires;
using namespace fires::launch;
using namespace fires::runtime;
using nlohmann::json;

TEST_CASE(
    "record 10 s at 500 Hz + 300 KB at 100 Hz with zero drops; replay feeds fresh sinks identical payloads and "
    "timing") {
  test::TempDir tmp;
  const std::string graph = test::source("tests/streams/graphs/record-demo.yaml");
  const std::string live = tmp / "live.db", replayed = tmp / "replayed.db";

  // 1. The live run, recorded from its first message.
  {
    test::Running launch({test::bin("fires"), "launch", graph, "--namespace", test::unique_namespace("rec"), "--record",
                          live, "--json"});
    const int code = launch.wait_exit(60);
    CAPTURE(launch.output());
    REQUIRE(code == 0);
  }
  auto r = run_capture({test::bin("fires"), "info", live, "--json"}, 30);
  CAPTURE(r.err);
  REQUIRE(r.exit_code() == 0);
  const auto info = test::last_json_line(r.out);
  CHECK(info["closed_cleanly"] == true);
  CHECK(info["duration_s"].get<double>() > 9.9);
  auto topics = test::info_topics(info);
  for (const auto& [topic, n] :
       std::vector<std::pair<std::string, int>>{{"counter/out", 5000}, {"relay/out", 5000}, {"frames/out", 1000}}) {
    CAPTURE(topic);
    const auto& t = topics[topic];
    CHECK(t["messages"] == n);
    CHECK(t["published"] == n);  // the publisher's own count, from its end of stream
    CHECK(t["lost"] == 0);
    CHECK(t["overflow"] == 0);
    CHECK(t["rejected"] == 0);
    CHECK(t["gaps"] == 0);
    CHECK(t["first_seq"] == 0);
  }
  CHECK(topics["frames/out"]["mean_bytes"].get<double>() > 307200);
  // The rates are the sources' own timers as the recording saw them. A timer is never early (its
  // deadlines are absolute; a late first message followed by catch-up shortens the span by at most
  // ten periods, 1 % of 1000 at 100 Hz), so a rate 2 % above nominal is an error of the recording.
  // Below nominal it is the machine: a stall of more than ten periods (20 ms at 500 Hz) moves the
  // timer on, and 463 Hz was seen at load 11. Completeness is judged by the counts and sequence
  // numbers above; the lower bound only catches a source that ran at a wrong rate (half or less).
  for (const auto& [topic, hz] :
       std::vector<std::pair<std::string, double>>{{"counter/out", 500}, {"frames/out", 100}}) {
    CAPTURE(topic);
    const double rate = topics[topic]["rate_hz"].get<double>();
    CHECK(rate <= hz * 1.02);
    CHECK(rate > hz * 0.5);
  }

  // 2. The recording in place of both sources; fresh sinks check completeness, a fresh recorder
  //    keeps what they were sent. The live metronome node runs beside them: its own timing error
  //    is the scheduling noise this machine adds to any node meanwhile.
  {
    test::Running launch({test::bin("fires"),
                          "launch",
                          graph,
                          "--namespace",
                          test::unique_namespace("rep"),
                          "--replace",
                          "counter=replay:" + live,
                          "--replace",
                          "frames=replay:" + live,
                          "--set",
                          "sink.report=" + (tmp / "sink.json"),
                          "--set",
                          "framesink.report=" + (tmp / "framesink.json"),
                          "--record",
                          replayed,
                          "--record-topic",
                          "counter/out",
                          "--record-topic",
                          "frames/out",
                          "--record-topic",
                          "metronome/out"});
    const int code = launch.wait_exit(60);
    CAPTURE(launch.output());
    REQUIRE(code == 0);
  }
  double machine_p95 = 0;
  {
    const auto m = test::read_stream(replayed, "metronome/out");
    REQUIRE(m.size() == 5000);
    std::vector<double> e;
    for (std::size_t i = 1; i < m.size(); ++i)
      e.push_back(std::abs(ns_to_s(m.publish_ns[i] - m.publish_ns[i - 1]) - 1.0 / 500));
    std::sort(e.begin(), e.end());
    machine_p95 = e[e.size() * 95 / 100];
    e.clear();
    for (std::size_t i = 1; i < m.size(); ++i)
      e.push_back(std::abs(ns_to_s(m.receive_ns[i] - m.receive_ns[i - 1]) - 1.0 / 500));
    std::sort(e.begin(), e.end());
    MESSAGE("the same live node's messages at the recorder: inter-arrival error p95 " << e[e.size() * 95 / 100] * 1e3
                                                                                      << " ms");
  }
  MESSAGE("scheduling noise during the replay: a live 500 Hz node's period error p95 " << machine_p95 * 1e3 << " ms");
  for (const auto& [report, n] :
       std::vector<std::pair<std::string, int>>{{"sink.json", 5000}, {"framesink.json", 1000}}) {
    const auto j = json::parse(test::read_file(tmp / report));
    CAPTURE(j.dump());
    CHECK(j["ok"] == true);
    CHECK(j["first_source_value"] == 0);
    CHECK(j["values"]["received"] == n);
  }
  std::map<std::string, std::int64_t> first_source_live, first_source_replay;
  for (const auto& [topic, node] :
       std::vector<std::pair<std::string, std::string>>{{"counter/out", "counter"}, {"frames/out", "frames"}}) {
    CAPTURE(topic);
    const auto a = test::read_stream(live, topic), b = test::read_stream(replayed, topic);
    REQUIRE(a.size() == b.size());
    CHECK(a.hashes == b.hashes);  // same payloads, same order
    CHECK(std::all_of(b.origins.begin(), b.origins.end(), [&](const std::string& o) { return o == node; }));
    // Inter-arrival times at the fresh sink against the original inter-message times (the
    // recorded publish times, which the replay reproduces).
    double worst = 0;
    const double p95 = test::interarrival_error(a.publish_ns, b.receive_ns, 0.95, &worst);
    const double p50 = test::interarrival_error(a.publish_ns, b.receive_ns, 0.50);
    const double p95_rx = test::interarrival_error(a.receive_ns, b.receive_ns, 0.95);
    // The replay's own publish times against the original ones: its scheduling alone.
    const double p95_pub = test::interarrival_error(a.publish_ns, b.publish_ns, 0.95);
    // How punctual the live sources themselves were in this run (their timers against the
    // nominal period): the machine's scheduling noise, for reading a failure.
    const double period = topic == "counter/out" ? 1.0 / 500 : 1.0 / 100;
    std::vector<double> live_jitter;
    for (std::size_t i = 1; i < a.size(); ++i)
      live_jitter.push_back(std::abs(ns_to_s(a.publish_ns[i] - a.publish_ns[i - 1]) - period));
    std::sort(live_jitter.begin(), live_jitter.end());
    MESSAGE(topic << ": inter-arrival at the fresh sink vs original: |error| p50 " << p50 * 1e3 << " ms, p95 "
                  << p95 * 1e3 << " ms, max " << worst * 1e3 << " ms (vs the live recorder's arrivals: p95 "
                  << p95_rx * 1e3 << " ms; the replay's publish times: p95 " << p95_pub * 1e3
                  << " ms; the live source's own period error p95 " << live_jitter[live_jitter.size() * 95 / 100] * 1e3
                  << " ms)");
    // Gross errors fail on any machine: the replay spans the recorded time (a wrong speed or a
    // lost stretch shows here; stalls add at most a few hundred ms to these 10 s).
    const double recorded_s = ns_to_s(a.publish_ns.back() - a.publish_ns.front());
    const double replayed_s = ns_to_s(b.receive_ns.back() - b.receive_ns.front());
    CHECK(replayed_s == doctest::Approx(recorded_s).epsilon(0.1));
#ifdef FIRES_SANITIZE
    // Timing is a Release property; under the sanitizers it is reported, not judged.
    WARN_MESSAGE(p95 <= 0.010, "timing not judged under the sanitizers: p95 " << p95 * 1e3 << " ms");
#else
    // Quiet = the live source was punctual while recording AND the cores are not oversubscribed now,
    // during the replay (a -j2 suite run beside another build gave 3.6 ms with a punctual live phase).
    double load1 = 0;
    const bool cores_free = getloadavg(&load1, 1) == 1 && load1 < static_cast<double>(sysconf(_SC_NPROCESSORS_ONLN));
    if (machine_p95 <= 0.001 && cores_free) {
      CHECK(p95 <= 0.002);
    } else {
      // An overloaded machine (other jobs on the cores) does not give any node 2 ms timing: say so
      // loudly instead of failing on the machine's account (10.03 ms was seen for frames/out at
      // load 10 while the live frame source itself missed its period by 8.8 ms, p95).
      WARN_MESSAGE(p95 <= 0.002, "timing not judged: this machine is overloaded (a live node beside the replay "
                                     << "misses its period by " << machine_p95 * 1e3 << " ms, p95; load " << load1
                                     << ")");
    }
#endif
    // One offset for every stamp: source_ns differences are exactly the recorded ones.
    bool same_offsets = true;
    for (std::size_t i = 0; i < a.size(); ++i)
      same_offsets &= b.source_ns[i] - b.source_ns[0] == a.source_ns[i] - a.source_ns[0];
    CHECK(same_offsets);
    first_source_live[topic] = a.source_ns[0];
    first_source_replay[topic] = b.source_ns[0];
  }
  // ... and the same offset for both replay processes (they share the start time).
  CHECK(std::abs((first_source_replay["frames/out"] - first_source_replay["counter/out"]) -
                 (first_source_live["frames/out"] - first_source_live["counter/out"])) < 1000);
}

TEST_CASE("--replace a source with a replay of itself: downstream outputs are byte-identical to the live run") {
  test::TempDir tmp;
  const std::string graph = test::source("config/demo.yaml");
  const std::string live = tmp / "live.db", replayed = tmp / "replayed.db";
  const std::vector<std::string> common = {"--set", "counter.count=2000", "--set", "sink.expect_count=2000",
                                           "--set", "relay.scale=5",      "--set", "relay.offset=3"};
  auto launch_args = [&](std::vector<std::string> extra) {
    std::vector<std::string> a{test::bin("fires"), "launch", graph};
    a.insert(a.end(), common.begin(), common.end());
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  {
    test::Running launch(launch_args({"--namespace", test::unique_namespace("live"), "--record", live, "--record-topic",
                                      "counter/out", "--record-topic", "relay/out"}));
    const int code = launch.wait_exit(60);
    CAPTURE(launch.output());
    REQUIRE(code == 0);
  }
  {
    test::Running launch(
        launch_args({"--namespace", test::unique_namespace("again"), "--replace", "counter=replay:" + live, "--set",
                     "sink.report=" + (tmp / "sink.json"), "--record", replayed, "--record-topic", "relay/out"}));
    const int code = launch.wait_exit(60);
    CAPTURE(launch.output());
    REQUIRE(code == 0);
    CHECK(launch.output().find("[counter] info: replayed 2000 message(s)") != std::string::npos);
  }
  const auto sink = json::parse(test::read_file(tmp / "sink.json"));
  CHECK(sink["ok"] == true);
  CHECK(sink["values"]["received"] == 2000);
  const auto a = test::read_stream(live, "relay/out", true), b = test::read_stream(replayed, "relay/out", true);
  REQUIRE(a.size() == 2000);
  REQUIRE(b.size() == 2000);
  std::size_t identical = 0;
  for (std::size_t i = 0; i < a.size(); ++i) identical += a.payloads[i] == b.payloads[i];
  CHECK(identical == 2000);
  CHECK(std::all_of(b.origins.begin(), b.origins.end(), [](const std::string& o) { return o == "relay"; }));

  // Standalone: `fires replay` publishes the recorded topics under their node ids.
  const auto ns = test::unique_namespace("solo");
  test::Running replay(
      {test::bin("fires"), "replay", live, "--namespace", ns, "--rate", "4", "--loop", "--duration", "8"});
  REQUIRE(replay.wait_for_output("graph ready", 20));
  auto r = run_capture(
      {test::bin("fires"), "tap", "relay/out", "--namespace", ns, "--count", "20", "--fields", "value,source_value"},
      20);
  CAPTURE(r.err);
  REQUIRE(r.exit_code() == 0);
  int lines = 0;
  std::istringstream ss(r.out);
  for (std::string l; std::getline(ss, l); ++lines) {
    const auto j = json::parse(l);
    CHECK(j["origin"] == "relay");
    CHECK(j["data"]["value"].get<std::uint64_t>() == 5 * j["data"]["source_value"].get<std::uint64_t>() + 3);
  }
  CHECK(lines == 20);
  replay.signal(SIGINT);
  CHECK(replay.wait_exit(10) == 0);
}
