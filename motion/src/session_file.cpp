// Session files (docs/sessions.md): YAML → Session, with FILE:LINE errors.
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "fires/motion/session.hpp"
#include "fires/yaml/file_context.hpp"

namespace fires::motion {

using Eigen::Vector3d;

namespace {

struct Ctx : fires::yaml::FileContext {
  using FileContext::FileContext;
  using FileContext::num;
  double num(const YAML::Node& map, const char* key, double def) const {
    const auto n = map[key];
    return n ? num(n, key) : def;
  }
  Vector3d vec(const YAML::Node& n, const std::string& what) const {
    if (!n.IsSequence() || n.size() != 3) fail(n, what + " must be a list of 3 numbers [x, y, z]");
    return {num(n[0], what), num(n[1], what), num(n[2], what)};
  }
  std::array<double, 2> pair(const YAML::Node& n, const std::string& what) const {
    if (!n.IsSequence() || n.size() != 2) fail(n, what + " must be a list of 2 numbers [low, high]");
    const std::array<double, 2> v{num(n[0], what), num(n[1], what)};
    if (!(v[0] <= v[1])) fail(n, what + " must have low ≤ high");
    return v;
  }
  std::string str(const YAML::Node& n, const std::string& what) const {
    if (!n.IsScalar()) fail(n, what + " must be a string");
    return n.Scalar();
  }
  std::vector<PenAction> actions(const YAML::Node& n, const std::string& what) const {
    std::vector<PenAction> out;
    if (!n) return out;
    if (!n.IsSequence()) fail(n, what + " must be a list of pen actions");
    for (const auto& a : n) {
      const std::string name = str(a, what);
      bool found = false;
      for (auto act : {PenAction::NextTool, PenAction::PrevTool, PenAction::Confirm, PenAction::CancelOrUndo,
                       PenAction::Redo, PenAction::MarkSharp}) {
        if (name == pen_action_name(act)) out.push_back(act), found = true;
      }
      if (!found)
        fail(a, what + ": unknown pen action '" + name +
                    "' (docs/interaction.md: next_tool, prev_tool, confirm, cancel_or_undo, redo, mark_sharp)");
    }
    return out;
  }
};

std::shared_ptr<const TruthShape> parse_bottle(const Ctx& c, const YAML::Node& o) {
  c.keys(o, "object", {"shape", "center", "axis", "profile", "enclosed_heights", "handle"});
  for (const char* k : {"center", "profile", "enclosed_heights"})
    if (!o[k]) c.fail(o, std::string("bottle needs '") + k + "'");
  BottleSpec b;
  b.base = c.vec(o["center"], "center");
  if (o["axis"]) b.axis = c.vec(o["axis"], "axis");
  const auto prof = o["profile"];
  if (!prof.IsSequence() || prof.size() < 2) c.fail(prof, "profile must be a list of ≥ 2 [height, radius] knots");
  for (const auto& k : prof) {
    if (!k.IsSequence() || k.size() != 2) c.fail(k, "a profile knot is [height, radius]");
    b.profile.push_back({c.num(k[0], "profile height"), c.num(k[1], "profile radius")});
  }
  const auto eh = c.pair(o["enclosed_heights"], "enclosed_heights");
  b.enclosed_heights = {eh[0], eh[1]};
  if (const auto hd = o["handle"]) {
    c.keys(hd, "handle", {"direction", "height", "offset", "radius", "tube_radius"});
    for (const char* k : {"height", "offset", "radius", "tube_radius"})
      if (!hd[k]) c.fail(hd, std::string("handle needs '") + k + "'");
    b.handle = true;
    if (hd["direction"]) b.handle_direction = c.vec(hd["direction"], "direction");
    b.handle_height = c.num(hd["height"], "height");
    b.handle_offset = c.num(hd["offset"], "offset");
    b.handle_radius = c.num(hd["radius"], "radius");
    b.tube_radius = c.num(hd["tube_radius"], "tube_radius");
  }
  try {
    return make_bottle(b);
  } catch (const std::invalid_argument& e) {
    c.fail(o, e.what());
  }
}

std::shared_ptr<const TruthShape> parse_object(const Ctx& c, const YAML::Node& o) {
  if (!o.IsMap()) c.fail(o, "object must be a mapping");
  if (!o["shape"]) c.fail(o, "object needs 'shape' (rounded_box or bottle)");
  const std::string shape = c.str(o["shape"], "shape");
  if (shape == "bottle") return parse_bottle(c, o);
  if (shape != "rounded_box") c.fail(o["shape"], "unknown object shape '" + shape + "' (known: rounded_box, bottle)");
  c.keys(o, "object", {"shape", "center", "half_extents", "radius", "enclosed_normal", "enclosed_offset"});
  for (const char* k : {"center", "half_extents", "radius", "enclosed_normal"})
    if (!o[k]) c.fail(o, std::string("rounded_box needs '") + k + "'");
  try {
    return make_rounded_box(c.vec(o["center"], "center"), c.vec(o["half_extents"], "half_extents"),
                            c.num(o["radius"], "radius"), c.vec(o["enclosed_normal"], "enclosed_normal"),
                            c.num(o, "enclosed_offset", 0.0));
  } catch (const std::invalid_argument& e) {
    c.fail(o, e.what());
  }
}

}  // namespace

bool Session::looks_like_session(const std::string& text) {
  try {
    const YAML::Node root = YAML::Load(text);
    return root.IsMap() && root["session"];
  } catch (const YAML::Exception&) {
    return false;
  }
}

Session Session::parse_yaml(const std::string& text, const std::string& name) {
  const Ctx c(name);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(name + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  c.keys(root, "a session file",
         {"session", "description", "seed", "stroke_budget", "object", "hand", "start_tip", "lead_in", "lead_out",
          "strokes"});
  Session s;
  if (!root["session"]) c.fail(root, "a session file needs 'session' (its name)");
  s.name = c.str(root["session"], "session");
  if (root["description"]) s.description = c.str(root["description"], "description");
  if (root["seed"]) {
    const double v = c.num(root["seed"], "seed");
    if (v < 0 || v != std::floor(v)) c.fail(root["seed"], "seed must be a non-negative integer");
    s.seed = static_cast<std::uint64_t>(v);
  }
  if (!root["stroke_budget"]) c.fail(root, "a session file states its 'stroke_budget' (the number of strokes)");
  s.stroke_budget = static_cast<int>(c.num(root["stroke_budget"], "stroke_budget"));
  if (!root["object"]) c.fail(root, "a session file needs 'object' (the ground truth)");
  s.truth = parse_object(c, root["object"]);
  const Vector3d center = c.vec(root["object"]["center"], "center");
  if (const auto h = root["hand"]) {
    c.keys(h, "hand", {"axis", "wobble", "tremor_rms", "tremor_hz", "end_offset", "speed", "lift", "dwell", "hover"});
    HandModel& m = s.hand;
    if (h["axis"]) m.axis = c.vec(h["axis"], "axis");
    if (m.axis.norm() < 1e-9) c.fail(h["axis"], "hand axis must not be zero");
    m.wobble = c.num(h, "wobble", m.wobble);
    m.tremor_rms = c.num(h, "tremor_rms", m.tremor_rms);
    if (h["tremor_hz"]) m.tremor_hz = c.pair(h["tremor_hz"], "tremor_hz");
    if (h["end_offset"]) m.end_offset = c.pair(h["end_offset"], "end_offset");
    m.speed = c.num(h, "speed", m.speed);
    m.lift = c.num(h, "lift", m.lift);
    m.dwell = c.num(h, "dwell", m.dwell);
    m.hover = c.num(h, "hover", m.hover);
    if (m.tremor_rms < 0 || m.speed <= 0 || m.lift <= 0 || m.dwell < 0 || m.hover < 0 || m.end_offset[0] < 0 ||
        m.tremor_hz[0] <= 0)
      c.fail(h, "hand: tremor_rms, end_offset, dwell, hover must be ≥ 0 and speed, lift, tremor_hz > 0");
  }
  if (root["start_tip"]) s.start_tip = c.vec(root["start_tip"], "start_tip");
  s.lead_in = c.num(root, "lead_in", s.lead_in);
  s.lead_out = c.num(root, "lead_out", s.lead_out);
  if (s.lead_in < 0 || s.lead_out < 0) c.fail(root, "lead_in and lead_out must be ≥ 0 s");
  const auto strokes = root["strokes"];
  if (!strokes || !strokes.IsSequence() || strokes.size() == 0)
    c.fail(root, "a session file needs a list of 'strokes'");
  for (const auto& n : strokes) {
    c.keys(n, "a stroke", {"name", "closed", "through", "before", "during", "after", "tool", "tap"});
    SessionStroke st;
    st.name = n["name"] ? c.str(n["name"], "name") : "stroke " + std::to_string(s.strokes.size() + 1);
    if (n["closed"]) {
      try {
        st.closed = n["closed"].as<bool>();
      } catch (const YAML::Exception&) {
        c.fail(n["closed"], "closed must be true or false");
      }
    }
    const auto th = n["through"];
    if (!th || !th.IsSequence() || th.size() < 2) c.fail(n, "stroke '" + st.name + "' needs 'through': ≥ 2 waypoints");
    for (const auto& p : th) st.through.push_back(center + c.vec(p, "waypoint"));
    st.before = c.actions(n["before"], "before");
    st.during = c.actions(n["during"], "during");
    st.after = c.actions(n["after"], "after");
    if (n["tool"]) {
      const std::string t = c.str(n["tool"], "tool");
      for (int k = static_cast<int>(PenTool::Insert); k <= static_cast<int>(PenTool::Navigate); ++k)
        if (t == pen_tool_name(static_cast<PenTool>(k))) st.tool = static_cast<PenTool>(k);
      if (!st.tool)
        c.fail(n["tool"], "unknown tool '" + t +
                              "' (docs/interaction.md: insert, hole, glue, skin, mirror, align, delete, sharpness, "
                              "select, navigate)");
    }
    if (n["tap"]) {
      try {
        st.tap = n["tap"].as<bool>();
      } catch (const YAML::Exception&) {
        c.fail(n["tap"], "tap must be true or false");
      }
      if (st.tap && (st.closed || !st.during.empty()))
        c.fail(n["tap"], "a tap is a short open flick: no 'closed', no 'during' actions");
    }
    s.strokes.push_back(std::move(st));
  }
  if (static_cast<int>(s.strokes.size()) != s.stroke_budget)
    c.fail(root["stroke_budget"], "the session lists " + std::to_string(s.strokes.size()) +
                                      " strokes but states a stroke_budget of " + std::to_string(s.stroke_budget));
  return s;
}

Session Session::load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot read the session file (" + std::strerror(errno) + ")");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_yaml(ss.str(), path);
}

}  // namespace fires::motion
