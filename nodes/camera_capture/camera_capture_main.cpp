// fires-camera-capture: one camera as a node — a V4L2 device, recorded files, one camera of a
// simulated rig (with ground truth), or an emulated or real Wiimote camera (blobs on board).
// Wiring only: the stage is fires/camera_capture/capture.hpp; this file is its Host on the node.
#include <poll.h>

#include <memory>

#include "fires/camera_capture/capture.hpp"
#include "fires/camera_capture/messages.hpp"
#include "fires/graph_file/run_node.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/node.hpp"
#include "fires/runtime/params.hpp"

namespace {
using namespace fires;
using namespace fires::runtime;
using namespace fires::camera_capture;
namespace m = fires::msgs;

struct NodeHost : Host {
  Node& node;
  Output<m::CameraFrame> frames;
  Output<m::BlobList> blob_out;
  Output<m::GroundTruth> truth_out;
  NodeHost(Node& n, const std::string& source) : node(n) {
    if (source == "wiimote-sim" || source == "wiimote")
      blob_out = node.output<m::BlobList>("blobs");
    else
      frames = node.output<m::CameraFrame>("frames");
    if (source == "synthetic" || source == "wiimote-sim") truth_out = node.output<m::GroundTruth>("truth");
  }
  std::int64_t now_ns() override { return runtime::now_ns(); }
  std::int64_t epoch_ns() override { return node.graph_start_ns(); }
  void after(double s, std::function<void()> cb) override { node.after(s, std::move(cb)); }
  void watch(int fd, std::function<void()> cb) override {
    node.watch_fd(fd, POLLIN, [cb = std::move(cb)](short) { cb(); });
  }
  void stop(int code) override { node.stop(code); }
  void info(const std::string& text) override { node.log().info("{}", text); }
  void diagnostic(bool error, const std::string& code, const std::string& text, const std::string& camera) override {
    node.diagnostic(error ? m::Severity::Error : m::Severity::Warning, code, text, camera);
  }
  void frame(const FrameView& f) override {
    frames.publish(build_frame(frames.builder(), f.camera, f.index, f.data, f.width, f.height, f.stride,
                               f.exposure_start_ns, f.exposure_s, f.gain, f.dropped_before),
                   f.exposure_start_ns);
  }
  void blobs(const m::BlobListT& b) override { blob_out.publish(b, b.exposure_start_ns); }
  void truth(const m::GroundTruthT& t) override { truth_out.publish(t, t.exposure_start_ns); }
};

}  // namespace

int main(int argc, char** argv) {
  NodeInterface iface("camera_capture",
                      "one camera: a V4L2 device, recorded images or video, one camera of a simulated rig (with ground "
                      "truth), or an emulated Wiimote camera (blobs on board)");
  iface
      .output<m::CameraFrame>("frames",
                              "8-bit gray frames; source_ns = start of exposure (sources v4l2, files, synthetic)")
      .output<m::BlobList>("blobs", "blob reports on the 1024x768 grid (sources wiimote-sim, wiimote)")
      .output<m::GroundTruth>("truth",
                              "pen, LEDs, visibility and ideal projections per frame (sources synthetic, wiimote-sim)");
  declare_params<camera_capture::Params>(iface);
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    const auto p = read_params<camera_capture::Params>(node);  // std::invalid_argument: exit 2
    auto host = std::make_shared<NodeHost>(node, p.source);
    auto capture = std::make_shared<Capture>(p, *host);  // std::invalid_argument (V4l2Error, WiimoteError): exit 2
    node.on_start([capture, host] { capture->start(); });
    node.on_stop([capture] { capture->stop(); });
  });
}
