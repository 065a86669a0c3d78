#include "fires/vision/wiimote.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fires::vision {

namespace {
constexpr double kSlotKeepDistance = 4.0;  // sensor px

const CameraModel& checked_camera(const Rig& rig, std::size_t camera) {
  if (!rig.is_wiimote())
    throw std::invalid_argument("rig '" + rig.name + "' is not a wiimote rig (kind: " + rig.kind + ")");
  if (camera >= rig.cameras.size())
    throw std::invalid_argument("rig '" + rig.name + "' has no camera #" + std::to_string(camera));
  return rig.cameras[camera].model;
}
}  // namespace

WiimoteCamera::WiimoteCamera(const Rig& rig, std::size_t camera, std::uint64_t seed)
    : model_(rig.wiimote),
      sensor_(rig.sensor),
      scale_(checked_camera(rig, camera).width / rig.wiimote.sensor_width),
      report_w_(rig.cameras[camera].model.width),
      report_h_(rig.cameras[camera].model.height),
      renderer_(rig.wiimote.sensor_width, rig.wiimote.sensor_height, rig.sensor, seed),
      image_(static_cast<std::size_t>(rig.wiimote.sensor_width) * rig.wiimote.sensor_height),
      labels_(image_.size()),
      slots_(static_cast<std::size_t>(rig.wiimote.max_blobs)) {}

std::vector<WiimoteReport> WiimoteCamera::observe(const std::vector<Spot>& grid_spots, bool noise) {
  std::vector<Spot> sensor_spots;
  sensor_spots.reserve(grid_spots.size());
  for (const auto& s : grid_spots) sensor_spots.push_back({report_to_sensor(s.centre), s.sigma / scale_, s.flux});
  renderer_.render(sensor_spots, image_.data(), model_.sensor_width, noise);
  return track(image_.data(), model_.sensor_width);
}

std::vector<WiimoteReport> WiimoteCamera::track(const std::uint8_t* img, int stride) {
  const int w = model_.sensor_width, h = model_.sensor_height;
  const double black = sensor_.background_dn;
  const double thr = black + model_.threshold_dn;
  struct Comp {
    double sw = 0, sx = 0, sy = 0;
    int n = 0;
  };
  std::vector<Comp> comps;
  std::fill(labels_.begin(), labels_.end(), -1);
  std::vector<int> stack;
  // Raster-order 8-connected flood fill (the sensor is tiny).
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const auto i = static_cast<std::size_t>(y) * w + x;
      if (labels_[i] >= 0 || img[static_cast<std::ptrdiff_t>(y) * stride + x] < thr) continue;
      const int id = static_cast<int>(comps.size());
      comps.push_back({});
      Comp& c = comps.back();
      labels_[i] = id;
      stack.assign(1, static_cast<int>(i));
      while (!stack.empty()) {
        const int p = stack.back();
        stack.pop_back();
        const int px = p % w, py = p / w;
        const double v = img[static_cast<std::ptrdiff_t>(py) * stride + px] - black;
        c.sw += v;
        c.sx += v * px;
        c.sy += v * py;
        ++c.n;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int qx = px + dx, qy = py + dy;
            if (qx < 0 || qy < 0 || qx >= w || qy >= h) continue;
            const auto q = static_cast<std::size_t>(qy) * w + qx;
            if (labels_[q] >= 0 || img[static_cast<std::ptrdiff_t>(qy) * stride + qx] < thr) continue;
            labels_[q] = id;
            stack.push_back(static_cast<int>(q));
          }
      }
    }
  std::vector<Eigen::Vector2d> centroids;
  for (const auto& c : comps) centroids.emplace_back(c.sx / c.sw, c.sy / c.sw);

  // Slot assignment: tracked blobs keep their slots (greedy nearest first), new ones fill gaps.
  const std::size_t nslots = slots_.size();
  std::vector<int> slot_of(comps.size(), -1);
  std::vector<std::optional<Eigen::Vector2d>> next(nslots);
  struct Pair {
    double d;
    std::size_t slot, comp;
  };
  std::vector<Pair> pairs;
  for (std::size_t s = 0; s < nslots; ++s)
    if (slots_[s])
      for (std::size_t c = 0; c < comps.size(); ++c) {
        const double d = (centroids[c] - *slots_[s]).norm();
        if (d <= kSlotKeepDistance) pairs.push_back({d, s, c});
      }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.d < b.d; });
  for (const auto& p : pairs)
    if (!next[p.slot] && slot_of[p.comp] < 0) {
      next[p.slot] = centroids[p.comp];
      slot_of[p.comp] = static_cast<int>(p.slot);
    }
  for (std::size_t c = 0; c < comps.size(); ++c) {
    if (slot_of[c] >= 0) continue;
    for (std::size_t s = 0; s < nslots; ++s)
      if (!next[s]) {
        next[s] = centroids[c];
        slot_of[c] = static_cast<int>(s);
        break;
      }
  }
  slots_ = next;

  std::vector<WiimoteReport> out;
  for (std::size_t s = 0; s < nslots; ++s)
    for (std::size_t c = 0; c < comps.size(); ++c)
      if (slot_of[c] == static_cast<int>(s)) {
        WiimoteReport r;
        r.slot = static_cast<int>(s);
        r.sensor_centroid = centroids[c];
        r.x = std::clamp(static_cast<int>(std::floor((centroids[c].x() + 0.5) * scale_)), 0, report_w_ - 1);
        r.y = std::clamp(static_cast<int>(std::floor((centroids[c].y() + 0.5) * scale_)), 0, report_h_ - 1);
        r.size = std::min(comps[c].n, model_.max_size);
        out.push_back(r);
      }
  return out;
}

}  // namespace fires::vision
