// fires-iss script parsing (YAML via yaml-cpp, line numbers from its marks).
#include "script.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace fires::iss_tool {

namespace fs = std::filesystem;
using namespace fires::geometry::iss;
using Eigen::Vector3d;

namespace {

struct Context {
  std::string path;
  std::string folder;
  [[noreturn]] void fail(const YAML::Node& at, const std::string& what) const {
    const int line = at.IsDefined() ? at.Mark().line + 1 : 0;
    throw ScriptError(path + ":" + std::to_string(line > 0 ? line : 1) + ": " + what);
  }
};

double number(const Context& c, const YAML::Node& n, const std::string& what) {
  if (!n.IsScalar()) c.fail(n, what + " must be a number.");
  try {
    const double v = n.as<double>();
    if (!std::isfinite(v)) c.fail(n, what + " must be a finite number.");
    return v;
  } catch (const YAML::Exception&) {
    c.fail(n, what + " must be a number, not '" + n.Scalar() + "'.");
  }
}

bool boolean(const Context& c, const YAML::Node& n, const std::string& what) {
  if (!n.IsScalar()) c.fail(n, what + " must be true or false.");
  try {
    return n.as<bool>();
  } catch (const YAML::Exception&) {
    c.fail(n, what + " must be true or false, not '" + n.Scalar() + "'.");
  }
}

Vector3d point(const Context& c, const YAML::Node& n, const std::string& what) {
  if (!n.IsSequence() || n.size() != 3) c.fail(n, what + " must be a point [x, y, z] (metres).");
  return {number(c, n[0], what + " x"), number(c, n[1], what + " y"), number(c, n[2], what + " z")};
}

Points read_csv(const Context& c, const YAML::Node& at, const std::string& name) {
  const fs::path file = fs::path(name).is_absolute() ? fs::path(name) : fs::path(c.folder) / name;
  std::ifstream in(file);
  if (!in) c.fail(at, "cannot read curve file '" + file.string() + "' (no such file or not readable).");
  Points pts;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    for (auto& ch : line)
      if (ch == ',' || ch == ';' || ch == '\t') ch = ' ';
    std::istringstream s(line);
    std::vector<double> v;
    std::string tok;
    bool numeric = true;
    while (s >> tok) {
      try {
        std::size_t used = 0;
        const double x = std::stod(tok, &used);
        if (used != tok.size() || !std::isfinite(x)) numeric = false;
        v.push_back(x);
      } catch (const std::exception&) {
        numeric = false;
      }
    }
    if (v.empty() && numeric) continue;                    // blank line
    if (!numeric && pts.empty() && lineno == 1) continue;  // a header line
    if (!numeric || v.size() != 3)
      throw ScriptError(file.string() + ":" + std::to_string(lineno) + ": expected three numbers x, y, z (metres).");
    pts.push_back({v[0], v[1], v[2]});
  }
  if (pts.size() < 2) throw ScriptError(file.string() + ":1: a curve file needs at least two points.");
  return pts;
}

Points points_of(const Context& c, const YAML::Node& n, const std::string& what) {
  if (!n.IsSequence()) c.fail(n, what + " must be a list of points [x, y, z].");
  Points pts;
  for (std::size_t i = 0; i < n.size(); ++i) pts.push_back(point(c, n[i], what + " point " + std::to_string(i + 1)));
  if (pts.size() < 2) c.fail(n, what + " needs at least two points.");
  return pts;
}

void check_keys(const Context& c, const YAML::Node& m, const std::set<std::string>& allowed, const std::string& what) {
  for (auto it = m.begin(); it != m.end(); ++it) {
    const std::string key = it->first.as<std::string>();
    if (!allowed.count(key)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      c.fail(it->first, what + " has an unknown field '" + key + "' (known: " + list + ").");
    }
  }
}

