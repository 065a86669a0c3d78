// fires-camera-capture: one camera as a node — a V4L2 device, recorded files, one camera of a
// simulated rig (with ground truth), or an emulated Wiimote camera (blobs on board). Wiring only;
// the sources live in lib/ (fires_camera_io, fires_camera_sim).
#include <poll.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <optional>

#include "fires/graph_file/run_node.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/node.hpp"
#include "fires/vision/file_source.hpp"
#include "fires/vision/synthetic_camera.hpp"
#include "fires/vision/v4l2_capture.hpp"
#include "fires/vision/wiimote.hpp"
#include "fires/vision/wiimote_device.hpp"

namespace {

using namespace fires;
using namespace fires::runtime;
using namespace fires::vision;
namespace m = fires::msgs;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

m::Vec2 vec2(const std::optional<Eigen::Vector2d>& p) { return p ? m::Vec2(p->x(), p->y()) : m::Vec2(kNaN, kNaN); }
m::Vec3 vec3(const Eigen::Vector3d& p) { return m::Vec3(p.x(), p.y(), p.z()); }

/// Publishes an 8-bit frame without an intermediate copy of the pixels.
void publish_frame(Output<m::CameraFrame>& out, const std::string& camera, std::uint64_t index,
                   const std::uint8_t* data, int width, int height, int stride, std::int64_t exposure_start_ns,
                   double exposure_s, double gain, std::uint32_t dropped_before) {
  auto& b = out.builder();
  const auto n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  b.ForceVectorAlignment(n, 1, 16);
  std::uint8_t* dst = nullptr;
  const auto vec = b.CreateUninitializedVector(n, 1, &dst);
  for (int y = 0; y < height; ++y)
    std::memcpy(dst + static_cast<std::size_t>(y) * width, data + static_cast<std::ptrdiff_t>(y) * stride,
                static_cast<std::size_t>(width));
  const auto id = b.CreateString(camera);
  m::CameraFrameBuilder fb(b);
  fb.add_camera_id(id);
  fb.add_frame_index(index);
  fb.add_width(static_cast<std::uint32_t>(width));
  fb.add_height(static_cast<std::uint32_t>(height));
  fb.add_stride(static_cast<std::uint32_t>(width));
  fb.add_format(m::PixelFormat::Gray8);
  fb.add_exposure_start_ns(exposure_start_ns);
  fb.add_exposure_s(exposure_s);
  fb.add_gain(gain);
  fb.add_dropped_before(dropped_before);
  fb.add_data(flatbuffers::Offset<flatbuffers::Vector<std::uint8_t>>(vec));
  out.publish(fb.Finish(), exposure_start_ns);
}

/// Ground truth of one simulated frame (docs/architecture.md §2: for evaluation).
m::GroundTruthT truth_of(const SyntheticCamera::Frame& f, const Rig& rig, std::size_t cam,
                         const std::string& camera_id) {
  m::GroundTruthT t;
  t.time_ns = f.mid_ns;
  t.frame_index = f.index;
  t.camera_id = camera_id;
  const auto& q = f.state.orientation;
  t.tip = std::make_unique<m::Vec3>(vec3(f.state.tip));
  t.orientation = std::make_unique<m::Quat>(q.w(), q.x(), q.y(), q.z());
  t.velocity = std::make_unique<m::Vec3>(vec3(f.state.velocity));
  t.angular_velocity = std::make_unique<m::Vec3>(vec3(f.state.angular_velocity));
  const auto& view = f.views[cam];
  for (const auto& l : view.leds) t.leds.push_back(vec3(l));
  if (!f.views.empty()) {
    t.visible_left = f.views[0].visible;
    for (const auto& p : f.views[0].led_pixels) t.pixels_left.push_back(vec2(p));
  }
  if (f.views.size() > 1) {
    t.visible_right = f.views[1].visible;
    for (const auto& p : f.views[1].led_pixels) t.pixels_right.push_back(vec2(p));
  }
  for (const auto& s : view.spots) {
    if (s.source == SpotSource::Led) continue;
    t.interference.push_back(m::Vec2(s.spot.centre.x(), s.spot.centre.y()));
    t.interference_world.push_back(vec3(s.world));
    t.interference_kind.push_back(static_cast<std::uint8_t>(s.source));
    t.interference_led.push_back(static_cast<std::int8_t>(s.source == SpotSource::Reflection ? s.index : -1));
  }
  t.drawing = (f.state.buttons & 1u) != 0;
  t.motion_time_s = f.state.t;
  t.buttons = f.state.buttons;
  t.exposure_start_ns = f.exposure_start_ns;
  t.exposure_s = f.exposure_s;
  auto tip_px = [&](std::size_t c) {
    return c < rig.cameras.size() ? rig.cameras[c].model.project(rig.cameras[c].pose.to_camera(f.state.tip), 1e-3)
                                  : std::nullopt;
  };
  t.tip_left = std::make_unique<m::Vec2>(vec2(tip_px(0)));
  t.tip_right = std::make_unique<m::Vec2>(vec2(tip_px(1)));
  return t;
}

struct SimSettings {
  Rig rig;
  std::size_t camera = 0;
  std::string camera_id;
  Scene scene;
  motion::PenMotion motion;
  double time_scale = 1;
  bool noise = true;
  int blur_samples = 1;
  std::int64_t max_frames = 0;
};

SimSettings sim_settings(Node& node) {
  SimSettings s;
  s.rig = Rig::load(Rig::resolve(node.param<std::string>("rig")));
  const double fps = node.param<double>("fps");
  if (fps < 0) throw std::invalid_argument("fps must be ≥ 0 (0 = the rig's)");
  if (fps > 0) s.rig.fps = fps;
  if (s.rig.sensor.exposure_s > 1.0 / s.rig.fps)
    throw std::invalid_argument("the rig's exposure " + std::to_string(s.rig.sensor.exposure_s) +
                                " s exceeds the frame period at " + std::to_string(s.rig.fps) + " fps");
  const double desync = node.param<double>("desync");
  if (!(desync >= 0 && desync <= 1.5)) throw std::invalid_argument("desync must be in [0, 1.5]");
  for (auto& c : s.rig.cameras) c.exposure_offset_frames *= desync;
  if (const auto seed = node.param<std::int64_t>("seed"); seed > 0)
    for (std::size_t i = 0; i < s.rig.cameras.size(); ++i)
      s.rig.cameras[i].seed = static_cast<std::uint64_t>(seed) * 1000 + i;
  s.camera_id = node.param<std::string>("camera");
  s.camera = s.rig.camera_index(s.camera_id);
  if (const auto scene = node.param<std::string>("scene"); !scene.empty()) s.scene = Scene::load(scene);
  s.motion = motion::PenMotion::from_spec(node.param<std::string>("motion"));
  s.time_scale = node.param<double>("time_scale");
  if (!(s.time_scale > 0)) throw std::invalid_argument("time_scale must be > 0");
  s.noise = node.param<bool>("noise");
  s.blur_samples = static_cast<int>(node.param<std::int64_t>("blur_samples"));
  s.max_frames = node.param<std::int64_t>("frames");
  if (s.max_frames < 0) throw std::invalid_argument("frames must be ≥ 0");
  return s;
}

/// Drives a frame clock on the node's timers: calls emit(k, dropped_before) once frame k is
/// complete, skipping frames when the node falls behind.
struct FramePump {
  Node& node;
  FrameClock clock;
  std::int64_t max_frames = 0;
  std::function<void(std::uint64_t, std::uint32_t)> emit;
  std::uint64_t next = 0;
  std::int64_t emitted = 0;

