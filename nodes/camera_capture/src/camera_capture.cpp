#include "fires/camera_capture/camera_capture.hpp"

#include <cmath>
#include <stdexcept>

namespace fires::camera_capture {

void Params::validate() const {
  if (source != "synthetic" && source != "wiimote-sim" && source != "v4l2" && source != "files" && source != "wiimote")
    throw std::invalid_argument("unknown source '" + source + "' (use v4l2, files, synthetic, wiimote-sim or wiimote)");
  if (frames < 0) throw std::invalid_argument("frames must be ≥ 0");
  if (fps < 0) throw std::invalid_argument("fps must be ≥ 0 (0 = the rig's)");
  if (!(wiimote_sigma_px > 0)) throw std::invalid_argument("wiimote_sigma_px must be > 0");
}

Simulation load_simulation(const Params& p, bool wiimote) {
  Simulation s;
  s.rig = vision::Rig::load(vision::Rig::resolve(p.rig));
  if (p.fps > 0) s.rig.fps = p.fps;
  if (s.rig.sensor.exposure_s > 1.0 / s.rig.fps)
    throw std::invalid_argument("the rig's exposure " + std::to_string(s.rig.sensor.exposure_s) +
                                " s exceeds the frame period at " + std::to_string(s.rig.fps) + " fps");
  if (!(p.desync >= 0 && p.desync <= 1.5)) throw std::invalid_argument("desync must be in [0, 1.5]");
  for (auto& c : s.rig.cameras) c.exposure_offset_frames *= p.desync;
  if (p.seed > 0)
    for (std::size_t i = 0; i < s.rig.cameras.size(); ++i)
      s.rig.cameras[i].seed = static_cast<std::uint64_t>(p.seed) * 1000 + i;
  s.camera = s.rig.camera_index(p.camera);
  if (!p.scene.empty()) s.scene = vision::Scene::load(p.scene);
  s.motion = motion::PenMotion::from_spec(p.motion);
  if (!(p.time_scale > 0)) throw std::invalid_argument("time_scale must be > 0");
  if (wiimote && !s.rig.is_wiimote())
    throw std::invalid_argument("rig '" + s.rig.name + "' is not a wiimote rig (kind: " + s.rig.kind + ")");
  if (!wiimote && s.rig.is_wiimote())
    throw std::invalid_argument("rig '" + s.rig.name + "' is a wiimote rig: use source wiimote-sim");
  return s;
}

vision::SyntheticCamera make_camera(const Simulation& s, const Params& p, std::int64_t epoch_ns) {
  return vision::SyntheticCamera(s.rig, s.camera, s.scene, s.motion, motion::MotionClock{epoch_ns, p.time_scale},
                                 p.blur_samples);
}

FrameSchedule::FrameSchedule(const vision::FrameClock& clock, std::int64_t max_frames)
    : clock_(clock), max_(max_frames), next_(clock.first_frame()) {}

std::optional<std::pair<std::uint64_t, std::uint32_t>> FrameSchedule::due(std::int64_t now_ns) {
  const std::int64_t latest = clock_.latest_complete(now_ns);
  if (latest < static_cast<std::int64_t>(next_)) return std::nullopt;  // woke early
  const auto k = static_cast<std::uint64_t>(latest);
  const auto skipped = static_cast<std::uint32_t>(k - next_);
  next_ = k + 1;
  ++emitted_;
  return std::pair{k, skipped};
}

vision::V4l2Options v4l2_options(const Params& p) {
  vision::V4l2Options o;
  o.device = p.device;
  o.width = p.width;
  o.height = p.height;
  o.fps = p.fps > 0 ? p.fps : 30.0;
  o.pixel_format = p.pixel_format;
  o.buffers = p.buffers;
  if (o.buffers < 4 || o.buffers > 32) throw std::invalid_argument("buffers must be in [4, 32]");
  for (const auto& c : p.controls) {
    const auto eq = c.find('=');
    if (eq == std::string::npos || eq == 0) throw std::invalid_argument("control '" + c + "' must be NAME=VALUE");
    try {
      std::size_t used = 0;
      const long long v = std::stoll(c.substr(eq + 1), &used);
      if (used != c.size() - eq - 1) throw std::invalid_argument("");
      o.controls.emplace_back(c.substr(0, eq), v);
    } catch (const std::exception&) {
      throw std::invalid_argument("control '" + c + "': the value must be an integer");
    }
  }
  return o;
}

vision::FileSourceOptions file_options(const Params& p) {
  vision::FileSourceOptions o;
  o.inputs = p.files;
  o.fps = p.fps;
  o.timestamps = p.timestamps;
  o.loop = p.loop;
  return o;
}

FilePlayer::FilePlayer(const Params& p)
    : source_(file_options(p)), first_input_(p.files.empty() ? "" : p.files[0]), max_frames_(p.frames) {}

std::string FilePlayer::description() const {
  return (source_.is_video() ? "video " + first_input_ : std::to_string(source_.size()) + " images") + " (" +
         std::to_string(source_.width()) + "x" + std::to_string(source_.height()) + ")";
}

bool FilePlayer::start(std::int64_t origin_ns) {
  origin_ns_ = origin_ns;
  pending_ = source_.next();
  return pending_.has_value();
}

std::int64_t FilePlayer::frame_ns() const {
  return origin_ns_ + static_cast<std::int64_t>(std::llround(pending_->t * 1e9));
}

bool FilePlayer::advance() {
  pending_ = source_.next();
  return pending_ && !(max_frames_ > 0 && ++played_ >= max_frames_);
}

}  // namespace fires::camera_capture
