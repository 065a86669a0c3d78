// fires-pen-sim: the smart pen's firmware on a pseudo-terminal (thesis App. B, docs/architecture.md §6).
//
// Stand-alone: fires-pen-sim --link /tmp/pen.tty --log truth.jsonl [options]; as a node: --graph G.yaml --id ID
// (the options as params; GroundTruth of every IMU packet on `truth`). Wiring only: the options are
// fires/pen_sim/pen_sim.hpp's Params, the simulator is fires/pen_sim/simulator.hpp.
#include <poll.h>

#include <iostream>

#include "fires/graph_file/run_node.hpp"
#include "fires/pen_sim/messages.hpp"
#include "fires/pen_sim/pen_sim.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/event_loop.hpp"
#include "fires/runtime/node.hpp"
#include "fires/runtime/param_flags.hpp"
#include "fires/runtime/params.hpp"

namespace {
using namespace fires;
using namespace fires::runtime;
using pen_sim::Simulator;

NodeInterface interface() {
  NodeInterface iface("pen_sim",
                      "simulated smart pen on a pty (App. B firmware, IMU model, faults); publishes ground truth");
  iface.output<msgs::GroundTruth>(
      "truth", "true pen state of every IMU packet (time_ns = sample instant, frame_index = sample number)");
  return declare_params<pen_sim::Params>(iface);
}

/// The simulator on `loop` (the node, or an EventLoop stand-alone): the pty's readable events, and
/// for the node a one-shot timer re-armed at the simulator's next wake-up (≤ 0.1 s ahead); done() once finished.
template <class Loop>
struct Run {
  Loop& loop;
  std::function<void()> done;
  std::unique_ptr<Simulator> sim;
  Simulator::Hooks hooks(std::function<void(const std::string&)> info) {
    Simulator::Hooks h;
    h.fd_opened = [this](int fd) { loop.watch_fd(fd, POLLIN, [this](short) { sim->on_readable(now_ns()); }); };
    h.fd_closed = [this](int fd) { loop.unwatch_fd(fd); };
    h.info = std::move(info);
    return h;
  }
  void arm() {
    if (sim->finished()) return done();
    loop.after(std::clamp(static_cast<double>(sim->next_wake_ns() - now_ns()) * 1e-9, 0.0, 0.1), [this] {
      sim->service(now_ns());
      arm();
    });
  }
};

int run_standalone(int argc, char** argv) {
  const auto cl = parse_param_flags(argc, argv, interface(), "fires-pen-sim", pen_sim::kAbout);
  if (const int* code = std::get_if<int>(&cl)) return *code;  // --help, bad usage
  const auto& [params, json] = std::get<ParamFlags>(cl);
  bool signalled = false;
  EventLoop loop;
  Run<EventLoop> run{loop, {}, {}};
  try {
    run.sim = std::make_unique<Simulator>(
        read_params<pen_sim::Params>(params).config(),
        run.hooks([](const std::string& line) {  // the pty path: scripts read it
          (line.rfind("pty ", 0) == 0 ? std::cout << line : std::cerr << "fires-pen-sim: " << line) << std::endl;
        }));
  } catch (const std::invalid_argument& e) {
    std::cerr << "fires-pen-sim: " << e.what() << "\n";
    return 2;
  }
  StopSignals::install();
  loop.on_stop_signal([&] { signalled = true, loop.stop(); });
  try {
    run.sim->start(now_ns());
    while (!run.sim->finished() && !loop.stopped()) {  // service() after every wake-up, reads included
      // Waits in whole ms, rounded up: a spinning loop would see the host's hang-up before its last bytes.
      const auto ms = std::clamp<std::int64_t>((run.sim->next_wake_ns() - now_ns() + 999'999) / 1'000'000, 0, 100);
      loop.run_once((static_cast<double>(ms) + 0.5) * 1e-3);
      run.sim->service(now_ns());
    }
    run.sim->finish(now_ns(), signalled ? "stopped" : "duration reached");
  } catch (const std::exception& e) {
    std::cerr << "fires-pen-sim: " << e.what() << "\n";
    return 1;
  }
  if (json) std::cout << run.sim->summary_json() << std::endl;
  return 0;
}

int run_as_node(int argc, char** argv) {
  return graph_file::run_node(argc, argv, interface(), [](Node& node) {
    const auto cfg = read_params<pen_sim::Params>(node).config();  // std::invalid_argument: exit 2
    auto run = std::make_shared<Run<Node>>(Run<Node>{node, [&node] { node.stop(0); }, {}});
    auto hooks = run->hooks([&node](const std::string& line) { node.log().info("{}", line); });
    hooks.imu_packet = [out = node.output<msgs::GroundTruth>("truth")](const pen_sim::ImuRecord& r) mutable {
      out.publish(pen_sim::ground_truth(r), r.sample_ns);
    };
    run->sim = std::make_unique<Simulator>(cfg, hooks);  // std::invalid_argument: exit 2
    node.on_start([&node, run] {
      run->sim->start(now_ns(), node.graph_start_ns());  // motion time 0 = the graph's common epoch
      run->arm();
    });
    node.on_stop([run] {
      if (!run->sim->finished()) run->sim->finish(now_ns(), "stopped");
    });
  });
}

}  // namespace

int main(int argc, char** argv) {
  for (int k = 1; k < argc; ++k)
    if (std::string a = argv[k]; a == "--graph" || a == "--describe") return run_as_node(argc, argv);
  return run_standalone(argc, argv);
}
