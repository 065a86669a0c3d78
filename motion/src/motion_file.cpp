// Trajectory files (YAML segments, CSV keyframes) and the built-in demo motions.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "fires/yaml/file_context.hpp"

#include "fires/motion/motion.hpp"
#include "fires/motion/session.hpp"

namespace fires::motion {

using Eigen::Quaterniond;
using Eigen::Vector3d;

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot read the trajectory file (" + std::strerror(errno) + ")");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Error context for one YAML node: "FILE:LINE: ".
struct Ctx : fires::yaml::FileContext {
  using FileContext::FileContext;
  using FileContext::num;
  double num(const YAML::Node& map, const char* key, double def) const {
    const auto n = map[key];
    return n ? num(n, key) : def;
  }
  double req_num(const YAML::Node& map, const char* key, const std::string& what) const {
    const auto n = map[key];
    if (!n) fail(map, what + " needs '" + key + "'");
    return num(n, key);
  }
  bool flag(const YAML::Node& map, const char* key, bool def) const {
    const auto n = map[key];
    if (!n) return def;
    try {
      return n.as<bool>();
    } catch (const YAML::Exception&) {
      fail(n, std::string(key) + " must be true or false");
    }
  }
  Vector3d vec(const YAML::Node& n, const std::string& what) const {
    if (!n.IsSequence() || n.size() != 3) fail(n, what + " must be a list of 3 numbers [x, y, z]");
    return {num(n[0], what), num(n[1], what), num(n[2], what)};
  }
  Vector3d vec(const YAML::Node& map, const char* key, const Vector3d& def) const {
    const auto n = map[key];
    return n ? vec(n, key) : def;
  }
  Vector3d req_vec(const YAML::Node& map, const char* key, const std::string& what) const {
    const auto n = map[key];
    if (!n) fail(map, what + " needs '" + key + "'");
    return vec(n, key);
  }
  std::vector<Vector3d> points(const YAML::Node& n, const std::string& what) const {
    if (!n || !n.IsSequence() || n.size() == 0) fail(n, what + " must be a non-empty list of [x, y, z] points");
    std::vector<Vector3d> out;
    for (const auto& p : n) out.push_back(vec(p, what + " point"));
    return out;
  }
  std::uint8_t mask(const YAML::Node& n, const std::string& what) const {
    const double v = num(n, what);
    if (v < 0 || v > 15 || v != std::floor(v)) fail(n, what + " must be a button mask 0..15");
    return static_cast<std::uint8_t>(v);
  }
  /// A pose given by {tip, axis, roll} or {tip, quat: [w, x, y, z]}; missing parts from `def`.
  Pose pose(const YAML::Node& n, const Pose& def, const std::string& what) const {
    Pose p = def;
    if (n["tip"]) p.tip = vec(n["tip"], what + " tip");
    if (n["quat"]) {
      const auto q = n["quat"];
      if (!q.IsSequence() || q.size() != 4) fail(q, what + " quat must be [w, x, y, z]");
      Quaterniond r(num(q[0], "quat"), num(q[1], "quat"), num(q[2], "quat"), num(q[3], "quat"));
      if (r.norm() < 1e-9) fail(q, what + " quat must not be zero");
      p.orientation = r.normalized();
      if (n["axis"] || n["roll"]) fail(n, what + ": give either quat or axis/roll, not both");
    } else if (n["axis"] || n["roll"]) {
      const Vector3d axis = n["axis"] ? vec(n["axis"], what + " axis") : Vector3d(def.orientation * Vector3d::UnitX());
      try {
        p = pose_from_axis(p.tip, axis, num(n, "roll", 0.0));
      } catch (const std::invalid_argument& e) {
        fail(n, e.what());
      }
    }
    return p;
  }
};

std::vector<Keyframe> parse_keyframes_csv(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  std::vector<std::string> cols;
  std::vector<Keyframe> keys;
  auto fail = [&](const std::string& what) -> void {
    throw std::invalid_argument(name + ":" + std::to_string(lineno) + ": " + what);
  };
  auto split = [](const std::string& l) {
    std::vector<std::string> out;
    std::stringstream ss(l);
    for (std::string c; std::getline(ss, c, ',');) {
      const auto b = c.find_first_not_of(" \t\r");
      const auto e = c.find_last_not_of(" \t\r");
      out.push_back(b == std::string::npos ? "" : c.substr(b, e - b + 1));
    }
    return out;
  };
  while (std::getline(in, line)) {
    ++lineno;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[line.find_first_not_of(" \t")] == '#') continue;
    auto f = split(line);
    if (cols.empty()) {
      cols = f;
      const std::vector<std::string> want = {"t", "x", "y", "z", "qw", "qx", "qy", "qz"};
      if (cols.size() < 8 || !std::equal(want.begin(), want.end(), cols.begin()) ||
          (cols.size() == 9 && cols[8] != "buttons") || cols.size() > 9)
        fail("the header must be 't,x,y,z,qw,qx,qy,qz' optionally followed by ',buttons'");
      continue;
    }
    if (f.size() != cols.size())
      fail("expected " + std::to_string(cols.size()) + " values, got " + std::to_string(f.size()));
    double v[9] = {};
    for (std::size_t i = 0; i < f.size(); ++i) {
      try {
        std::size_t used = 0;
        v[i] = std::stod(f[i], &used);
        if (used != f[i].size() || !std::isfinite(v[i])) throw std::invalid_argument("x");
      } catch (const std::exception&) {
        fail("'" + f[i] + "' in column " + cols[i] + " is not a finite number");
      }
    }
    Keyframe k;
    k.t = v[0];
    k.pose.tip = {v[1], v[2], v[3]};
    Quaterniond q(v[4], v[5], v[6], v[7]);
    if (q.norm() < 1e-9) fail("the quaternion is zero");
    k.pose.orientation = q.normalized();
    if (cols.size() == 9) {
      if (v[8] < 0 || v[8] > 15 || v[8] != std::floor(v[8])) fail("buttons must be a mask 0..15");
      k.buttons = static_cast<int>(v[8]);
    }
    if (!keys.empty() && k.t <= keys.back().t) fail("times must increase strictly");
    keys.push_back(k);
  }
  if (cols.empty()) throw std::invalid_argument(name + ": empty keyframe file (want a 't,x,y,z,qw,qx,qy,qz' header)");
  if (keys.empty()) throw std::invalid_argument(name + ": no keyframes after the header");
  return keys;
}