// A curve inside a list: a list of points, or {points: ..., sharp, closed} / {file: ..., sharp, closed}.
CurveInput curve_item(const Context& c, const YAML::Node& n, const std::string& what) {
  if (n.IsSequence()) return CurveInput(points_of(c, n, what));
  if (!n.IsMap()) c.fail(n, what + " must be a list of points or a map with 'points' or 'file'.");
  check_keys(c, n, {"points", "file", "sharp", "closed"}, what);
  CurveInput in;
  if (n["points"] && n["file"]) c.fail(n, what + " has both 'points' and 'file'.");
  if (n["points"])
    in.points = points_of(c, n["points"], what);
  else if (n["file"])
    in.points = read_csv(c, n["file"], n["file"].as<std::string>());
  else
    c.fail(n, what + " needs 'points' or 'file'.");
  if (n["sharp"]) in.sharp = boolean(c, n["sharp"], what + " 'sharp'");
  if (n["closed"]) in.closed = boolean(c, n["closed"], what + " 'closed'");
  return in;
}

// The curve of an operation entry itself: its `points` or `file`, `sharp`, `closed`.
CurveInput entry_curve(const Context& c, const YAML::Node& e, const std::string& what) {
  if (e["points"] && e["file"]) c.fail(e, what + " has both 'points' and 'file'.");
  CurveInput in;
  if (e["points"])
    in.points = points_of(c, e["points"], what + " 'points'");
  else if (e["file"])
    in.points = read_csv(c, e["file"], e["file"].as<std::string>());
  else
    c.fail(e, what + " needs the curve as 'points' or 'file'.");
  if (e["sharp"]) in.sharp = boolean(c, e["sharp"], what + " 'sharp'");
  if (e["closed"]) in.closed = boolean(c, e["closed"], what + " 'closed'");
  return in;
}

std::optional<bool> snap_of(const Context& c, const YAML::Node& e, const std::string& what) {
  if (!e["snap"]) return std::nullopt;
  return boolean(c, e["snap"], what + " 'snap'");
}

std::vector<CurveInput> curve_list(const Context& c, const YAML::Node& n, const std::string& what) {
  if (!n.IsSequence()) c.fail(n, what + " must be a list of curves.");
  std::vector<CurveInput> out;
  for (std::size_t i = 0; i < n.size(); ++i) out.push_back(curve_item(c, n[i], what + " " + std::to_string(i + 1)));
  return out;
}

YAML::Node required(const Context& c, const YAML::Node& e, const char* key, const std::string& what) {
  if (!e[key]) c.fail(e, what + " needs '" + key + "'.");
  return e[key];
}

Operation parse_operation(const Context& c, const YAML::Node& e, std::size_t index) {
  const std::string at = "operation " + std::to_string(index + 1);
  if (!e.IsMap()) c.fail(e, at + " must be a map with an 'op' field.");
  if (!e["op"] || !e["op"].IsScalar())
    c.fail(e, at + " needs 'op: insert|hole|mirror|delete|sharpness|glue|skin|align|undo|redo'.");
  const std::string op = e["op"].Scalar();
  const std::string what = at + " (" + op + ")";
  if (op == "insert" || op == "hole" || op == "mirror") {
    check_keys(c, e, {"op", "points", "file", "sharp", "closed", "snap"}, what);
    const CurveInput curve = entry_curve(c, e, what);
    if (op == "insert") return InsertOp{curve, snap_of(c, e, what)};
    if (op == "hole") return HoleOp{curve, snap_of(c, e, what)};
    return MirrorOp{curve, snap_of(c, e, what)};
  }
  if (op == "delete") {
    check_keys(c, e, {"op", "near"}, what);
    return DeleteOp{point(c, required(c, e, "near", what), what + " 'near'")};
  }
  if (op == "sharpness") {
    check_keys(c, e, {"op", "near", "value"}, what);
    SharpnessOp s;
    s.near = point(c, required(c, e, "near", what), what + " 'near'");
    s.value = e["value"] ? number(c, e["value"], what + " 'value'") : 1.0;
    return s;
  }
  if (op == "glue") {
    check_keys(c, e, {"op", "curves", "halves", "snap"}, what);
    const auto curves = curve_list(c, required(c, e, "curves", what), what + " curve");
    if (curves.size() != 2) c.fail(e["curves"], what + " needs exactly two curves [C1, C2].");
    const auto& h = required(c, e, "halves", what);
    if (!h.IsSequence() || h.size() != 2) c.fail(h, what + " 'halves' must be two points [[x,y,z], [x,y,z]].");
    GlueOp g;
    g.input.c1 = curves[0];
    g.input.c2 = curves[1];
    g.input.halves = {point(c, h[0], what + " half 1"), point(c, h[1], what + " half 2")};
    g.snap = snap_of(c, e, what);
    return g;
  }
  if (op == "skin") {
    check_keys(c, e, {"op", "profiles", "spines"}, what);
    SkinOp s;
    s.input.profiles = curve_list(c, required(c, e, "profiles", what), what + " profile");
    const auto spines = curve_list(c, required(c, e, "spines", what), what + " spine");
    if (spines.size() != 2) c.fail(e["spines"], what + " needs exactly two spines.");
    s.input.spines = {spines[0], spines[1]};
    return s;
  }
  if (op == "align") {
    check_keys(c, e, {"op", "reference_near", "points", "file"}, what);
    AlignOp a;
    a.reference_near = point(c, required(c, e, "reference_near", what), what + " 'reference_near'");
    a.points = entry_curve(c, e, what).points;
    return a;
  }
  if (op == "undo" || op == "redo") {
    check_keys(c, e, {"op"}, what);
    if (op == "undo") return UndoOp{};
    return RedoOp{};
  }
  c.fail(e["op"], at + " has an unknown op '" + op +
                      "' (insert, hole, mirror, delete, sharpness, glue, skin, align, undo, redo).");
}

}  // namespace