  void start() {
    next = clock.first_frame();
    schedule();
  }
  void schedule() {
    const double delay = static_cast<double>(clock.complete_ns(next) - now_ns()) * 1e-9;
    node.after(std::max(0.0, delay), [this] { tick(); });
  }
  void tick() {
    const std::int64_t latest = clock.latest_complete(now_ns());
    if (latest < static_cast<std::int64_t>(next)) {  // woke early
      schedule();
      return;
    }
    const auto k = static_cast<std::uint64_t>(latest);
    emit(k, static_cast<std::uint32_t>(k - next));
    next = k + 1;
    if (max_frames > 0 && ++emitted >= max_frames) {
      node.stop(0);
      return;
    }
    schedule();
  }
};

void setup_synthetic(Node& node) {
  auto s = std::make_shared<SimSettings>(sim_settings(node));
  if (s->rig.is_wiimote())
    throw std::invalid_argument("rig '" + s->rig.name + "' is a wiimote rig: use source wiimote-sim");
  auto cam = std::make_shared<SyntheticCamera>(s->rig, s->camera, s->scene, s->motion,
                                               motion::MotionClock{0, s->time_scale}, s->blur_samples);
  auto frames = node.output<m::CameraFrame>("frames");
  auto truth = node.output<m::GroundTruth>("truth");
  auto pixels =
      std::make_shared<std::vector<std::uint8_t>>(static_cast<std::size_t>(cam->model().width) * cam->model().height);
  auto pump = std::make_shared<FramePump>(FramePump{node, {}, s->max_frames, {}});
  node.on_start([&node, s, cam, frames, truth, pixels, pump]() mutable {
    // The common epoch of every simulator in this launch (the firmware simulator uses it too).
    const std::int64_t epoch = node.graph_start_ns();
    cam = std::make_shared<SyntheticCamera>(s->rig, s->camera, s->scene, s->motion,
                                            motion::MotionClock{epoch, s->time_scale}, s->blur_samples);
    pump->clock = cam->clock();
    const int w = cam->model().width, h = cam->model().height;
    pump->emit = [s, cam, frames, truth, pixels, w, h](std::uint64_t k, std::uint32_t dropped) mutable {
      const auto f = cam->render(k, pixels->data(), w, s->noise);
      publish_frame(frames, s->camera_id, k, pixels->data(), w, h, w, f.exposure_start_ns, f.exposure_s, 1.0, dropped);
      truth.publish(truth_of(f, s->rig, s->camera, s->camera_id), f.exposure_start_ns);
    };
    node.log().info("synthetic camera '{}' of rig '{}' at {} fps, motion epoch {} ns, time scale {}", s->camera_id,
                    s->rig.name, s->rig.fps, epoch, s->time_scale);
    pump->start();
  });
}

void setup_wiimote_sim(Node& node) {
  auto s = std::make_shared<SimSettings>(sim_settings(node));
  if (!s->rig.is_wiimote())
    throw std::invalid_argument("rig '" + s->rig.name + "' is not a wiimote rig (kind: " + s->rig.kind + ")");
  const double sigma = node.param<double>("wiimote_sigma_px");
  if (!(sigma > 0)) throw std::invalid_argument("wiimote_sigma_px must be > 0");
  auto wm = std::make_shared<WiimoteCamera>(s->rig, s->camera, s->rig.cameras[s->camera].seed);
  auto blobs = node.output<m::BlobList>("blobs");
  auto truth = node.output<m::GroundTruth>("truth");
  auto pump = std::make_shared<FramePump>(FramePump{node, {}, s->max_frames, {}});
  node.on_start([&node, s, wm, blobs, truth, pump, sigma]() mutable {
    const std::int64_t epoch = node.graph_start_ns();
    auto cam = std::make_shared<SyntheticCamera>(s->rig, s->camera, s->scene, s->motion,
                                                 motion::MotionClock{epoch, s->time_scale}, s->blur_samples);
    pump->clock = cam->clock();
    pump->emit = [s, cam, wm, blobs, truth, sigma](std::uint64_t k, std::uint32_t) mutable {
      const auto f = cam->frame(k);
      const auto reports = wm->observe(cam->spots(f), s->noise);
      m::BlobListT bl;
      bl.camera_id = s->camera_id;
      bl.frame_index = k;
      bl.width = static_cast<std::uint32_t>(cam->model().width);
      bl.height = static_cast<std::uint32_t>(cam->model().height);
      bl.threshold = s->rig.sensor.background_dn + s->rig.wiimote.threshold_dn;
      // Covariance: the emulation's measured error (test_synthetic: ≈ 1.25 report px RMS).
      for (const auto& r : reports)
        bl.blobs.emplace_back(m::Vec2(r.x, r.y), m::Cov2(sigma * sigma, 0, sigma * sigma), r.size, 0.0);
      bl.exposure_start_ns = f.exposure_start_ns;
      bl.exposure_s = f.exposure_s;
      bl.background = s->rig.sensor.background_dn;
      bl.noise = s->rig.sensor.read_noise_dn;
      bl.flags.assign(reports.size(), 0);
      blobs.publish(bl, f.exposure_start_ns);
      truth.publish(truth_of(f, s->rig, s->camera, s->camera_id), f.exposure_start_ns);
    };
    node.log().info("wiimote camera '{}' of rig '{}' at {} Hz", s->camera_id, s->rig.name, s->rig.fps);
    pump->start();
  });
}

std::vector<std::pair<std::string, std::int64_t>> parse_controls(const std::vector<std::string>& list) {
  std::vector<std::pair<std::string, std::int64_t>> out;
  for (const auto& c : list) {
    const auto eq = c.find('=');
    if (eq == std::string::npos || eq == 0) throw std::invalid_argument("control '" + c + "' must be NAME=VALUE");
    try {
      std::size_t used = 0;
      const long long v = std::stoll(c.substr(eq + 1), &used);
      if (used != c.size() - eq - 1) throw std::invalid_argument("");
      out.emplace_back(c.substr(0, eq), v);
    } catch (const std::exception&) {
      throw std::invalid_argument("control '" + c + "': the value must be an integer");
    }
  }
  return out;
}

void setup_v4l2(Node& node) {
  V4l2Options o;
  o.device = node.param<std::string>("device");
  o.width = static_cast<int>(node.param<std::int64_t>("width"));
  o.height = static_cast<int>(node.param<std::int64_t>("height"));
  o.fps = node.param<double>("fps") > 0 ? node.param<double>("fps") : 30.0;
  o.pixel_format = node.param<std::string>("pixel_format");
  o.buffers = static_cast<int>(node.param<std::int64_t>("buffers"));
  if (o.buffers < 4 || o.buffers > 32) throw std::invalid_argument("buffers must be in [4, 32]");
  o.controls = parse_controls(node.param<std::vector<std::string>>("controls"));
  auto cam = std::make_shared<V4l2Capture>(o);  // throws V4l2Error (exit 2) for a missing/busy/unsuitable device
  node.log().info("{}", cam->description());
  const std::string id = node.param<std::string>("camera");
  const auto max_frames = node.param<std::int64_t>("frames");
  auto frames = node.output<m::CameraFrame>("frames");
  auto count = std::make_shared<std::int64_t>(0);
  node.on_start([&node, cam, frames, id, max_frames, count]() mutable {
    cam->start();
    node.watch_fd(cam->fd(), POLLIN, [&node, cam, frames, id, max_frames, count](short) mutable {
      try {
        while (auto f = cam->read()) {
          publish_frame(frames, id, f->sequence, f->data, f->width, f->height, f->stride, f->exposure_start_ns,
                        f->exposure_s, f->gain, f->dropped_before);
          if (f->dropped_before)
            node.diagnostic(m::Severity::Warning, "frames_dropped",
                            std::to_string(f->dropped_before) + " frame(s) dropped", id);
          if (max_frames > 0 && ++*count >= max_frames) {
            node.stop(0);
            return;
          }
        }
      } catch (const std::exception& e) {
        node.diagnostic(m::Severity::Error, "device_failed", e.what(), id);
        node.stop(1);
      }
    });
  });
  node.on_stop([cam] { cam->stop(); });
}

// A real Wiimote (libxwiimote): its on-board tracker's IR reports become BlobLists directly.
void setup_wiimote(Node& node) {
  const double sigma = node.param<double>("wiimote_sigma_px");
  if (!(sigma > 0)) throw std::invalid_argument("wiimote_sigma_px must be > 0");
#ifdef FIRES_HAVE_XWIIMOTE
  auto wm = std::make_shared<WiimoteDevice>(node.param<std::string>("wiimote_device"));  // WiimoteError: exit 2
  node.log().info("Wiimote '{}': IR camera open", wm->syspath());
  const std::string id = node.param<std::string>("camera");
  const auto max_frames = node.param<std::int64_t>("frames");
  auto blobs = node.output<m::BlobList>("blobs");
  auto count = std::make_shared<std::int64_t>(0);
  node.on_start([&node, wm, blobs, id, max_frames, count, sigma]() mutable {
    node.watch_fd(wm->fd(), POLLIN, [&node, wm, blobs, id, max_frames, count, sigma](short) mutable {
      try {
        const bool alive = wm->dispatch([&](const WiimoteIrFrame& f) {
          if (max_frames > 0 && *count >= max_frames) return;
          m::BlobListT bl;
          bl.camera_id = id;
          bl.frame_index = static_cast<std::uint64_t>((*count)++);
          bl.width = 1024;  // the report grid
          bl.height = 768;
          // The driver reports no blob size; covariance as for the emulation (wiimote_sigma_px).
          for (const auto& s : f.slots)
            bl.blobs.emplace_back(m::Vec2(s.x, s.y), m::Cov2(sigma * sigma, 0, sigma * sigma), 0, 0.0);
          bl.exposure_start_ns = f.source_ns;
          bl.flags.assign(f.slots.size(), 0);
          blobs.publish(bl, f.source_ns);
        });
        if (!alive) {
          node.diagnostic(m::Severity::Error, "device_gone", "Wiimote '" + wm->syspath() + "' disconnected", id);
          node.stop(1);
        } else if (max_frames > 0 && *count >= max_frames) {
          node.stop(0);
        }
      } catch (const std::exception& e) {
        node.diagnostic(m::Severity::Error, "device_failed", e.what(), id);
        node.stop(1);
      }
    });
  });
#else
  (void)node;
  throw std::invalid_argument(
      "source 'wiimote' (a real Wiimote through libxwiimote) is not built in: libxwiimote-dev was not installed when "
      "this was configured");
#endif
}

void setup_files(Node& node) {
  FileSourceOptions o;
  o.inputs = node.param<std::vector<std::string>>("files");
  o.fps = node.param<double>("fps");
  o.timestamps = node.param<std::string>("timestamps");
  o.loop = node.param<bool>("loop");
  auto src = std::make_shared<FileSource>(o);  // throws std::invalid_argument (exit 2)
  const std::string id = node.param<std::string>("camera");
  const auto max_frames = node.param<std::int64_t>("frames");
  auto frames = node.output<m::CameraFrame>("frames");
  struct State {
    std::optional<FileSource::Frame> pending;
    std::int64_t origin = 0, count = 0;
  };
  auto st = std::make_shared<State>();
  // The step re-arms itself through a weak reference (a strong one would be a cycle); the
  // on_start callback below owns it.
  auto step = std::make_shared<std::function<void()>>();
  std::weak_ptr<std::function<void()>> weak_step = step;
  *step = [&node, src, frames, id, max_frames, st, weak_step]() mutable {
    const auto& f = *st->pending;
    const std::int64_t at = st->origin + static_cast<std::int64_t>(std::llround(f.t * 1e9));
    publish_frame(frames, id, f.index, f.gray.ptr(), f.gray.cols, f.gray.rows, static_cast<int>(f.gray.step), at, 0.0,
                  0.0, 0);
    try {
      st->pending = src->next();
    } catch (const std::exception& e) {
      node.diagnostic(m::Severity::Error, "file_unreadable", e.what(), id);
      node.stop(1);
      return;
    }
    if (!st->pending || (max_frames > 0 && ++st->count >= max_frames)) {
      node.log().info("files: end of the sequence");
      node.stop(0);
      return;
    }
    const std::int64_t next = st->origin + static_cast<std::int64_t>(std::llround(st->pending->t * 1e9));
    if (auto self = weak_step.lock())
      node.after(std::max(0.0, static_cast<double>(next - now_ns()) * 1e-9), [self] { (*self)(); });
  };
  node.log().info("files: {} ({}x{})",
                  src->is_video() ? "video " + o.inputs[0] : std::to_string(src->size()) + " images", src->width(),
                  src->height());
  node.on_start([&node, src, st, step, id] {
    try {
      st->pending = src->next();
    } catch (const std::exception& e) {
      node.diagnostic(m::Severity::Error, "file_unreadable", e.what(), id);
      node.stop(1);
      return;
    }
    if (!st->pending) {
      node.stop(0);
      return;
    }
    st->origin = node.graph_start_ns();
    (*step)();
  });
}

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
                              "pen, LEDs, visibility and ideal projections per frame (sources synthetic, wiimote-sim)")
      .param("source", "synthetic", "v4l2 | files | synthetic | wiimote-sim | wiimote")
      .param("camera", "left", "camera name: the rig camera to simulate, and camera_id of every message")
      .param("fps", 0.0, "frame rate; 0 = the rig's (simulated), 30 (v4l2), the files' own timing (files)")
      .param("frames", 0, "stop after this many frames (0 = until stopped or the files end)")
      .param("rig", "minoru-sim", "simulated rig: a name in config/rigs/ or a path (synthetic, wiimote-sim)")
      .param("motion", "figure-eight", "pen motion shared with fires-pen-sim: built-in name or .yaml/.csv trajectory")
      .param("time_scale", 1.0, "motion seconds per wall-clock second")
      .param("scene", "", "scene YAML: reflections, lamps, occluders, LED emission cone (empty = none)")
      .param("desync", 1.0, "scale of the rig's per-camera exposure offsets (0 = synchronised cameras)")
      .param("noise", true, "simulate sensor noise")
      .param("blur_samples", 1, "instants averaged over the exposure (motion blur; 1 = none)")
      .param("seed", 0, "noise seed (0 = the rig's per-camera seed)")
      .param("wiimote_sigma_px", 1.0,
             "reported centroid σ per axis of a Wiimote blob, report px (wiimote-sim, wiimote)")
      .param("wiimote_device", "",
             "sysfs path of a real Wiimote (`xwiishow list`); empty = the first connected (wiimote)")
      .param("device", "/dev/video0", "V4L2 device (v4l2)")
      .param("width", 640, "frame width (v4l2)")
      .param("height", 480, "frame height (v4l2)")
      .param("pixel_format", "auto", "GREY | YUYV | MJPG | auto (v4l2)")
      .param("buffers", 4, "memory-mapped buffers, ≥ 4 (v4l2)")
      .param("controls", std::vector<std::string>{}, "device controls NAME=VALUE, e.g. auto_exposure=1 (v4l2)")
      .param("files", std::vector<std::string>{}, "images (globs, sorted) or one video file (files)")
      .param("timestamps", "", "one time in seconds per image, for the files' own timing (files)")
      .param("loop", false, "start over at the end (files)");
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    const auto source = node.param<std::string>("source");
    if (source == "synthetic")
      setup_synthetic(node);
    else if (source == "wiimote-sim")
      setup_wiimote_sim(node);
    else if (source == "v4l2")
      setup_v4l2(node);
    else if (source == "files")
      setup_files(node);
    else if (source == "wiimote")
      setup_wiimote(node);
    else
      throw std::invalid_argument("unknown source '" + source +
                                  "' (use v4l2, files, synthetic, wiimote-sim or wiimote)");
  });
}
