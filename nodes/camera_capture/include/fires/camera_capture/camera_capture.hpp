// fires/camera_capture/camera_capture.hpp — the camera capture stage: one camera from a V4L2
// device, recorded images or video, one camera of a simulated rig (images and ground truth), an
// emulated Wiimote camera or a real one (blob reports). The sources are fires::vision's; this is
// their configuration from the node's params, the frame schedule of the simulated sources, and
// the conversions of their frames to messages (messages.hpp).
//
// Simulated sources run on the common motion clock of the launch (docs/architecture.md §2): frame
// k of a camera is complete at FrameClock::complete_ns(k); the schedule emits the newest complete
// frame at each wake-up and counts the frames it skipped when the node fell behind.
//
// Params is the only home of the stage's defaults: the node declares its parameters from it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "fires/motion/motion.hpp"
#include "fires/vision/file_source.hpp"
#include "fires/vision/rig.hpp"
#include "fires/vision/synthetic_camera.hpp"
#include "fires/vision/synthetic_scene.hpp"
#include "fires/vision/v4l2_capture.hpp"

namespace fires::camera_capture {

struct Params {
  std::string source = "synthetic";
  std::string camera = "left";
  double fps = 0.0;
  std::int64_t frames = 0;
  std::string rig = "minoru-sim";
  std::string motion = "figure-eight";
  double time_scale = 1.0;
  std::string scene;
  double desync = 1.0;
  bool noise = true;
  int blur_samples = 1;
  std::int64_t seed = 0;
  double wiimote_sigma_px = 1.0;
  std::string wiimote_device;
  std::string device = "/dev/video0";
  int width = 640;
  int height = 480;
  std::string pixel_format = "auto";
  int buffers = 4;
  std::vector<std::string> controls;
  std::vector<std::string> files;
  std::string timestamps;
  bool loop = false;

  /// Calls v(name, field, doc) for every parameter, in the order the node declares them.
  template <class V>
  void visit(V&& v) {
    v("source", source, "v4l2 | files | synthetic | wiimote-sim | wiimote");
    v("camera", camera, "camera name: the rig camera to simulate, and camera_id of every message");
    v("fps", fps, "frame rate; 0 = the rig's (simulated), 30 (v4l2), the files' own timing (files)");
    v("frames", frames, "stop after this many frames (0 = until stopped or the files end)");
    v("rig", rig, "simulated rig: a name in config/rigs/ or a path (synthetic, wiimote-sim)");
    v("motion", motion, "pen motion shared with fires-pen-sim: built-in name or .yaml/.csv trajectory");
    v("time_scale", time_scale, "motion seconds per wall-clock second");
    v("scene", scene, "scene YAML: reflections, lamps, occluders, LED emission cone (empty = none)");
    v("desync", desync, "scale of the rig's per-camera exposure offsets (0 = synchronised cameras)");
    v("noise", noise, "simulate sensor noise");
    v("blur_samples", blur_samples, "instants averaged over the exposure (motion blur; 1 = none)");
    v("seed", seed, "noise seed (0 = the rig's per-camera seed)");
    v("wiimote_sigma_px", wiimote_sigma_px,
      "reported centroid σ per axis of a Wiimote blob, report px (wiimote-sim, wiimote)");
    v("wiimote_device", wiimote_device,
      "sysfs path of a real Wiimote (`xwiishow list`); empty = the first connected (wiimote)");
    v("device", device, "V4L2 device (v4l2)");
    v("width", width, "frame width (v4l2)");
    v("height", height, "frame height (v4l2)");
    v("pixel_format", pixel_format, "GREY | YUYV | MJPG | auto (v4l2)");
    v("buffers", buffers, "memory-mapped buffers, ≥ 4 (v4l2)");
    v("controls", controls, "device controls NAME=VALUE, e.g. auto_exposure=1 (v4l2)");
    v("files", files, "images (globs, sorted) or one video file (files)");
    v("timestamps", timestamps, "one time in seconds per image, for the files' own timing (files)");
    v("loop", loop, "start over at the end (files)");
  }
  /// Throws std::invalid_argument naming the first bad value of the settings every source shares
  /// (unknown source, frames < 0, fps < 0, wiimote_sigma_px ≤ 0); the source-specific ones are
  /// checked where they are used.
  void validate() const;
};

/// A simulated camera's settings: the rig with fps, desync and seed applied, the camera, the
/// scene and the motion.
struct Simulation {
  vision::Rig rig;
  std::size_t camera = 0;
  vision::Scene scene;
  motion::PenMotion motion;
};

/// Loads and checks the simulation of the params (rig file, scene file, motion). `wiimote`: the
/// rig must be (true) or must not be (false) a Wiimote rig. Throws std::invalid_argument naming
/// the input and the problem.
Simulation load_simulation(const Params& p, bool wiimote);

/// The simulated camera on the motion clock that starts at epoch_ns.
vision::SyntheticCamera make_camera(const Simulation& s, const Params& p, std::int64_t epoch_ns);

/// When the frames of a frame clock are due: next_due_ns() is the next wake-up; due(now) is the
/// newest complete frame and the frames skipped before it (std::nullopt when woken early).
class FrameSchedule {
 public:
  FrameSchedule(const vision::FrameClock& clock, std::int64_t max_frames);
  std::int64_t next_due_ns() const { return clock_.complete_ns(next_); }
  std::optional<std::pair<std::uint64_t, std::uint32_t>> due(std::int64_t now_ns);
  /// max_frames emitted (never with max_frames 0).
  bool done() const { return max_ > 0 && emitted_ >= max_; }

 private:
  vision::FrameClock clock_;
  std::int64_t max_;
  std::uint64_t next_;
  std::int64_t emitted_ = 0;
};

/// Recorded files played on their own timing from origin_ns: start() loads the first frame, the
/// caller publishes frame() at frame_ns() and then calls advance() until it returns false (the end
/// of the files, or max frames played).
class FilePlayer {
 public:
  /// Opens the files of the params (throws std::invalid_argument naming the input and the problem).
  explicit FilePlayer(const Params& p);
  /// "video NAME (W×H)" or "N images (W×H)".
  std::string description() const;
  /// Loads the first frame; false when there is none. Throws std::runtime_error (undecodable file).
  bool start(std::int64_t origin_ns);
  const vision::FileSource::Frame& frame() const { return *pending_; }
  std::int64_t frame_ns() const;
  /// Loads the next frame; false at the end or after max frames. Throws std::runtime_error.
  bool advance();

 private:
  vision::FileSource source_;
  std::string first_input_;
  std::int64_t max_frames_ = 0, origin_ns_ = 0, played_ = 0;
  std::optional<vision::FileSource::Frame> pending_;
};

/// The V4L2 and file source options of the params. Throws std::invalid_argument (buffers outside
/// [4, 32], a control that is not NAME=INTEGER).
vision::V4l2Options v4l2_options(const Params& p);
vision::FileSourceOptions file_options(const Params& p);

}  // namespace fires::camera_capture
