// fires-renderer: the live view of a FIRES graph (issue 16; thesis §3.2). Every input is optional;
// state inputs are keep-last and events a bounded queue inside the stage, so the receive loop only
// hands messages over and the pipeline never waits for drawing. Message ↔ struct conversion and
// wiring only; the stage is fires/renderer/live_view.hpp.
#include <chrono>
#include <map>
#include <memory>
#include <stdexcept>

#include "fires/graph_file/run_node.hpp"
#include "fires/renderer/from_msgs.hpp"
#include "fires/renderer/live_view.hpp"
#include "fires/runtime/node.hpp"
#include "fires/runtime/params.hpp"

namespace {
using namespace fires;
using namespace fires::runtime;
namespace m = fires::msgs;

Eigen::Vector3d v3(const m::Vec3& v) { return {v.x(), v.y(), v.z()}; }
}  // namespace

int main(int argc, char** argv) {
  NodeInterface iface("renderer",
                      "live view: camera frames and blobs, points, pen and trail, strokes, curves, "
                      "network, surface, ground truth; headless PNGs or a window");
  iface.input<m::CameraFrame>("left_frames", "left camera images (picture-in-picture)", false)
      .input<m::CameraFrame>("right_frames", "right camera images (picture-in-picture)", false)
      .input<m::BlobList>("left_blobs", "blobs drawn on the left image", false)
      .input<m::BlobList>("right_blobs", "blobs drawn on the right image", false)
      .input<m::LedPoints3D>("points", "triangulated LED points", false)
      .input<m::PenPose>("pose", "pen pose: the pen, its tip's trail, navigation by the pen", false)
      .input<m::Stroke>("preview", "the stroke being drawn (live preview)", false)
      .input<m::SmoothedCurve>("curves", "finished curves (events: queued, never replaced)", false)
      .input<m::PolylineMesh>("network", "curve network: sharp curves blue, others red", false)
      .input<m::SurfaceMesh>("surface", "reconstructed surface, in mean curvature colours", false)
      .input<m::GroundTruth>("truth", "simulator ground truth of the tip", false)
      .input<m::PenEvent>("events", "pen events: the selected tool is shown", false)
      .input<m::Diagnostic>("diagnostics", "diagnostics: the last one is shown (events)", false)
      .output<m::Command>("commands",
                          "the panel's commands to the ISS editor: tools, confirm, cancel, undo, redo, "
                          "save, select_near (a clicked curve), set_sharpness");
  declare_params<renderer::Params>(iface);
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    // Validated (one sentence naming the parameter, exit 2).
    auto view = std::make_shared<renderer::LiveView>(read_params<renderer::Params>(node));
    auto blobs = std::make_shared<std::map<std::string, std::vector<std::uint8_t>>>();
    for (const std::string side : {"left", "right"}) {
      if (node.input_connected(side + "_blobs"))
        node.on_message<m::BlobList>(side + "_blobs", [blobs, side](const Message<m::BlobList>& msg) {
          (*blobs)[side].assign(msg.info.payload, msg.info.payload + msg.info.payload_size);
        });
      if (node.input_connected(side + "_frames"))
        node.on_message<m::CameraFrame>(side + "_frames", [view, blobs, side](const Message<m::CameraFrame>& msg) {
          const auto it = blobs->find(side);
          const auto* b = it == blobs->end() ? nullptr : flatbuffers::GetRoot<m::BlobList>(it->second.data());
          auto image = renderer::camera_image(msg.msg, b);
          image.camera = side;
          view->post_frame(image);
        });
    }
    if (node.input_connected("points"))
      node.on_message<m::LedPoints3D>("points",
                                      [view](const auto& msg) { view->post_points(renderer::led_points(msg.msg)); });
    if (node.input_connected("pose"))
      node.on_message<m::PenPose>("pose", [view](const Message<m::PenPose>& msg) {
        if (msg->valid() && msg->tip() && msg->direction())
          view->post_pose(v3(*msg->tip()), v3(*msg->direction()), msg->time_ns() ? msg->time_ns() : msg.info.source_ns);
      });
    if (node.input_connected("preview"))
      node.on_message<m::Stroke>("preview",
                                 [view](const auto& msg) { view->post_preview(renderer::stroke_points(msg.msg)); });
    if (node.input_connected("curves"))
      node.on_message<m::SmoothedCurve>("curves", [view, &node](const Message<m::SmoothedCurve>& msg) {
        if (!view->push_curve(renderer::curve(msg.msg)))
          node.log().warn("curve {} skipped: the render queue is full", msg->stroke_id());
      });
    if (node.input_connected("network"))
      node.on_message<m::PolylineMesh>("network",
                                       [view](const auto& msg) { view->post_network(renderer::network(msg.msg)); });
    if (node.input_connected("surface"))
      node.on_message<m::SurfaceMesh>("surface",
                                      [view](const auto& msg) { view->post_surface(renderer::surface(msg.msg)); });
    if (node.input_connected("truth"))
      node.on_message<m::GroundTruth>("truth", [view](const Message<m::GroundTruth>& msg) {
        if (msg->tip()) view->post_truth(v3(*msg->tip()));
      });
    if (node.input_connected("events"))
      node.on_message<m::PenEvent>("events", [view](const Message<m::PenEvent>& msg) {
        if (msg->kind() == m::PenEventKind::ToolSelected) view->select_tool(msg->tool());
      });
    if (node.input_connected("diagnostics"))
      node.on_message<m::Diagnostic>(
          "diagnostics", [view](const auto& msg) { view->push_diagnostic(renderer::diagnostic_line(msg.msg)); });
    view->on_finished([&node](int code) { node.request_stop(code); });
    auto commands = node.output<m::Command>("commands");
    const bool scripted = !node.params().get<std::vector<std::string>>("script").empty();
    auto reported = std::make_shared<bool>(false);
    node.every(0.02, [view, commands, &node, scripted, reported]() mutable {
      for (const auto& c : view->take_commands()) commands.publish(c, c.time_ns);
      if (scripted && !*reported && view->script_finished()) {
        *reported = true;
        node.log().info("renderer: script finished");
      }
    });
    node.on_start([view] { view->start(); });
    // The last frame (final.png + final.json, each written to a temporary file and renamed) is
    // drawn inside view->stop(), so it is on disk before this node sends its ends of stream and
    // exits. A failure to draw or write it is an exit code 1, never a silent 0 without final.png.
    node.on_stop([view, &node] {
      const auto t0 = std::chrono::steady_clock::now();
      view->stop();
      const double stop_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const renderer::Counts c = view->counts();
      node.log().info(
          "renderer: {} frames, {} PNGs, {} curves shown, {} state updates skipped, {} events dropped; "
          "last frame written in {:.3f} s",
          c.frames, c.snapshots, c.curves_shown, c.skipped, c.events_dropped, stop_s);
      if (!view->error().empty()) throw std::runtime_error("renderer: " + view->error());
    });
  });
}
