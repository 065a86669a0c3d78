#include "fires/camera_capture/messages.hpp"

#include <cstring>
#include <limits>

namespace fires::camera_capture {

namespace m = fires::msgs;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
m::Vec2 vec2(const std::optional<Eigen::Vector2d>& p) { return p ? m::Vec2(p->x(), p->y()) : m::Vec2(kNaN, kNaN); }
m::Vec3 vec3(const Eigen::Vector3d& p) { return m::Vec3(p.x(), p.y(), p.z()); }
}  // namespace

flatbuffers::Offset<m::CameraFrame> build_frame(flatbuffers::FlatBufferBuilder& b, const std::string& camera,
                                                std::uint64_t index, const std::uint8_t* data, int width, int height,
                                                int stride, std::int64_t exposure_start_ns, double exposure_s,
                                                double gain, std::uint32_t dropped_before) {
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
  return fb.Finish();
}

m::GroundTruthT ground_truth(const vision::SyntheticCamera::Frame& f, const vision::Rig& rig, std::size_t cam,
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
    if (s.source == vision::SpotSource::Led) continue;
    t.interference.push_back(m::Vec2(s.spot.centre.x(), s.spot.centre.y()));
    t.interference_world.push_back(vec3(s.world));
    t.interference_kind.push_back(static_cast<std::uint8_t>(s.source));
    t.interference_led.push_back(static_cast<std::int8_t>(s.source == vision::SpotSource::Reflection ? s.index : -1));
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

m::BlobListT blob_list(const std::string& camera, std::uint64_t index, int width, int height,
                       const std::vector<BlobReport>& blobs, double sigma, std::int64_t exposure_start_ns) {
  m::BlobListT bl;
  bl.camera_id = camera;
  bl.frame_index = index;
  bl.width = static_cast<std::uint32_t>(width);
  bl.height = static_cast<std::uint32_t>(height);
  for (const auto& r : blobs)
    bl.blobs.emplace_back(m::Vec2(r.x, r.y), m::Cov2(sigma * sigma, 0, sigma * sigma), r.area, 0.0);
  bl.exposure_start_ns = exposure_start_ns;
  bl.flags.assign(blobs.size(), 0);
  return bl;
}

m::BlobListT wiimote_sim_blob_list(const vision::SyntheticCamera::Frame& f,
                                   const std::vector<vision::WiimoteReport>& reports, const vision::Rig& rig,
                                   const std::string& camera, int width, int height, double sigma) {
  std::vector<BlobReport> blobs;
  for (const auto& r : reports) blobs.push_back({double(r.x), double(r.y), double(r.size)});
  // Covariance: the emulation's measured error (test_synthetic: ≈ 1.25 report px RMS).
  auto bl = blob_list(camera, f.index, width, height, blobs, sigma, f.exposure_start_ns);
  bl.threshold = rig.sensor.background_dn + rig.wiimote.threshold_dn;
  bl.exposure_s = f.exposure_s;
  bl.background = rig.sensor.background_dn;
  bl.noise = rig.sensor.read_noise_dn;
  return bl;
}

m::BlobListT wiimote_blob_list(const vision::WiimoteIrFrame& f, const std::string& camera, std::uint64_t index,
                               double sigma) {
  std::vector<BlobReport> blobs;
  for (const auto& s : f.slots) blobs.push_back({double(s.x), double(s.y), 0.0});
  return blob_list(camera, index, 1024, 768, blobs, sigma, f.source_ns);  // covariance as for the emulation
}

}  // namespace fires::camera_capture