/// Keyframes shifted so the first is at t = 0 (returns the original first time).
double relative(std::vector<Keyframe>& keys) {
  const double t0 = keys.front().t;
  for (auto& k : keys) k.t -= t0;
  return t0;
}

}  // namespace

PenMotion PenMotion::parse_csv(const std::string& text, const std::string& name) {
  auto keys = parse_keyframes_csv(text, name);
  const double t0 = relative(keys);
  if (t0 < 0) throw std::invalid_argument(name + ": keyframe times must be ≥ 0");
  MotionBuilder b(keys.front().pose);
  b.hold(t0);
  b.keyframes(keys);
  return b.build();
}

PenMotion PenMotion::parse_yaml(const std::string& text, const std::string& name, const std::string& base_dir) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw std::invalid_argument(name + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  Ctx c{name};
  if (!root || root.IsNull()) throw std::invalid_argument(name + ": empty trajectory file");
  c.keys(root, "the trajectory", {"start", "loop", "transit", "segments"});
  Pose start = pose_from_axis({0, 0, 0.5}, {0.2, -0.9, -0.4}, 0.0);
  if (root["start"]) {
    c.keys(root["start"], "start", {"tip", "axis", "roll", "quat"});
    start = c.pose(root["start"], start, "start");
  }
  MotionBuilder b(start);
  try {
    if (root["transit"]) b.transit(c.num(root["transit"], "transit"));
  } catch (const std::invalid_argument& e) {
    c.fail(root["transit"], e.what());
  }
  b.loop(c.flag(root, "loop", false));
  const auto segs = root["segments"];
  if (!segs || !segs.IsSequence() || segs.size() == 0) c.fail(root, "the trajectory needs a non-empty 'segments' list");
  for (const auto& item : segs) {
    if (!item.IsMap() || item.size() != 1) c.fail(item, "each segment is a one-key mapping such as '- line: {...}'");
    const auto type = item.begin()->first.as<std::string>();
    const YAML::Node n = item.begin()->second;
    try {
      if (type == "hold") {
        if (n.IsMap()) {
          c.keys(n, "hold", {"duration"});
          b.hold(c.req_num(n, "duration", "hold"));
        } else {
          b.hold(c.num(n, "hold"));
        }
      } else if (type == "line") {
        c.keys(n, "line", {"to", "duration", "draw"});
        b.line_to(c.req_vec(n, "to", "line"), c.req_num(n, "duration", "line"), c.flag(n, "draw", false));
      } else if (type == "move") {
        c.keys(n, "move", {"tip", "axis", "roll", "quat", "duration", "draw"});
        b.move_to(c.pose(n, b.end_pose(), "move"), c.req_num(n, "duration", "move"), c.flag(n, "draw", false));
      } else if (type == "circle") {
        c.keys(n, "circle", {"center", "radius", "normal", "period", "turns", "phase", "start_dir", "ease", "draw"});
        CircleSpec s;
        s.center = c.req_vec(n, "center", "circle");
        s.radius = c.req_num(n, "radius", "circle");
        s.normal = c.vec(n, "normal", s.normal);
        s.period_s = c.num(n, "period", s.period_s);
        s.turns = c.num(n, "turns", s.turns);
        s.phase = c.num(n, "phase", s.phase);
        s.start_dir = c.vec(n, "start_dir", s.start_dir);
        s.ease = c.flag(n, "ease", false);
        b.circle(s, c.flag(n, "draw", false));
      } else if (type == "figure_eight") {
        c.keys(n, "figure_eight",
               {"center", "width", "height", "normal", "period", "turns", "start_dir", "ease", "draw"});
        FigureEightSpec s;
        s.center = c.req_vec(n, "center", "figure_eight");
        s.width = c.num(n, "width", s.width);
        s.height = c.num(n, "height", s.height);
        s.normal = c.vec(n, "normal", s.normal);
        s.period_s = c.num(n, "period", s.period_s);
        s.turns = c.num(n, "turns", s.turns);
        s.start_dir = c.vec(n, "start_dir", s.start_dir);
        s.ease = c.flag(n, "ease", false);
        b.figure_eight(s, c.flag(n, "draw", false));
      } else if (type == "polyline") {
        c.keys(n, "polyline", {"points", "speed", "draw"});
        b.polyline(c.points(n["points"], "polyline points"), c.req_num(n, "speed", "polyline"),
                   c.flag(n, "draw", true));
      } else if (type == "strokes") {
        c.keys(n, "strokes", {"strokes", "speed"});
        const auto s = n["strokes"];
        if (!s || !s.IsSequence() || s.size() == 0) c.fail(n, "strokes needs a non-empty 'strokes' list of polylines");
        std::vector<std::vector<Vector3d>> all;
        for (const auto& p : s) all.push_back(c.points(p, "stroke"));
        b.strokes(all, c.req_num(n, "speed", "strokes"));
      } else if (type == "spin") {
        c.keys(n, "spin", {"axis", "rate", "duration"});
        b.spin(c.req_vec(n, "axis", "spin"), c.req_num(n, "rate", "spin"), c.req_num(n, "duration", "spin"));
      } else if (type == "keyframes") {
        c.keys(n, "keyframes", {"csv", "keys"});
        std::vector<Keyframe> keys;
        if (n["csv"]) {
          std::filesystem::path p = n["csv"].as<std::string>();
          if (p.is_relative()) p = std::filesystem::path(base_dir) / p;
          keys = parse_keyframes_csv(read_text(p.string()), p.string());
        } else if (n["keys"] && n["keys"].IsSequence() && n["keys"].size() > 0) {
          for (const auto& k : n["keys"]) {
            c.keys(k, "keyframe", {"t", "tip", "axis", "roll", "quat", "buttons"});
            Keyframe kf;
            kf.t = c.req_num(k, "t", "keyframe");
            kf.pose = c.pose(k, keys.empty() ? b.end_pose() : keys.back().pose, "keyframe");
            if (k["buttons"]) kf.buttons = c.mask(k["buttons"], "buttons");
            if (!keys.empty() && kf.t <= keys.back().t) c.fail(k, "keyframe times must increase strictly");
            keys.push_back(kf);
          }
        } else {
          c.fail(n, "keyframes needs 'csv: FILE' or a non-empty 'keys' list");
        }
        relative(keys);
        b.keyframes(keys);
      } else if (type == "click") {
        c.keys(n, "click", {"buttons", "hold"});
        if (!n["buttons"]) c.fail(n, "click needs 'buttons'");
        b.click(c.mask(n["buttons"], "buttons"), c.num(n, "hold", 0.2));
      } else if (type == "buttons") {
        b.buttons(c.mask(n, "buttons"));
      } else {
        c.fail(item, "unknown segment type '" + type +
                         "' (known: hold, line, move, circle, figure_eight, polyline, strokes, spin, keyframes, click, "
                         "buttons)");
      }
    } catch (const YAML::Exception& e) {
      c.fail(n, e.msg);
    } catch (const std::invalid_argument& e) {
      const std::string msg = e.what();
      if (msg.rfind(name + ":", 0) == 0) throw;  // already located
      c.fail(n, msg);
    }
  }
  return b.build();
}

