#include "fires/vision/synthetic_scene.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "fires/yaml/file_context.hpp"

namespace fires::vision {

namespace {

constexpr double kMinDepth = 0.02;  // m: closer than this a point is "behind" the camera

struct Ctx : fires::yaml::FileContext {
  using FileContext::FileContext;
  using FileContext::num;
  double num(const YAML::Node& map, const char* key, double def, double lo, double hi) const {
    const auto n = map[key];
    if (!n) return def;
    const double v = num(n, key);
    if (v < lo || v > hi) fail(n, std::string(key) + " out of range");
    return v;
  }
  Eigen::Vector3d vec(const YAML::Node& map, const char* key, const Eigen::Vector3d& def, bool required = false) const {
    const auto n = map[key];
    if (!n) {
      if (required) fail(map, std::string("needs '") + key + "' [x, y, z]");
      return def;
    }
    if (!n.IsSequence() || n.size() != 3) fail(n, std::string(key) + " must be a list of 3 numbers [x, y, z]");
    return {num(n[0], key), num(n[1], key), num(n[2], key)};
  }
  const YAML::Node list(const YAML::Node& root, const char* key) const {
    const auto n = root[key];
    if (n && !n.IsSequence()) fail(n, std::string(key) + " must be a list");
    return n;
  }
};

}  // namespace

Scene Scene::parse(const std::string& text, const std::string& name) {
  const Ctx c{name};
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw std::invalid_argument(name + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  Scene s;
  if (!root || root.IsNull()) return s;
  c.keys(root, "the scene", {"description", "pen", "led_emission", "lamps", "reflections", "occluders"});
  if (const auto p = root["pen"]) {
    c.keys(p, "pen", {"tip_led_offset", "d1", "d2", "d3"});
    s.pen.tip_led_offset = c.num(p, "tip_led_offset", s.pen.tip_led_offset, -1, 1);
    s.pen.d1 = c.num(p, "d1", s.pen.d1, 1e-3, 1);
    s.pen.d2 = c.num(p, "d2", s.pen.d2, 1e-3, 1);
    s.pen.d3 = c.num(p, "d3", s.pen.d3, 1e-3, 1);
  }
  if (const auto e = root["led_emission"]) {
    c.keys(e, "led_emission", {"axis_pen", "half_angle_deg"});
    s.emission.axis_pen = c.vec(e, "axis_pen", Eigen::Vector3d::Zero());
    if (s.emission.axis_pen.norm() > 0) s.emission.axis_pen.normalize();
    s.emission.half_angle_deg = c.num(e, "half_angle_deg", 90, 0, 180);
  }
  if (const auto l = c.list(root, "lamps"))
    for (const auto& n : l) {
      c.keys(n, "a lamp", {"position", "flux_dn", "size_scale"});
      s.lamps.push_back(
          {c.vec(n, "position", {}, true), c.num(n, "flux_dn", 2000, 0, 1e9), c.num(n, "size_scale", 1, 0.05, 100)});
    }
  if (const auto l = c.list(root, "reflections"))
    for (const auto& n : l) {
      c.keys(n, "a reflection", {"point", "normal", "reflectivity", "leds"});
      Reflection r;
      r.point = c.vec(n, "point", {}, true);
      r.normal = c.vec(n, "normal", {}, true);
      if (!(r.normal.norm() > 0)) c.fail(n, "reflection normal must be non-zero");
      r.normal.normalize();
      r.reflectivity = c.num(n, "reflectivity", 0.3, 0, 1);
      if (const auto leds = n["leds"]) {
        if (!leds.IsSequence()) c.fail(leds, "leds must be a list of LED numbers 1..4");
        for (const auto& i : leds) {
          const double v = c.num(i, "leds");
          if (v != std::floor(v) || v < 1 || v > 4) c.fail(i, "LED numbers are 1..4");
          r.leds.push_back(static_cast<int>(v) - 1);
        }
      }
      s.reflections.push_back(r);
    }
  if (const auto l = c.list(root, "occluders"))
    for (const auto& n : l) {
      c.keys(n, "an occluder", {"centre", "radius"});
      s.occluders.push_back({c.vec(n, "centre", {}, true), c.num(n, "radius", 0.01, 1e-4, 100)});
    }
  return s;
}

Scene Scene::load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot read the scene file (" + std::strerror(errno) + ")");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path);
}

bool occluded(const Scene& scene, const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  const Eigen::Vector3d d = to - from;
  const double len2 = d.squaredNorm();
  if (len2 <= 0) return false;
  for (const auto& o : scene.occluders) {
    const double s = std::clamp((o.centre - from).dot(d) / len2, 0.0, 1.0);
    if ((from + s * d - o.centre).squaredNorm() < o.radius * o.radius) return true;
  }
  return false;
}

namespace {
bool emits_toward(const Scene& scene, const motion::PenState& state, const Eigen::Vector3d& led,
                  const Eigen::Vector3d& target) {
  if (!(scene.emission.axis_pen.norm() > 0)) return true;
  const Eigen::Vector3d axis = state.orientation * scene.emission.axis_pen;
  const Eigen::Vector3d dir = (target - led).normalized();
  return axis.dot(dir) >= std::cos(scene.emission.half_angle_deg * M_PI / 180.0) - 1e-12;
}

/// Spot of a (virtual) emitter at world point p with flux `flux_ref` at the reference range.
std::optional<Spot> spot_of(const CameraModel& cam, const Pose& pose, const SpotModel& sm, const Eigen::Vector3d& p,
                            double flux_ref, double size_scale) {
  const Eigen::Vector3d c = pose.to_camera(p);
  const auto px = cam.project(c, kMinDepth);
  if (!px || !cam.in_image(*px)) return std::nullopt;
  const double range = c.norm();
  return Spot{*px, sm.sigma_at(c.z()) * size_scale, flux_ref * (sm.ref_depth_m * sm.ref_depth_m) / (range * range)};
}
}  // namespace

CameraView view_scene(const CameraModel& cam, const Pose& pose, const SpotModel& sm, const Scene& scene,
                      const motion::PenState& state) {
  CameraView v;
  v.leds = state.leds(scene.pen);
  const Eigen::Vector3d C = pose.centre();
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d& L = v.leds[static_cast<std::size_t>(i)];
    if (!emits_toward(scene, state, L, C) || occluded(scene, C, L)) continue;
    const auto s = spot_of(cam, pose, sm, L, sm.flux_dn, 1.0);
    if (!s) continue;
    v.led_pixels[static_cast<std::size_t>(i)] = s->centre;
    v.visible |= static_cast<std::uint8_t>(1u << i);
    v.spots.push_back({*s, SpotSource::Led, i, L});
  }
  for (const auto& r : scene.reflections) {
    for (int i = 0; i < 4; ++i) {
      if (!r.leds.empty() && std::find(r.leds.begin(), r.leds.end(), i) == r.leds.end()) continue;
      const Eigen::Vector3d& L = v.leds[static_cast<std::size_t>(i)];
      const double hl = r.normal.dot(L - r.point), hc = r.normal.dot(C - r.point);
      if (!(hl > 0 && hc > 0)) continue;  // both must be in front of the mirror
      const Eigen::Vector3d Lm = L - 2 * hl * r.normal;
      // Where the line of sight meets the mirror.
      const Eigen::Vector3d M = C + (Lm - C) * (hc / (hc + hl));
      if (!emits_toward(scene, state, L, M) || occluded(scene, C, M) || occluded(scene, M, L)) continue;
      if (const auto s = spot_of(cam, pose, sm, Lm, sm.flux_dn * r.reflectivity, 1.0))
        v.spots.push_back({*s, SpotSource::Reflection, i, Lm});
    }
  }
  for (std::size_t k = 0; k < scene.lamps.size(); ++k) {
    const auto& lamp = scene.lamps[k];
    if (occluded(scene, C, lamp.position)) continue;
    if (const auto s = spot_of(cam, pose, sm, lamp.position, lamp.flux_dn, lamp.size_scale))
      v.spots.push_back({*s, SpotSource::Lamp, static_cast<int>(k), lamp.position});
  }
  return v;
}

}  // namespace fires::vision
