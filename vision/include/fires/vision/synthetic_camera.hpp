// fires/vision/synthetic_camera.hpp — one camera of a simulated rig over time: the frame clock
// (fps, exposure, per-camera exposure offset = desynchronisation, thesis §4.1.3) on the common
// motion clock shared with the firmware simulator, and the frame renderer.
//
// Frame k of a camera starts its exposure at
//   origin_ns + round((k + exposure_offset_frames) · 1e9 / fps)
// and is complete (publishable) exposure_s later. The pen is evaluated at the exposure
// mid-point (motion time MotionClock::at(mid)); with blur_samples > 1 the spot is the average of
// that many instants spread over the exposure (motion blur), ground truth stays at the mid-point.
//
//   SyntheticCamera cam(rig, rig.camera_index("right"), scene, PenMotion::builtin("circle"),
//                       {node.graph_start_ns(), 1.0});
//   auto f = cam.render(k, pixels.data(), 640);  // f.state, f.views[0..1], f.exposure_start_ns
#pragma once

#include <cstdint>
#include <vector>

#include "fires/motion/motion.hpp"
#include "fires/vision/rig.hpp"
#include "fires/vision/spot_renderer.hpp"
#include "fires/vision/synthetic_scene.hpp"

namespace fires::vision {

struct FrameClock {
  std::int64_t origin_ns = 0;
  double fps = 30;
  double exposure_s = 0.004;
  double offset_frames = 0;

  std::int64_t exposure_start_ns(std::uint64_t k) const {
    return origin_ns + static_cast<std::int64_t>(std::llround((static_cast<double>(k) + offset_frames) * 1e9 / fps));
  }
  std::int64_t exposure_mid_ns(std::uint64_t k) const {
    return exposure_start_ns(k) + static_cast<std::int64_t>(exposure_s * 0.5e9);
  }
  std::int64_t complete_ns(std::uint64_t k) const {
    return exposure_start_ns(k) + static_cast<std::int64_t>(exposure_s * 1e9);
  }
  /// First frame whose exposure starts at or after origin_ns.
  std::uint64_t first_frame() const { return offset_frames < 0 ? 1 : 0; }
  /// Newest frame complete at `now_ns`, or -1 when none is.
  std::int64_t latest_complete(std::int64_t now_ns) const;
};

class SyntheticCamera {
 public:
  struct Frame {
    std::uint64_t index = 0;
    std::int64_t exposure_start_ns = 0;
    std::int64_t mid_ns = 0;
    double exposure_s = 0;
    /// Pen at the exposure mid-point.
    motion::PenState state;
    /// What every camera of the rig sees of the scene at that instant (index = rig camera);
    /// views[camera()] is what was rendered.
    std::vector<CameraView> views;
  };

  /// Throws std::invalid_argument for a camera index outside the rig or blur_samples < 1.
  SyntheticCamera(const Rig& rig, std::size_t camera, Scene scene, motion::PenMotion motion, motion::MotionClock clock,
                  int blur_samples = 1);

  const Rig& rig() const { return rig_; }
  std::size_t camera() const { return camera_; }
  const CameraModel& model() const { return rig_.cameras[camera_].model; }
  const Pose& pose() const { return rig_.cameras[camera_].pose; }
  const FrameClock& clock() const { return frame_clock_; }
  const motion::MotionClock& motion_clock() const { return motion_clock_; }
  const Scene& scene() const { return scene_; }

  /// Scene state of frame k without rendering.
  Frame frame(std::uint64_t k) const;
  /// Spots of frame k in this camera (motion blur samples included).
  std::vector<Spot> spots(const Frame& f) const;
  /// Renders frame k into out (model().width × height bytes, rows `stride` apart).
  Frame render(std::uint64_t k, std::uint8_t* out, int stride, bool noise = true);

 private:
  Rig rig_;
  std::size_t camera_;
  Scene scene_;
  motion::PenMotion motion_;
  motion::MotionClock motion_clock_;
  FrameClock frame_clock_;
  int blur_samples_;
  SpotRenderer renderer_;
};

}  // namespace fires::vision
