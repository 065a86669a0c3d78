// fires/renderer/live_view.hpp — the stage of the `renderer` node (thesis §3.2, Figs. 5.2, 7.2–7.10):
// what the tracking chain, the ISS editor and the reconstruction produce, drawn live.
//
// Producers (the node's receive thread) call the post_* / push_* methods; they never wait for
// drawing: state (frames, points, pose + trail, preview stroke, network, surface, truth, tool)
// is keep-last — a newer value replaces one not drawn yet and is counted as skipped — and
// events (finished curves, diagnostics) go through bounded queues: none is lost while there is
// room, and what does not fit is refused and counted. A render thread of its own (start/stop)
// draws `fps` frames per second with fires::render, plus one at once for each new surface (posting a
// surface wakes it: the picture is the latency budget's last part). Headless (EGL), it writes
// `surface-<revision>.png` for every new surface revision it draws, `snapshot-<n>.png` every
// `snapshot_every` seconds if set, and `final.png` at stop; each PNG has a `.json` beside it with
// the view and projection matrices, the ids of the curves drawn, the skip counts and `timing_ns`
// (the frame's stages, CLOCK_MONOTONIC: surface_posted, frame, installed, drawn, read, encoded,
// written; 0 for a stage the frame did not have).
// Colours: finished curves and network curves red, sharp ones blue (Figs. 7.2–7.10); the preview
// stroke yellow; the pen green with its tip's trail; ground truth white; the surface in mean
// curvature colours with a legend. Navigation by the pen: the camera behind the tip looking where
// the tip points (fires/render/pen_navigation.hpp for the up-vector rule and the smoothing).
// Commands (the mouse path to the ISS editor, docs/interaction.md): a panel of tool buttons,
// Confirm, Cancel, Undo, Redo, Save, and the sharpness of the picked curve (a click on a curve
// picks it: SelectNear at the clicked point) — each a msgs::CommandT the node publishes.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "fires/msgs/messages.hpp"

namespace fires::renderer {

struct Params {
  double fps = 30;                   // frames drawn per second (plus one per new surface revision)
  bool headless = true;              // EGL offscreen, PNGs; false: a GLFW window
  std::string out_dir = "renderer";  // where the headless PNGs go
  std::int64_t width = 960, height = 540;
  std::int64_t trail = 400;           // tip positions kept in the pen's trail
  std::int64_t event_capacity = 256;  // finished curves / diagnostics waiting for the render thread
  double snapshot_every = 0;          // s between headless snapshots (0: per surface revision and at the end)
  bool navigate = false;              // start in navigation by the pen
  double navigate_behind = 0.05;      // m the eye sits behind the tip in navigation mode
  std::string view = "free";          // free | rotating | top | side
  std::vector<std::string> script;    // scripted panel input (see parse_script); empty: none