Script read_script(const std::string& path) {
  Context c{path, fs::path(path).has_parent_path() ? fs::path(path).parent_path().string() : std::string(".")};
  std::ifstream in(path);
  if (!in) throw ScriptError(path + ":1: cannot read the script (no such file or not readable).");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::ParserException& e) {
    throw ScriptError(path + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML (" + e.msg + ").");
  } catch (const YAML::Exception& e) {
    throw ScriptError(path + ":1: cannot read the script (" + std::string(e.what()) + ").");
  }
  if (!root.IsMap())
    throw ScriptError(path + ":1: a script is a map with 'operations' (and optionally 'tolerance', 'snap').");
  check_keys(c, root, {"tolerance", "snap", "operations"}, "the script");
  Script s;
  if (root["tolerance"]) {
    const auto& t = root["tolerance"];
    s.tolerance_line = t.Mark().line + 1;
    if (!t.IsMap()) c.fail(t, "'tolerance' must be a map such as {intersect: 0.008, snap: 0.008} (metres).");
    for (auto it = t.begin(); it != t.end(); ++it)
      s.tolerance.push_back({it->first.as<std::string>(),
                             number(c, it->second, "tolerance '" + it->first.as<std::string>() + "'"),
                             it->first.Mark().line + 1});
  }
  if (root["snap"]) s.snap = boolean(c, root["snap"], "'snap'");
  const auto& ops = root["operations"];
  if (!ops) c.fail(root, "the script has no 'operations' list.");
  if (!ops.IsSequence()) c.fail(ops, "'operations' must be a list.");
  for (std::size_t i = 0; i < ops.size(); ++i)
    s.operations.push_back({parse_operation(c, ops[i], i), ops[i].Mark().line + 1});
  return s;
}

IssTolerances apply_tolerances(const Script& script, IssTolerances t, const std::string& path) {
  for (const auto& [key, v, line] : script.tolerance) {
    const std::string where = path + ":" + std::to_string(line) + ": ";
    if (key == "intersect")
      t.intersect = v;
    else if (key == "snap")
      t.snap = v;
    else if (key == "merge")
      t.merge = v;
    else if (key == "spacing")
      t.spacing = v;
    else if (key == "span")
      t.span = v;
    else if (key == "corner_angle")
      t.corner_angle = v;
    else if (key == "corner_arm")
      t.corner_arm = v;
    else if (key == "max_contact")
      t.max_contact = v;
    else if (key == "select")
      t.select = v;
    else if (key == "closure_flatness")
      t.closure_flatness = v;
    else if (key == "closure_ratio")
      t.closure_ratio = v;
    else if (key == "align_max_rms")
      t.align_max_rms = v;
    else
      throw ScriptError(where + "unknown tolerance '" + key +
                        "' (intersect, snap, merge, spacing, span, corner_angle, corner_arm, max_contact, select, "
                        "closure_flatness, closure_ratio, align_max_rms).");
  }
  if (script.snap) t.snap_mode = *script.snap;
  const auto bad = t.check();
  if (!bad.empty()) throw ScriptError(path + ":" + std::to_string(script.tolerance_line) + ": " + bad);
  return t;
}

}  // namespace fires::iss_tool
