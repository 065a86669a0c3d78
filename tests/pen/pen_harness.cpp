#include "pen_harness.hpp"

#include <doctest/doctest.h>
#include <signal.h>

#include <filesystem>
#include <fstream>

#include "fires/graph_file/graph_file.hpp"
#include "fires/runtime/clock.hpp"

namespace fires::test::pen {

using nlohmann::json;

TruthLog TruthLog::load(const std::string& path) {
  TruthLog t;
  std::ifstream in(path);
  REQUIRE_MESSAGE(in.good(), "the simulator left no ground-truth log at " << path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    json j = json::parse(line);
    const auto ev = j.value("ev", "");
    if (ev == "imu")
      t.imu.push_back(std::move(j));
    else if (ev == "button")
      t.buttons.push_back(std::move(j));
    else if (ev == "state")
      t.states.push_back(std::move(j));
    else if (ev == "command")
      t.commands.push_back(std::move(j));
    else if (ev == "link")
      t.links.push_back(std::move(j));
    else if (ev == "host")
      t.host.push_back(std::move(j));
    else if (ev == "burst")
      t.bursts.push_back(std::move(j));
    else if (ev == "discard")
      t.discards.push_back(std::move(j));
    else if (ev == "start")
      t.start = std::move(j);
    else if (ev == "summary")
      t.summary = j["summary"];
    else
      t.other.push_back(std::move(j));
  }
  return t;
}

const json* TruthLog::imu_n(std::uint64_t n) const {
  if (n < imu.size() && imu[n]["n"].get<std::uint64_t>() == n) return &imu[n];
  return nullptr;
}

std::array<std::int16_t, 3> raw3(const json& j) {
  return {j[0].get<std::int16_t>(), j[1].get<std::int16_t>(), j[2].get<std::int16_t>()};
}

PenRig::PenRig(std::vector<std::string> sim_args, const std::string& driver_params) {
  link = dir / "pen.tty";
  log = dir / "truth.jsonl";
  const std::string ns = unique_namespace("pen");
  std::vector<std::string> argv = {bin("fires-pen-sim"), "--link", link, "--log", log};
  argv.insert(argv.end(), sim_args.begin(), sim_args.end());
  sim_ = std::make_unique<Running>(argv);

  const std::string graph_text =
      "graph: pentest\n"
      "nodes:\n"
      "  - id: driver\n"
      "    executable: fires-pen-driver\n"
      // max_stall 30 s: at the accelerated 1000 Hz a scheduling stall of the shared machine must not
      // read as 256+ lost packets (the allowance is in seconds, the counter wraps every 0.256 s).
      // At load 12–20 the receive spread reached 0.6 s and a stall beyond the former 3 s happened
      // (Release and ASan); no test here loses 256 packets in a row, so the allowance hides nothing
      // (restoring wraps from the time hint is test_pen_driver's counter test).
      "    params: {device: \"" +
      link + "\", wait_for_device: 10, stats_period: 0.2, max_stall: 30" +
      (driver_params.empty() ? "" : ", " + driver_params) +
      "}\n"
      "    outputs: {imu: ImuSample, events: PenEvent, link: PenLinkStats}\n"
      "  - id: sink\n"
      "    executable: x\n"
      "    inputs:\n"
      "      imu: {from: driver/imu, policy: queue, depth: 200000}\n"
      "      events: {from: driver/events, policy: queue, depth: 10000}\n"
      "      link: {from: driver/link, policy: queue, depth: 10000}\n";
  const std::string graph_path = dir / "graph.yaml";
  write_file(graph_path, graph_text);
  driver_ = std::make_unique<Running>(
      std::vector<std::string>{bin("fires-pen-driver"), "--graph", graph_path, "--id", "driver", "--namespace", ns});

  graph_file::Diagnostics d;
  auto g = graph_file::parse_graph(graph_text, graph_path, d);
  REQUIRE_MESSAGE(d.ok(), d.format());
  g.ns = ns;
  runtime::NodeInterface iface("pen_sink", "test sink");
  iface.input<msgs::ImuSample>("imu", "").input<msgs::PenEvent>("events", "").input<msgs::PenLinkStats>("link", "");
  graph_file::Diagnostics node_diag;
  const auto node_cfg = graph_file::node_config(g, "sink", iface, node_diag);
  REQUIRE_MESSAGE(node_diag.ok(), node_diag.summary());
  sink_ = std::make_unique<runtime::Node>(node_cfg, iface);
  sink_->on_message<msgs::ImuSample>("imu", [this](const runtime::Message<msgs::ImuSample>& m) {
    std::lock_guard lk(got.mu);
    got.imu.push_back(std::unique_ptr<msgs::ImuSampleT>(m->UnPack()));
    if (m->session() != got.session) got.session_count = 0;
    got.session = m->session();
    got.last_index = m->sample_index();
    ++got.session_count;
    ++got.imu_count;
  });
  sink_->on_message<msgs::PenEvent>("events", [this](const runtime::Message<msgs::PenEvent>& m) {
    std::lock_guard lk(got.mu);
    got.events.push_back(std::unique_ptr<msgs::PenEventT>(m->UnPack()));
  });
  sink_->on_message<msgs::PenLinkStats>("link", [this](const runtime::Message<msgs::PenLinkStats>& m) {
    std::lock_guard lk(got.mu);
    got.link.push_back(std::unique_ptr<msgs::PenLinkStatsT>(m->UnPack()));
  });
  sink_thread_ = std::thread([this] { sink_->run(); });
}

void PenRig::stop() {
  if (stopped_) return;
  stopped_ = true;
  driver_->signal(SIGTERM);
  driver_exit = driver_->wait_exit(10);
  driver_output = driver_->output();
  // The driver ended its streams; the sink stops by itself (or is told to if the driver died).
  const auto end = runtime::now_ns() + 3'000'000'000;
  while (sink_->started() && !sink_->stopping() && runtime::now_ns() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  sink_->request_stop(0);
  if (sink_thread_.joinable()) sink_thread_.join();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // let the simulator see BT_STOP
  sim_->signal(SIGTERM);
  sim_exit = sim_->wait_exit(10);
  sim_output = sim_->output();
  truth = TruthLog::load(log);
}

PenRig::~PenRig() {
  if (!stopped_) {
    driver_->signal(SIGKILL);
    sim_->signal(SIGKILL);
    if (sink_) sink_->request_stop(0);
    if (sink_thread_.joinable()) sink_thread_.join();
  }
}

}  // namespace fires::test::pen
