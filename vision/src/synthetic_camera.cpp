#include "fires/vision/synthetic_camera.hpp"

#include <cmath>
#include <stdexcept>

namespace fires::vision {

std::int64_t FrameClock::latest_complete(std::int64_t now_ns) const {
  const std::uint64_t first = first_frame();
  if (now_ns < complete_ns(first)) return -1;
  const double period_ns = 1e9 / fps;
  const double k = std::floor((static_cast<double>(now_ns - origin_ns) - exposure_s * 1e9) / period_ns - offset_frames);
  std::uint64_t idx = k > static_cast<double>(first) ? static_cast<std::uint64_t>(k) : first;
  // Correct the floating-point guess against the exact integer schedule.
  while (idx > first && complete_ns(idx) > now_ns) --idx;
  while (complete_ns(idx + 1) <= now_ns) ++idx;
  return static_cast<std::int64_t>(idx);
}

SyntheticCamera::SyntheticCamera(const Rig& rig, std::size_t camera, Scene scene, motion::PenMotion motion,
                                 motion::MotionClock clock, int blur_samples)
    : rig_(rig),
      camera_(camera),
      scene_(std::move(scene)),
      motion_(std::move(motion)),
      motion_clock_(clock),
      blur_samples_(blur_samples),
      renderer_(camera < rig.cameras.size() ? rig.cameras[camera].model.width : 1,
                camera < rig.cameras.size() ? rig.cameras[camera].model.height : 1, rig.sensor,
                camera < rig.cameras.size() ? rig.cameras[camera].seed : 1) {
  if (camera >= rig.cameras.size())
    throw std::invalid_argument("rig '" + rig.name + "' has no camera #" + std::to_string(camera));
  if (blur_samples < 1 || blur_samples > 64) throw std::invalid_argument("blur_samples must be in [1, 64]");
  if (!(clock.time_scale > 0)) throw std::invalid_argument("time_scale must be > 0");
  frame_clock_ = {clock.origin_ns, rig.fps, rig.sensor.exposure_s, rig.cameras[camera].exposure_offset_frames};
}

SyntheticCamera::Frame SyntheticCamera::frame(std::uint64_t k) const {
  Frame f;
  f.index = k;
  f.exposure_start_ns = frame_clock_.exposure_start_ns(k);
  f.mid_ns = frame_clock_.exposure_mid_ns(k);
  f.exposure_s = frame_clock_.exposure_s;
  f.state = motion_.at(motion_clock_.at(f.mid_ns));
  f.views.reserve(rig_.cameras.size());
  for (const auto& rc : rig_.cameras) f.views.push_back(view_scene(rc.model, rc.pose, rig_.spot, scene_, f.state));
  return f;
}

std::vector<Spot> SyntheticCamera::spots(const Frame& f) const {
  std::vector<Spot> out;
  if (blur_samples_ == 1) {
    for (const auto& s : f.views[camera_].spots) out.push_back(s.spot);
    return out;
  }
  for (int i = 0; i < blur_samples_; ++i) {
    const double dt = ((i + 0.5) / blur_samples_ - 0.5) * f.exposure_s;
    const auto ns = f.mid_ns + static_cast<std::int64_t>(dt * 1e9);
    const auto v = view_scene(model(), pose(), rig_.spot, scene_, motion_.at(motion_clock_.at(ns)));
    for (auto s : v.spots) {
      s.spot.flux /= blur_samples_;
      out.push_back(s.spot);
    }
  }
  return out;
}

SyntheticCamera::Frame SyntheticCamera::render(std::uint64_t k, std::uint8_t* out, int stride, bool noise) {
  Frame f = frame(k);
  renderer_.render(spots(f), out, stride, noise);
  return f;
}

}  // namespace fires::vision
