// fires-reconstructor: the curve network (PolylineMesh) becomes the smooth surface (thesis Fig. 3.2,
// §6; FIRES V1 or V2, the chosen subdivision). The rebuild runs on a worker thread that always
// takes the newest network: networks arriving while it works replace each other (counted as
// dropped), so the surface is never more than one rebuild behind and no stale work piles up; at
// end of stream the last network is rebuilt and published before the node exits. Wiring only:
// the stage is fires/reconstructor/reconstructor.hpp, the scheduling latest_only.hpp.
#include <poll.h>

#include "fires/graph_file/run_node.hpp"
#include "fires/reconstructor/latest_only.hpp"
#include "fires/reconstructor/reconstructor.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/node.hpp"
#include "fires/runtime/params.hpp"

namespace {
using namespace fires;
using namespace fires::runtime;
namespace m = fires::msgs;
namespace rc = fires::reconstructor;

struct State {
  explicit State(const rc::Params& p)
      : stage(p), worker([this](rc::NetworkMessage& msg) { return stage.rebuild(msg); }) {}
  rc::Reconstructor stage;  // used by the worker thread only
  rc::LatestOnlyWorker<rc::NetworkMessage, rc::EncodedRebuild> worker;
  std::uint64_t failed = 0;
  bool inputs_closed = false;
};
}  // namespace

int main(int argc, char** argv) {
  NodeInterface iface("reconstructor",
                      "the smooth surface of the curve network (FIRES V1 / V2 + subdivision), always of the newest "
                      "network; the last network is rebuilt before exit");
  iface.input<m::PolylineMesh>("network", "the curve network with topology (ISS editor)")
      .output<m::SurfaceMesh>("surface", "the surface; source_revision = the network's revision, source_ns copied")
      .output<m::ReconstructionReport>("diagnostics", "one report per rebuild (times, sizes, drops, errors)");
  declare_params<rc::Params>(iface);  // names, defaults and docs from reconstructor::Params::visit
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    auto state = std::make_shared<State>(read_params<rc::Params>(node));  // validated
    auto surface = node.raw_output("surface");
    auto report = node.output<m::ReconstructionReport>("diagnostics");
    node.log().info("{} with {} subdivision ({} steps)", state->stage.params().method,
                    state->stage.params().subdivision, state->stage.params().steps);

    node.on_message<m::PolylineMesh>("network", [state](const Message<m::PolylineMesh>& msg) {
      rc::NetworkMessage job;
      job.payload.assign(msg.info.payload, msg.info.payload + msg.info.payload_size);
      job.source_ns = msg.info.source_ns;
      job.received_ns = msg.info.receive_ns;
      state->worker.submit(std::move(job));
    });
    node.watch_fd(state->worker.notify_fd(), POLLIN, [state, surface, report, &node](short) mutable {
      for (auto& r : state->worker.take()) {
        if (!r.surface.empty()) surface.publish(r.surface.data(), r.surface.size(), r.source_ns);
        if (!r.report.ok) {
          ++state->failed;
          node.diagnostic(m::Severity::Warning, "rebuild_failed", r.report.error, "network");
        }
        const rc::Totals totals{state->worker.submitted(), state->worker.dropped(), state->failed};
        auto& b = report.builder();
        report.publish(rc::build_report(b, r.report, totals, ns_to_s(now_ns() - r.received_ns)), r.source_ns);
      }
      // End of stream: exit once the last network's surface is out.
      if (state->inputs_closed && state->worker.idle()) node.stop(0);
    });
    node.on_inputs_closed([state, &node] {
      state->inputs_closed = true;
      if (state->worker.idle()) node.stop(0);
    });
    node.on_stop([state, &node] {
      node.log().info("{} networks received, {} dropped for newer ones, {} rebuilds failed", state->worker.submitted(),
                      state->worker.dropped(), state->failed);
    });
  });
}
