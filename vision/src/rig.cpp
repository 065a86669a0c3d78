#include "fires/vision/rig.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include <Eigen/LU>
#include <yaml-cpp/yaml.h>

#include "fires/yaml/file_context.hpp"

#ifndef FIRES_CONFIG_SOURCE_DIR
#define FIRES_CONFIG_SOURCE_DIR "config"
#endif

namespace fires::vision {

namespace {

/// Error context: "FILE:LINE: problem".
struct Ctx : fires::yaml::FileContext {
  using FileContext::FileContext;
  using FileContext::num;
  double num(const YAML::Node& map, const char* key, double def, double lo, double hi) const {
    const auto n = map[key];
    if (!n) return def;
    const double v = num(n, key);
    if (v < lo || v > hi) fail(n, std::string(key) + " must be in [" + fmt(lo) + ", " + fmt(hi) + "]");
    return v;
  }
  int integer(const YAML::Node& map, const char* key, int def, int lo, int hi) const {
    const auto n = map[key];
    if (!n) return def;
    int v = 0;
    try {
      v = n.as<int>();
    } catch (const YAML::Exception&) {
      fail(n, std::string(key) + " must be an integer");
    }
    if (v < lo || v > hi)
      fail(n, std::string(key) + " must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v;
  }
  std::string str(const YAML::Node& map, const char* key, const std::string& def) const {
    const auto n = map[key];
    if (!n) return def;
    if (!n.IsScalar()) fail(n, std::string(key) + " must be a string");
    return n.as<std::string>();
  }
  std::vector<double> list(const YAML::Node& n, const std::string& what, std::size_t size) const {
    if (!n.IsSequence() || n.size() != size) fail(n, what + " must be a list of " + std::to_string(size) + " numbers");
    std::vector<double> v;
    for (const auto& e : n) v.push_back(num(e, what));
    return v;
  }
  static std::string fmt(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  }
};

RigCamera parse_camera(const Ctx& c, const YAML::Node& n, std::size_t index) {
  c.keys(n, "a camera",
         {"name", "width", "height", "hfov_deg", "fx", "fy", "cx", "cy", "distortion", "position", "rotation",
          "exposure_offset_frames", "seed"});
  RigCamera rc;
  const std::string name = c.str(n, "name", index == 0 ? "left" : index == 1 ? "right" : "cam" + std::to_string(index));
  const int w = c.integer(n, "width", 0, 1, 16384), h = c.integer(n, "height", 0, 1, 16384);
  if (w == 0 || h == 0) c.fail(n, "camera '" + name + "' needs width and height");
  if (n["hfov_deg"]) {
    if (n["fx"] || n["fy"]) c.fail(n, "camera '" + name + "': give either hfov_deg or fx/fy, not both");
    const double hfov = c.num(n, "hfov_deg", 60, 1, 179);
    rc.model = CameraModel::from_hfov(name, w, h, hfov * M_PI / 180.0);
  } else {
    if (!n["fx"]) c.fail(n, "camera '" + name + "' needs hfov_deg or fx (and fy, cx, cy)");
    rc.model.name = name;
    rc.model.width = w;
    rc.model.height = h;
    rc.model.fx = c.num(n, "fx", 0, 1e-3, 1e7);
    rc.model.fy = c.num(n, "fy", rc.model.fx, 1e-3, 1e7);
  }
  rc.model.cx = c.num(n, "cx", 0.5 * (w - 1), -1e5, 1e5);
  rc.model.cy = c.num(n, "cy", 0.5 * (h - 1), -1e5, 1e5);
  if (const auto d = n["distortion"]) {
    if (!d.IsSequence() || d.size() < 1 || d.size() > 5)
      c.fail(d, "distortion must be a list of 1 to 5 numbers [k1, k2, p1, p2, k3]");
    double v[5] = {0, 0, 0, 0, 0};
    for (std::size_t i = 0; i < d.size(); ++i) v[i] = c.num(d[i], "distortion");
    rc.model.dist = {v[0], v[1], v[2], v[3], v[4]};
  }
  if (const auto r = n["rotation"]) {
    const auto v = c.list(r, "rotation (row-major world → camera)", 9);
    rc.pose.R << v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8];
    if ((rc.pose.R * rc.pose.R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 || rc.pose.R.determinant() < 0)
      c.fail(r, "rotation of camera '" + name + "' is not a rotation matrix");
  }
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();
  if (const auto p = n["position"]) {
    const auto v = c.list(p, "position", 3);
    pos = {v[0], v[1], v[2]};
  }
  rc.pose.t = -rc.pose.R * pos;
  rc.exposure_offset_frames = c.num(n, "exposure_offset_frames", 0, -1, 1);
  rc.seed = static_cast<std::uint64_t>(c.integer(n, "seed", static_cast<int>(index + 1), 0, 1 << 30));
  try {
    rc.model.validate();
    rc.pose.validate("camera '" + name + "'");
  } catch (const std::invalid_argument& e) {
    c.fail(n, e.what());
  }
  return rc;
}

}  // namespace

std::size_t Rig::camera_index(const std::string& cam) const {
  std::string names;
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    if (cameras[i].model.name == cam) return i;
    names += (names.empty() ? "" : ", ") + cameras[i].model.name;
  }
  throw std::invalid_argument("rig '" + name + "' has no camera '" + cam + "' (cameras: " + names + ")");
}

StereoRig Rig::ideal_calibration() const {
  if (cameras.size() < 2) throw std::invalid_argument("rig '" + name + "' needs two cameras for a stereo calibration");
  StereoRig s;
  s.name = name;
  s.left = cameras[0].model;
  s.right = cameras[1].model;
  // The right camera relative to the left one (the left camera's frame is the world).
  const Pose& l = cameras[0].pose;
  const Pose& r = cameras[1].pose;
  s.R = r.R * l.R.transpose();
  s.T = r.t - s.R * l.t;
  s.update_rectification();
  return s;
}

Rig Rig::parse(const std::string& text, const std::string& name) {
  const Ctx c{name};
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw std::invalid_argument(name + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!root || !root.IsMap()) throw std::invalid_argument(name + ": a rig file must be a YAML mapping");
  c.keys(root, "the rig", {"rig", "description", "kind", "fps", "cameras", "sensor", "spot", "wiimote"});
  Rig rig;
  rig.name = c.str(root, "rig", std::filesystem::path(name).stem().string());
  rig.kind = c.str(root, "kind", "images");
  if (rig.kind != "images" && rig.kind != "wiimote") c.fail(root["kind"], "kind must be 'images' or 'wiimote'");
  rig.fps = c.num(root, "fps", 30, 0.1, 10000);
  const auto cams = root["cameras"];
  if (!cams || !cams.IsSequence() || cams.size() == 0) c.fail(root, "the rig needs a non-empty list 'cameras'");
  std::set<std::string> seen;
  for (std::size_t i = 0; i < cams.size(); ++i) {
    rig.cameras.push_back(parse_camera(c, cams[i], i));
    if (!seen.insert(rig.cameras.back().model.name).second)
      c.fail(cams[i], "duplicate camera name '" + rig.cameras.back().model.name + "'");
  }
  if (const auto s = root["sensor"]) {
    c.keys(s, "sensor", {"bit_depth", "background_dn", "read_noise_dn", "electrons_per_dn", "exposure_s"});
    rig.sensor.bit_depth = c.integer(s, "bit_depth", 8, 8, 8);
    rig.sensor.background_dn = c.num(s, "background_dn", 10, 0, 255);
    rig.sensor.read_noise_dn = c.num(s, "read_noise_dn", 2, 0, 100);
    rig.sensor.electrons_per_dn = c.num(s, "electrons_per_dn", 10, 0, 1e6);
    rig.sensor.exposure_s = c.num(s, "exposure_s", 0.004, 0, 10);
    if (rig.sensor.exposure_s > 1.0 / rig.fps)
      c.fail(s["exposure_s"], "exposure_s must not exceed the frame period 1/fps");
  }
  if (const auto s = root["spot"]) {
    c.keys(s, "spot", {"sigma_px", "ref_depth_m", "flux_dn"});
    rig.spot.sigma_px = c.num(s, "sigma_px", 1.2, 0.05, 100);
    rig.spot.ref_depth_m = c.num(s, "ref_depth_m", 0.5, 1e-3, 100);
    rig.spot.flux_dn = c.num(s, "flux_dn", 2000, 0, 1e9);
  }
  if (const auto s = root["wiimote"]) {
    c.keys(s, "wiimote", {"sensor_width", "sensor_height", "max_blobs", "threshold_dn", "max_size"});
    rig.wiimote.sensor_width = c.integer(s, "sensor_width", 128, 1, 4096);
    rig.wiimote.sensor_height = c.integer(s, "sensor_height", 96, 1, 4096);
    rig.wiimote.max_blobs = c.integer(s, "max_blobs", 4, 1, 64);
    rig.wiimote.threshold_dn = c.num(s, "threshold_dn", 40, 1, 255);
    rig.wiimote.max_size = c.integer(s, "max_size", 15, 1, 1 << 20);
  }
  if (rig.is_wiimote())
    for (const auto& rc : rig.cameras)
      if (rc.model.width % rig.wiimote.sensor_width || rc.model.height % rig.wiimote.sensor_height ||
          rc.model.width / rig.wiimote.sensor_width != rc.model.height / rig.wiimote.sensor_height)
        c.fail(cams, "wiimote camera '" + rc.model.name + "': the report grid " + std::to_string(rc.model.width) + "x" +
                         std::to_string(rc.model.height) + " must be an integer multiple of the sensor " +
                         std::to_string(rig.wiimote.sensor_width) + "x" + std::to_string(rig.wiimote.sensor_height));
  return rig;
}

Rig Rig::load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot read the rig file (" + std::strerror(errno) + ")");
  std::ostringstream ss;
  ss << in.rdbuf();
  Rig r = parse(ss.str(), path);
  r.path = path;
  return r;
}

std::string Rig::resolve(const std::string& spec) {
  namespace fs = std::filesystem;
  if (spec.empty()) throw std::invalid_argument("no rig given");
  if (fs::exists(spec)) return spec;
  std::vector<std::string> tried{spec};
  if (spec.find('/') == std::string::npos) {
    const std::string file = spec.size() > 5 && spec.substr(spec.size() - 5) == ".yaml" ? spec : spec + ".yaml";
    std::vector<std::string> dirs;
    if (const char* d = std::getenv("FIRES_CONFIG_DIR")) dirs.push_back(std::string(d) + "/rigs");
    dirs.push_back(std::string(FIRES_CONFIG_SOURCE_DIR) + "/rigs");
    for (const auto& d : dirs) {
      const std::string p = d + "/" + file;
      if (fs::exists(p)) return p;
      tried.push_back(p);
    }
  }
  std::string list;
  for (const auto& t : tried) list += (list.empty() ? "" : ", ") + t;
  throw std::invalid_argument("rig '" + spec + "' not found (looked for " + list + ")");
}

}  // namespace fires::vision