  template <class V>
  void visit(V&& v) {
    v("fps", fps, "frames drawn per second, plus one at once per new surface (the pipeline never waits for them)");
    v("headless", headless, "draw offscreen (EGL) and write PNGs; false opens a window");
    v("out_dir", out_dir, "folder of the headless PNGs (surface-<revision>.png, snapshot-<n>.png, final.png)");
    v("width", width, "image width, px");
    v("height", height, "image height, px");
    v("trail", trail, "tip positions kept in the pen's trail");
    v("event_capacity", event_capacity, "finished curves and diagnostics queued for the render thread, at most");
    v("snapshot_every", snapshot_every,
      "headless: seconds between snapshots (0 = per surface revision and at the end)");
    v("navigate", navigate, "start in navigation by the pen (key N toggles it in the window)");
    v("navigate_behind", navigate_behind, "navigation: metres the eye sits behind the tip along the pen");
    v("view", view, "camera preset: free, rotating, top or side");
    v("script", script,
      "scripted panel input, run in order on the render thread (tests, demos): wait:SECONDS, "
      "wait_network:REVISION, click:BUTTON, click_network:INDEX");
  }
  /// Throws std::invalid_argument with one sentence naming the parameter.
  void validate() const;
};

/// One step of a scripted panel input. The script drives the same panel and picking code as the
/// mouse does (a press and a release on successive frames), so the Commands it produces are
/// the ones a person clicking would send.
struct ScriptStep {
  enum class Kind {
    Wait,          // `wait:S` — S seconds pass
    WaitNetwork,   // `wait_network:R` — until a network of revision ≥ R was drawn
    Click,         // `click:LABEL` — a click on the panel button LABEL (waits up to 10 s for it to show)
    ClickNetwork,  // `click_network:K` — a click on the view at the middle point of the network's K-th curve
  } kind = Kind::Wait;
  double seconds = 0;
  std::uint64_t number = 0;
  std::string label;
};
/// The steps of `script`. Throws std::invalid_argument naming the first bad step.
std::vector<ScriptStep> parse_script(const std::vector<std::string>& script);

struct CameraImage {
  std::string camera;  // "left" / "right": left is drawn at the bottom-left, right beside it
  int width = 0, height = 0;
  std::vector<std::uint8_t> gray;      // width·height, rows top to bottom
  std::vector<Eigen::Vector2d> blobs;  // detected blob centroids, px (origin at the first pixel's centre)
};

struct Curve {
  std::uint64_t id = 0;
  std::vector<Eigen::Vector3d> points;
  bool sharp = false;
  bool closed = false;
};

struct Network {
  std::uint64_t revision = 0;
  std::vector<Curve> curves;  // sharp → blue, others red
};

struct Surface {
  std::uint64_t revision = 0;
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::uint32_t> triangles;  // three per triangle
  std::vector<float> quality;            // optional per-vertex scalar, used when H cannot be computed
};

struct Counts {
  std::uint64_t posted = 0;          // state values handed over
  std::uint64_t skipped = 0;         // state values replaced before they were drawn
  std::uint64_t events = 0;          // curves and diagnostics queued
  std::uint64_t events_dropped = 0;  // refused because the queue was full
  std::uint64_t frames = 0;          // frames drawn
  std::uint64_t snapshots = 0;       // PNGs written
  std::uint64_t curves_shown = 0;    // finished curves in the scene
};

class LiveView {
 public:
  explicit LiveView(Params params);
  ~LiveView();
  LiveView(const LiveView&) = delete;
  LiveView& operator=(const LiveView&) = delete;

  // Producer side: never blocks on drawing.
  void post_frame(const CameraImage& image);
  void post_points(const std::vector<Eigen::Vector3d>& points);
  void post_pose(const Eigen::Vector3d& tip, const Eigen::Vector3d& direction, std::int64_t time_ns);
  void post_preview(const std::vector<Eigen::Vector3d>& points);
  void post_network(const Network& network);
  void post_surface(Surface surface);
  void post_truth(const Eigen::Vector3d& tip);
  void post_tool(const std::string& tool);
  bool push_curve(Curve curve);
  bool push_diagnostic(const std::string& text);

  /// Starts the render thread. Throws std::runtime_error when no GL context can be made.
  void start();
  /// Draws the last frame (headless: final.png) and joins the render thread.
  void stop();
  /// Draws one frame now on the calling thread's own headless context (tests), writing `png`
  /// (and its .json) if not empty.
  void render_once(const std::string& png = {});

  /// Commands the panel produced since the last call (bounded: at most event_capacity wait).
  std::vector<msgs::CommandT> take_commands();
  /// Mouse input of the panel and the view in pixels (top-left origin): what the window feeds it
  /// each frame, and what a headless caller (a test) feeds it instead. A press and release
  /// without motion over the view picks the curve there.
  void inject_mouse(double x, double y, bool left_down);
  /// A tool selected elsewhere (PenEvent ToolSelected): shown, and Navigate turns navigation by
  /// the pen on, any other tool off.
  void select_tool(msgs::Tool tool);

  bool navigating() const { return navigate_.load(); }
  void set_navigating(bool on) { navigate_.store(on); }
  Counts counts() const;
  /// True once every step of Params::script ran (false without a script).
  bool script_finished() const;
  /// Called on the render thread when it ends by itself: 0 the window was closed, 1 it failed
  /// (error() says why).
  void on_finished(std::function<void(int)> cb) { finished_ = std::move(cb); }
  /// The render thread's failure, if it stopped on one ("" otherwise).
  std::string error() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::atomic<bool> navigate_{false};
  std::function<void(int)> finished_;
};

}  // namespace fires::renderer
