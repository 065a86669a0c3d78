// ISS work session: operations, undo/redo, session files.
#include "fires/geometry/iss/session.hpp"

#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>

#include "fires/geometry/iss/delete_curve.hpp"
#include "fires/geometry/iss/hole.hpp"
#include "fires/geometry/iss/mirror.hpp"
#include "fires/geometry/iss/select.hpp"
#include "fires/geometry/iss/sharpness.hpp"
#include "fires/geometry/polyline_mesh_io.hpp"
#include "network_edit.hpp"

namespace fires::geometry::iss {

using json = nlohmann::ordered_json;

const char* operation_name(const Operation& op) {
  static const char* names[] = {"insert", "hole", "mirror", "delete", "sharpness",
                                "glue",   "skin", "align",  "undo",   "redo"};
  return names[op.index()];
}

IssSession::IssSession(IssTolerances tolerances) : tolerances_(tolerances) {
  const auto bad = tolerances_.check();
  if (!bad.empty()) throw SessionError("session: " + bad);
}

IssSession::IssSession(PolylineMesh network, IssTolerances tolerances)
    : network_(std::move(network)), tolerances_(tolerances) {
  const auto bad = tolerances_.check();
  if (!bad.empty()) throw SessionError("session: " + bad);
}

void IssSession::set_history_limit(std::size_t limit) {
  history_limit_ = limit;
  while (history_limit_ > 0 && undo_.size() > history_limit_) undo_.pop_front();
}

namespace {

std::string count(std::size_t n, const char* what) { return std::to_string(n) + " " + what + (n == 1 ? "" : "s"); }

}  // namespace

OpOutcome IssSession::apply(const Operation& op) {
  OpOutcome out;
  out.op = operation_name(op);
  const IssTolerances& tol = tolerances_;
  try {
    PolylineMesh next;
    if (std::holds_alternative<UndoOp>(op)) {
      if (undo_.empty()) throw IssRejection(rules::kUndo, "there is nothing to undo.");
      redo_.push_back(std::move(network_));
      network_ = std::move(undo_.back());
      undo_.pop_back();
      ++revision_;
      out.applied = true;
      out.text = "undid the last operation";
      return out;
    }
    if (std::holds_alternative<RedoOp>(op)) {
      if (redo_.empty()) throw IssRejection(rules::kRedo, "there is nothing to redo.");
      undo_.push_back(std::move(network_));
      network_ = std::move(redo_.back());
      redo_.pop_back();
      ++revision_;
      out.applied = true;
      out.text = "redid the operation";
      return out;
    }
    if (const auto* o = std::get_if<InsertOp>(&op)) {
      auto r = insert_curve(network_, o->curve, tol, {o->snap});
      out.curve = r.curve;
      out.text =
          "inserted " + detail::curve_name(r.curve) +
          (r.boundary ? " as a boundary"
                      : ": " + count(r.crossings, "crossing") + ", " + count(r.face_splits, "face split") +
                            (r.closure_faces ? ", " + count(r.closure_faces, "face") + " closing the surface" : ""));
      next = std::move(r.mesh);
    } else if (const auto* o = std::get_if<HoleOp>(&op)) {
      auto r = create_hole(network_, o->curve, tol, {o->snap});
      out.curve = r.hole_curve;
      out.text = r.radials.empty()
                     ? "cut a hole across " + count(r.crossings, "crossing") + ", " + count(r.faces_removed, "face") +
                           " removed"
                     : "cut a hole in face " + std::to_string(r.face) + " with " + count(r.radials.size(), "new curve");
      next = std::move(r.mesh);
    } else if (const auto* o = std::get_if<MirrorOp>(&op)) {
      auto r = mirror(network_, o->curve, tol, {o->snap});
      out.curve = r.insert.curve;
      out.text = "mirrored into closed " + detail::curve_name(r.insert.curve);
      next = std::move(r.insert.mesh);
    } else if (const auto* o = std::get_if<DeleteOp>(&op)) {
      const auto sel = select_curve(network_, o->near, tol);
      auto r = delete_curve(network_, sel.curve);
      out.curve = sel.curve;
      out.text = "deleted " + detail::curve_name(sel.curve) + " (" + count(r.edges_removed, "edge") + ", " +
                 count(r.faces_merged, "face merge") + ")";
      next = std::move(r.mesh);
    } else if (const auto* o = std::get_if<SharpnessOp>(&op)) {
      const auto sel = select_curve(network_, o->near, tol);
      next = set_curve_sharpness(network_, sel.curve, o->value);
      out.curve = sel.curve;
      std::ostringstream s;
      s << "set the sharpness of " << detail::curve_name(sel.curve) << " to " << o->value;
      out.text = s.str();
    } else if (const auto* o = std::get_if<GlueOp>(&op)) {
      auto r = glue_borders(network_, o->input, tol, {o->snap});
      out.curve = r.c1;
      out.text = "glued two borders with " + detail::curve_name(r.c1) + " and " + detail::curve_name(r.c2) +
                 (r.flipped ? " (the second surface was turned over)" : "");
      next = std::move(r.mesh);
    } else if (const auto* o = std::get_if<SkinOp>(&op)) {
      auto r = skin(network_, o->input, tol);
      out.text = "skinned " + count(r.profiles.size(), "profile") + " into " + count(r.faces, "face");
      next = std::move(r.mesh);
    } else if (const auto* o = std::get_if<AlignOp>(&op)) {
      const auto sel = select_curve(network_, o->reference_near, tol);
      auto r = align_network(network_, sel.curve, o->points, tol);
      out.curve = sel.curve;
      std::ostringstream s;
      s.precision(3);
      s << "aligned on " << detail::curve_name(sel.curve) << ": " << r.rms * 1000 << " mm RMS (PCA alone "
        << r.pca_rms * 1000 << " mm)";
      out.text = s.str();
      next = std::move(r.mesh);
      r.mesh = PolylineMesh{};
      out.alignment = std::move(r);
    }
    undo_.push_back(std::move(network_));
    while (history_limit_ > 0 && undo_.size() > history_limit_) undo_.pop_front();
    redo_.clear();
    network_ = std::move(next);
    ++revision_;
    out.applied = true;
  } catch (const IssRejection& e) {
    out.applied = false;
    out.rule = e.rule();
    out.text = e.what();
  } catch (const std::exception& e) {
    // A tool bug (invariant broken in a helper); the network stays as it was.
    out.applied = false;
    out.rule = rules::kInternal;
    out.text = std::string(out.op) + " failed internally (" + e.what() + "); the operation was not applied.";
  }
  return out;
}

// ---- session files ---------------------------------------------------------------------------

namespace {

json vec(const Eigen::Vector3d& p) { return json::array({p.x(), p.y(), p.z()}); }

json tolerances_json(const IssTolerances& t) {
  json j;
  j["intersect"] = t.intersect;
  j["snap"] = t.snap;
  j["snap_mode"] = t.snap_mode;
  j["merge"] = t.merge;
  j["spacing"] = t.spacing;
  j["span"] = t.span;
  j["corner_angle"] = t.corner_angle;
  j["corner_arm"] = t.corner_arm;
  j["max_contact"] = t.max_contact;
  j["select"] = t.select;
  j["closure_flatness"] = t.closure_flatness;
  j["closure_ratio"] = t.closure_ratio;
  j["align_max_rms"] = t.align_max_rms;
  return j;
}

json network_json(const PolylineMesh& m) {
  json n;
  n["next_curve_id"] = m.next_curve_id();
  json curves = json::array();
  for (const auto& [id, info] : m.curves())
    curves.push_back({{"id", id},
                      {"sharpness", static_cast<double>(info.sharpness)},
                      {"kind", info.kind == CurveKind::kGenerated ? "generated" : "drawn"}});
  n["curves"] = std::move(curves);
  json vs = json::array();
  for (const auto& v : m.vertices()) vs.push_back({{"p", vec(v.position)}, {"corner", v.corner}});
  n["vertices"] = std::move(vs);
  json es = json::array();
  for (EdgeIndex e = 0; e < m.n_edges(); ++e) {
    const auto& ed = m.edge(e);
    const auto& pl = m.edge_polyline(e);
    json pts = json::array();
    for (const auto& p : pl.points) pts.push_back(vec(p));
    es.push_back({{"v", {ed.vertices[0], ed.vertices[1]}},
                  {"curve", ed.curve},
                  {"points", std::move(pts)},
                  {"params", pl.params}});
  }
  n["edges"] = std::move(es);
  json fs = json::array();
  for (const auto& f : m.faces()) {
    json loop = json::array();
    for (const auto& fe : f.edges)
      loop.push_back(fe.reversed ? -static_cast<long>(fe.edge) - 1 : static_cast<long>(fe.edge));
    fs.push_back(std::move(loop));
  }
  n["faces"] = std::move(fs);
  return n;
}

// Typed access with "FILE: field ..." errors.
struct Reader {
  std::string source;
  [[noreturn]] void fail(const std::string& what) const { throw SessionError(source + ": " + what); }
  const json& get(const json& obj, const char* key, const std::string& where) const {
    if (!obj.is_object() || !obj.contains(key)) fail(where + " has no '" + key + "' field.");
    return obj.at(key);
  }
  double number(const json& v, const std::string& where) const {
    if (!v.is_number()) fail(where + " must be a number.");
    return v.get<double>();
  }
  std::uint64_t index(const json& v, const std::string& where) const {
    if (!v.is_number_integer() || v.get<long long>() < 0) fail(where + " must be a non-negative integer.");
    return v.get<std::uint64_t>();
  }
  Eigen::Vector3d point(const json& v, const std::string& where) const {
    if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
      fail(where + " must be a point [x, y, z].");
    return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
  }
  const json& array(const json& v, const std::string& where) const {
    if (!v.is_array()) fail(where + " must be a list.");
    return v;
  }
};

IssTolerances read_tolerances(const Reader& r, const json& j) {
  IssTolerances t;
  if (!j.is_object()) r.fail("'tolerances' must be an object.");
  auto num = [&](const char* key, double& field) {
    if (j.contains(key)) field = r.number(j.at(key), std::string("tolerances.") + key);
  };
  num("intersect", t.intersect);
  num("snap", t.snap);
  num("merge", t.merge);
  num("spacing", t.spacing);
  num("span", t.span);
  num("corner_angle", t.corner_angle);
  num("corner_arm", t.corner_arm);
  num("max_contact", t.max_contact);
  num("select", t.select);
  num("closure_flatness", t.closure_flatness);
  num("closure_ratio", t.closure_ratio);
  num("align_max_rms", t.align_max_rms);
  if (j.contains("snap_mode")) {
    if (!j.at("snap_mode").is_boolean()) r.fail("tolerances.snap_mode must be true or false.");
    t.snap_mode = j.at("snap_mode").get<bool>();
  }
  const auto bad = t.check();
  if (!bad.empty()) r.fail(bad);
  return t;
}

PolylineMesh read_network(const Reader& r, const json& n) {
  if (!n.is_object()) r.fail("'network' must be an object.");
  std::map<CurveId, CurveInfo> curves;
  const auto& cs = r.array(r.get(n, "curves", "network"), "network.curves");
  for (std::size_t i = 0; i < cs.size(); ++i) {
    const std::string w = "network.curves[" + std::to_string(i) + "]";
    const CurveId id = r.index(r.get(cs[i], "id", w), w + ".id");
    CurveInfo info;
    info.sharpness = static_cast<float>(r.number(r.get(cs[i], "sharpness", w), w + ".sharpness"));
    const auto& kind = r.get(cs[i], "kind", w);
    if (kind == "drawn")
      info.kind = CurveKind::kDrawn;
    else if (kind == "generated")
      info.kind = CurveKind::kGenerated;
    else
      r.fail(w + ".kind must be \"drawn\" or \"generated\".");
    if (!curves.emplace(id, info).second) r.fail(w + " repeats curve id " + std::to_string(id) + ".");
  }
  std::vector<PolylineMeshVertex> vertices;
  const auto& vs = r.array(r.get(n, "vertices", "network"), "network.vertices");
  for (std::size_t i = 0; i < vs.size(); ++i) {
    const std::string w = "network.vertices[" + std::to_string(i) + "]";
    PolylineMeshVertex v;
    v.position = r.point(r.get(vs[i], "p", w), w + ".p");
    const auto& c = r.get(vs[i], "corner", w);
    if (!c.is_boolean()) r.fail(w + ".corner must be true or false.");
    v.corner = c.get<bool>();
    vertices.push_back(std::move(v));
  }
  std::vector<PolylineMeshEdge> edges;
  std::vector<Polyline> polylines;
  const auto& es = r.array(r.get(n, "edges", "network"), "network.edges");
  for (std::size_t i = 0; i < es.size(); ++i) {
    const std::string w = "network.edges[" + std::to_string(i) + "]";
    const auto& v = r.get(es[i], "v", w);
    if (!v.is_array() || v.size() != 2) r.fail(w + ".v must be a pair of vertex indices.");
    PolylineMeshEdge e;
    e.vertices = {static_cast<VertexIndex>(r.index(v[0], w + ".v")), static_cast<VertexIndex>(r.index(v[1], w + ".v"))};
    e.curve = r.index(r.get(es[i], "curve", w), w + ".curve");
    Polyline p;
    const auto& pts = r.array(r.get(es[i], "points", w), w + ".points");
    for (std::size_t k = 0; k < pts.size(); ++k)
      p.points.push_back(r.point(pts[k], w + ".points[" + std::to_string(k) + "]"));
    const auto& ts = r.array(r.get(es[i], "params", w), w + ".params");
    for (std::size_t k = 0; k < ts.size(); ++k) p.params.push_back(r.number(ts[k], w + ".params"));
    e.polyline = static_cast<PolylineIndex>(polylines.size());
    polylines.push_back(std::move(p));
    edges.push_back(e);
  }
  std::vector<PolylineMeshFace> faces;
  const auto& fs = r.array(r.get(n, "faces", "network"), "network.faces");
  for (std::size_t i = 0; i < fs.size(); ++i) {
    const std::string w = "network.faces[" + std::to_string(i) + "]";
    PolylineMeshFace f;
    for (const auto& x : r.array(fs[i], w)) {
      if (!x.is_number_integer()) r.fail(w + " must list edge entries (integers).");
      const long long k = x.get<long long>();
      const long long idx = k >= 0 ? k : -k - 1;
      if (idx >= static_cast<long long>(edges.size()))
        r.fail(w + " names edge " + std::to_string(idx) + ", which does not exist.");
      f.edges.push_back(FaceEdge{static_cast<EdgeIndex>(idx), k < 0});
    }
    faces.push_back(std::move(f));
  }
  const CurveId next = r.index(r.get(n, "next_curve_id", "network"), "network.next_curve_id");
  for (const auto& e : edges)
    if (e.polyline >= polylines.size()) r.fail("an edge has no polyline.");
  PolylineMesh m = PolylineMesh::from_parts(std::move(vertices), std::move(edges), std::move(polylines),
                                            std::move(faces), std::move(curves), next);
  const auto check = m.validate();
  if (!check.ok) r.fail("the network is not a valid polyline mesh: " + check.message);
  return m;
}

}  // namespace

std::string IssSession::to_json() const {
  json j;
  j["format"] = "fires-iss-session";
  j["version"] = kSessionFormatVersion;
  j["tolerances"] = tolerances_json(tolerances_);
  j["network"] = network_json(network_);
  return j.dump(1) + "\n";
}

IssSession IssSession::from_json(const std::string& text, const std::string& source) {
  const Reader r{source};
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    r.fail(std::string("not a JSON session file (") + e.what() + ").");
  }
  if (!j.is_object() || !j.contains("format") || j.at("format") != "fires-iss-session")
    r.fail("not a FIRES ISS session file (the 'format' field is not \"fires-iss-session\").");
  const auto& v = r.get(j, "version", "the file");
  if (!v.is_number_integer()) r.fail("the 'version' field must be an integer.");
  const long long version = v.get<long long>();
  if (version > kSessionFormatVersion)
    r.fail("session format version " + std::to_string(version) + " is newer than this program reads (" +
           std::to_string(kSessionFormatVersion) + "); update FIRES.");
  if (version < 1) r.fail("session format version " + std::to_string(version) + " is not valid.");
  const IssTolerances tol = j.contains("tolerances") ? read_tolerances(r, j.at("tolerances")) : IssTolerances{};
  PolylineMesh network = read_network(r, r.get(j, "network", "the file"));
  return IssSession(std::move(network), tol);
}

void IssSession::save(const std::string& path) const {
  try {
    write_text_atomically(path, to_json());
  } catch (const PolylineMeshFormatError& e) {
    throw SessionError(e.what());
  }
}

IssSession IssSession::load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SessionError(path + ": cannot open the session file (no such file or not readable).");
  std::stringstream s;
  s << in.rdbuf();
  if (s.str().empty()) throw SessionError(path + ": the session file is empty.");
  return from_json(s.str(), path);
}

}  // namespace fires::geometry::iss