PenMotion PenMotion::load(const std::string& path) {
  const auto ext = std::filesystem::path(path).extension().string();
  if (ext == ".yaml" || ext == ".yml") {
    const std::string text = read_text(path);
    // A drawing session (fires/motion/session.hpp) plays as the motion it compiles to.
    if (Session::looks_like_session(text)) return compile_session(Session::parse_yaml(text, path)).motion;
    return parse_yaml(text, path, std::filesystem::path(path).parent_path().string());
  }
  if (ext == ".csv") return parse_csv(read_text(path), path);
  throw std::invalid_argument(path + ": unknown trajectory format (want .yaml, .yml or .csv)");
}

std::vector<std::string> PenMotion::builtin_names() {
  return {"static", "line", "circle", "figure-eight", "strokes", "spin", "tour"};
}

PenMotion PenMotion::builtin(const std::string& name) {
  // The workspace: 0.5 m in front of the left camera, pen tilted up toward the viewer.
  const Vector3d c(0, 0, 0.5);
  const Pose start = pose_from_axis(c, {0.2, -0.9, -0.4}, 0.0);
  MotionBuilder b(start);
  auto add = [&](const std::string& what) {
    if (what == "static") {
      b.hold(10);
    } else if (what == "line") {
      b.hold(0.5).line_to(c + Vector3d(0.1, 0, 0), 1.0, true).hold(0.3).line_to(c, 1.0, true).hold(0.5);
    } else if (what == "circle") {
      b.circle({.center = c, .radius = 0.05, .normal = {0, 0, 1}, .period_s = 2.0, .turns = 3, .ease = true}, true)
          .hold(0.5);
    } else if (what == "figure-eight") {
      b.figure_eight(
           {.center = c, .width = 0.15, .height = 0.08, .normal = {0, 0, 1}, .period_s = 4.0, .turns = 2, .ease = true},
           true)
          .hold(0.5);
    } else if (what == "strokes") {
      const double s = 0.04;
      b.strokes({{c + Vector3d(-s, -s, 0), c + Vector3d(s, -s, 0), c + Vector3d(s, s, 0), c + Vector3d(-s, s, 0),
                  c + Vector3d(-s, -s, 0)},
                 {c + Vector3d(-s, 0, 0.02), c + Vector3d(0, -s, 0.02), c + Vector3d(s, 0, 0.02)}},
                0.1)
          .hold(0.5);
    } else if (what == "spin") {
      b.hold(0.5).spin({0, -1, 0}, 1.0, 6.283185307179586).hold(0.5);
    }
  };
  if (name == "tour") {
    for (const auto& n : {"static", "line", "circle", "figure-eight", "strokes", "spin"}) {
      if (std::string(n) == "static")
        b.hold(1.0);
      else
        add(n);
    }
    return b.build();
  }
  const auto names = builtin_names();
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown built-in motion '" + name + "' (known: " + list + ", or a .yaml/.csv file)");
  }
  add(name);
  if (name != "static") b.loop(true);
  return b.build();
}

PenMotion PenMotion::from_spec(const std::string& spec) {
  const auto names = builtin_names();
  if (std::find(names.begin(), names.end(), spec) != names.end()) return builtin(spec);
  return load(spec);
}

}  // namespace fires::motion
