// The polyline mesh of thesis §3.3: element storage, back-references, validation, statistics.
#include "fires/geometry/polyline_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>
#include <sstream>

namespace fires::geometry {

namespace {

std::string str(double x) {
  std::ostringstream s;
  s.precision(6);
  s << x;
  return s.str();
}

// Index map after erasing the marked entries: old index -> new index (kNoIndex when erased).
std::vector<std::uint32_t> erase_map(std::size_t n, const std::vector<std::uint32_t>& erased) {
  std::vector<std::uint32_t> map(n, 0);
  std::vector<char> gone(n, 0);
  for (auto i : erased) gone.at(i) = 1;
  std::uint32_t next = 0;
  for (std::size_t i = 0; i < n; ++i) map[i] = gone[i] ? kNoIndex : next++;
  return map;
}

template <class T>
void erase_marked(std::vector<T>& v, const std::vector<std::uint32_t>& map) {
  std::size_t out = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (map[i] == kNoIndex) continue;
    if (out != i) v[out] = std::move(v[i]);
    ++out;
  }
  v.resize(out);
}

void sort_faces(std::array<FaceIndex, 2>& faces) {
  if (faces[1] < faces[0]) std::swap(faces[0], faces[1]);  // kNoIndex is the largest value
}

std::vector<std::uint32_t> unique_sorted(std::vector<std::uint32_t> v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

}  // namespace

// ---- polylines ---------------------------------------------------------------------------------

double Polyline::length() const {
  double l = 0.0;
  for (std::size_t i = 1; i < points.size(); ++i) l += (points[i] - points[i - 1]).norm();
  return l;
}

Eigen::Vector3d Polyline::evaluate(double t) const {
  if (points.size() < 2 || params.size() != points.size())
    throw std::invalid_argument("Polyline::evaluate needs at least two points and one parameter per point.");
  t = std::clamp(t, 0.0, 1.0);
  // First j with params[j+1] >= t.
  const auto it = std::lower_bound(params.begin() + 1, params.end(), t);
  const std::size_t j1 = std::min<std::size_t>(static_cast<std::size_t>(it - params.begin()), params.size() - 1);
  const std::size_t j = j1 - 1;
  const double span = params[j1] - params[j];
  const double a = span > 0.0 ? (t - params[j]) / span : 0.0;
  return points[j] + a * (points[j1] - points[j]);
}

std::vector<double> chord_length_parameters(const std::vector<Eigen::Vector3d>& points) {
  std::vector<double> t(points.size(), 0.0);
  for (std::size_t i = 1; i < points.size(); ++i) t[i] = t[i - 1] + (points[i] - points[i - 1]).norm();
  const double total = t.empty() ? 0.0 : t.back();
  if (total > 0.0)
    for (auto& x : t) x /= total;
  if (!t.empty()) {
    t.front() = 0.0;
    t.back() = 1.0;
  }
  return t;
}

Polyline make_polyline(std::vector<Eigen::Vector3d> points) {
  Polyline p;
  p.params = chord_length_parameters(points);
  p.points = std::move(points);
  return p;
}

// ---- access ------------------------------------------------------------------------------------

VertexIndex PolylineMesh::start_vertex(const FaceEdge& fe) const {
  const auto& e = edges_.at(fe.edge);
  return fe.reversed ? e.vertices[1] : e.vertices[0];
}

VertexIndex PolylineMesh::end_vertex(const FaceEdge& fe) const {
  const auto& e = edges_.at(fe.edge);
  return fe.reversed ? e.vertices[0] : e.vertices[1];
}

std::vector<VertexIndex> PolylineMesh::face_vertices(FaceIndex f) const {
  std::vector<VertexIndex> out;
  for (const auto& fe : faces_.at(f).edges) out.push_back(start_vertex(fe));
  return out;
}

std::vector<Eigen::Vector3d> PolylineMesh::directed_points(const FaceEdge& fe) const {
  std::vector<Eigen::Vector3d> pts = edge_polyline(fe.edge).points;
  if (fe.reversed) std::reverse(pts.begin(), pts.end());
  return pts;
}

std::vector<Eigen::Vector3d> PolylineMesh::face_boundary_points(FaceIndex f) const {
  std::vector<Eigen::Vector3d> out;
  for (const auto& fe : faces_.at(f).edges) {
    const auto pts = directed_points(fe);
    out.insert(out.end(), pts.begin(), pts.end() - 1);
  }
  return out;
}

std::vector<EdgeIndex> PolylineMesh::curve_edges(CurveId id) const {
  std::vector<EdgeIndex> out;
  for (EdgeIndex e = 0; e < edges_.size(); ++e)
    if (edges_[e].curve == id) out.push_back(e);
  return out;
}

VertexIndex PolylineMesh::opposite_vertex(EdgeIndex e, VertexIndex v) const {
  const auto& ed = edges_.at(e);
  return ed.vertices[0] == v ? ed.vertices[1] : ed.vertices[0];
}

std::vector<BoundaryLoop> PolylineMesh::boundary_loops() const {
  // Boundary half-edges run opposite to the single face using the edge.
  std::vector<int> dir(edges_.size(), -1);  // -1: not a boundary edge; 0 forward; 1 reversed
  for (const auto& f : faces_) {
    for (const auto& fe : f.edges) {
      const auto& e = edges_[fe.edge];
      if (e.face_count() == 1) dir[fe.edge] = fe.reversed ? 0 : 1;
    }
  }
  // Outgoing boundary half-edges per vertex, ascending edge index.
  std::vector<std::vector<EdgeIndex>> out(vertices_.size());
  for (EdgeIndex e = 0; e < edges_.size(); ++e) {
    if (dir[e] < 0) continue;
    const VertexIndex from = dir[e] == 0 ? edges_[e].vertices[0] : edges_[e].vertices[1];
    out[from].push_back(e);
  }
  std::vector<char> used(edges_.size(), 0);
  std::vector<BoundaryLoop> loops;
  for (EdgeIndex e0 = 0; e0 < edges_.size(); ++e0) {
    if (dir[e0] < 0 || used[e0]) continue;
    BoundaryLoop loop;
    EdgeIndex e = e0;
    while (true) {
      used[e] = 1;
      const FaceEdge fe{e, dir[e] == 1};
      loop.push_back(fe);
      const VertexIndex to = end_vertex(fe);
      EdgeIndex next = kNoIndex;
      for (EdgeIndex c : out[to])
        if (!used[c]) {
          next = c;
          break;
        }
      if (next == kNoIndex) break;  // back at the start (or an open chain in a broken mesh)
      e = next;
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

int PolylineMesh::boundary_loop_of_edge(EdgeIndex e) const {
  const auto loops = boundary_loops();
  for (std::size_t i = 0; i < loops.size(); ++i)
    for (const auto& fe : loops[i])
      if (fe.edge == e) return static_cast<int>(i);
  return -1;
}

PolylineMeshStats PolylineMesh::stats() const {
  PolylineMeshStats s;
  s.vertices = vertices_.size();
  s.edges = edges_.size();
  s.faces = faces_.size();
  s.polylines = polylines_.size();
  s.curves = curves_.size();
  s.euler_characteristic = static_cast<long>(s.vertices) - static_cast<long>(s.edges) + static_cast<long>(s.faces);
  for (const auto& e : edges_) s.boundary_edges += e.face_count() == 1 ? 1 : 0;
  s.boundary_loops = boundary_loops().size();
  // Components: union-find over vertices.
  std::vector<std::uint32_t> parent(vertices_.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& e : edges_) {
    if (e.vertices[0] >= vertices_.size() || e.vertices[1] >= vertices_.size()) continue;
    parent[find(e.vertices[0])] = find(e.vertices[1]);
  }
  for (std::uint32_t v = 0; v < vertices_.size(); ++v) s.components += find(v) == v ? 1 : 0;
  // Orientation: an edge walked by two face entries must be walked in both directions.
  std::vector<int> forward(edges_.size(), 0), backward(edges_.size(), 0);
  for (const auto& f : faces_)
    for (const auto& fe : f.edges) (fe.reversed ? backward : forward)[fe.edge]++;
  for (std::size_t e = 0; e < edges_.size(); ++e)
    if (forward[e] > 1 || backward[e] > 1) s.consistently_oriented = false;
  return s;
}

PolylineMeshValidation PolylineMesh::validate(double endpoint_tolerance) const {
  auto fail = [](int inv, std::string msg) { return PolylineMeshValidation{false, inv, std::move(msg)}; };
  const std::size_t nv = vertices_.size(), ne = edges_.size(), nf = faces_.size(), np = polylines_.size();
  // Indices first (everything below relies on them).
  for (EdgeIndex e = 0; e < ne; ++e) {
    const auto& ed = edges_[e];
    if (ed.vertices[0] >= nv || ed.vertices[1] >= nv)
      return fail(5, "edge " + std::to_string(e) + " refers to a vertex that does not exist (access relation E→2V).");
    if (ed.polyline >= np) return fail(2, "invariant 2 violated: edge " + std::to_string(e) + " has no polyline.");
    for (auto f : ed.faces)
      if (f != kNoIndex && f >= nf)
        return fail(5, "edge " + std::to_string(e) + " refers to a face that does not exist (access relation E→≤2F).");
  }
  for (VertexIndex v = 0; v < nv; ++v)
    for (auto e : vertices_[v].edges)
      if (e >= ne)
        return fail(5, "vertex " + std::to_string(v) + " refers to an edge that does not exist (access relation V→E).");
  for (FaceIndex f = 0; f < nf; ++f)
    for (const auto& fe : faces_[f].edges)
      if (fe.edge >= ne)
        return fail(5, "face " + std::to_string(f) + " refers to an edge that does not exist (access relation F⇒E).");

  // Invariant 1: two distinct vertices, at most two face uses.
  std::vector<std::vector<FaceIndex>> uses(ne);
  for (FaceIndex f = 0; f < nf; ++f)
    for (const auto& fe : faces_[f].edges) uses[fe.edge].push_back(f);
  for (EdgeIndex e = 0; e < ne; ++e) {
    if (edges_[e].vertices[0] == edges_[e].vertices[1])
      return fail(1, "invariant 1 violated: edge " + std::to_string(e) + " connects vertex " +
                         std::to_string(edges_[e].vertices[0]) + " to itself instead of two vertices.");
    if (uses[e].size() > 2)
      return fail(1, "invariant 1 violated: edge " + std::to_string(e) + " is shared by " +
                         std::to_string(uses[e].size()) + " faces (at most two).");
  }
  // Invariant 2: one polyline whose first and last points are the edge's vertices.
  std::vector<int> polyline_refs(np, 0);
  for (EdgeIndex e = 0; e < ne; ++e) {
    const auto& ed = edges_[e];
    polyline_refs[ed.polyline]++;
    const auto& p = polylines_[ed.polyline];
    if (p.points.size() < 2)
      return fail(2, "invariant 2 violated: the polyline of edge " + std::to_string(e) + " has fewer than two points.");
    const double d0 = (p.points.front() - vertices_[ed.vertices[0]].position).norm();
    const double d1 = (p.points.back() - vertices_[ed.vertices[1]].position).norm();
    if (!(d0 <= endpoint_tolerance) || !(d1 <= endpoint_tolerance))
      return fail(2, "invariant 2 violated: the polyline of edge " + std::to_string(e) +
                         " does not start and end at the edge's vertices (off by " + str(std::max(d0, d1)) + " m).");
  }
  for (PolylineIndex p = 0; p < np; ++p)
    if (polyline_refs[p] != 1)
      return fail(2, "invariant 2 violated: polyline " + std::to_string(p) + " belongs to " +
                         std::to_string(polyline_refs[p]) + " edges (exactly one).");
  // Invariant 3: every vertex shared by at least two edges.
  for (VertexIndex v = 0; v < nv; ++v)
    if (unique_sorted(vertices_[v].edges).size() < 2)
      return fail(3, "invariant 3 violated: vertex " + std::to_string(v) + " is shared by " +
                         std::to_string(vertices_[v].edges.size()) + " edge(s) (at least two).");
  // Invariant 4: every face closed.
  for (FaceIndex f = 0; f < nf; ++f) {
    const auto& es = faces_[f].edges;
    if (es.empty()) return fail(4, "invariant 4 violated: face " + std::to_string(f) + " has no edges.");
    for (std::size_t i = 0; i < es.size(); ++i) {
      const auto& next = es[(i + 1) % es.size()];
      if (end_vertex(es[i]) != start_vertex(next))
        return fail(4, "invariant 4 violated: face " + std::to_string(f) + " is not closed (edge " +
                           std::to_string(es[i].edge) + " ends at vertex " + std::to_string(end_vertex(es[i])) +
                           ", the next edge " + std::to_string(next.edge) + " starts at vertex " +
                           std::to_string(start_vertex(next)) + ").");
    }
  }
  // Back-references (Fig. 3.5: V↔E and F↔E bidirectional).
  std::vector<std::vector<EdgeIndex>> incident(nv);
  for (EdgeIndex e = 0; e < ne; ++e) {
    incident[edges_[e].vertices[0]].push_back(e);
    incident[edges_[e].vertices[1]].push_back(e);
  }
  for (VertexIndex v = 0; v < nv; ++v) {
    if (vertices_[v].edges != incident[v])
      return fail(5, "vertex " + std::to_string(v) +
                         "'s edge list does not match the edges that end there (access relation V→E).");
  }
  for (EdgeIndex e = 0; e < ne; ++e) {
    std::array<FaceIndex, 2> expect = {kNoIndex, kNoIndex};
    for (std::size_t i = 0; i < uses[e].size(); ++i) expect[i] = uses[e][i];
    sort_faces(expect);
    if (edges_[e].faces != expect)
      return fail(5, "edge " + std::to_string(e) +
                         "'s face references do not match the faces that use it (access relation E→≤2F).");
  }
  // Geometry.
  for (VertexIndex v = 0; v < nv; ++v)
    if (!vertices_[v].position.allFinite())
      return fail(6, "vertex " + std::to_string(v) + " has a non-finite coordinate.");
  for (EdgeIndex e = 0; e < ne; ++e) {
    const auto& p = polylines_[edges_[e].polyline];
    if (p.params.size() != p.points.size())
      return fail(6, "the polyline of edge " + std::to_string(e) + " has " + std::to_string(p.params.size()) +
                         " parameters for " + std::to_string(p.points.size()) + " points.");
    if (p.params.front() != 0.0 || p.params.back() != 1.0)
      return fail(6, "the polyline of edge " + std::to_string(e) + " has parameters that do not run from 0 to 1.");
    for (std::size_t i = 0; i < p.points.size(); ++i) {
      if (!p.points[i].allFinite() || !std::isfinite(p.params[i]))
        return fail(6, "the polyline of edge " + std::to_string(e) + " has a non-finite point or parameter.");
      if (i > 0 && !(p.params[i] > p.params[i - 1]))
        return fail(6, "the polyline of edge " + std::to_string(e) + " has parameters that do not increase at point " +
                           std::to_string(i) + ".");
      if (i > 0 && p.points[i] == p.points[i - 1])
        return fail(6, "the polyline of edge " + std::to_string(e) + " repeats point " + std::to_string(i) + ".");
    }
  }
  // Curve table.
  for (EdgeIndex e = 0; e < ne; ++e) {
    const auto it = curves_.find(edges_[e].curve);
    if (it == curves_.end())
      return fail(7, "edge " + std::to_string(e) + " belongs to curve " + std::to_string(edges_[e].curve) +
                         ", which is not in the curve table.");
    if (!(it->second.sharpness >= 0.0f && it->second.sharpness <= 1.0f))
      return fail(
          7, "curve " + std::to_string(it->first) + " has sharpness " + str(it->second.sharpness) + " outside 0..1.");
  }
  if (!curves_.empty() && curves_.rbegin()->first >= next_curve_id_)
    return fail(7, "the next curve id " + std::to_string(next_curve_id_) + " is not above every curve id.");
  if (curves_.count(0)) return fail(7, "curve id 0 is reserved.");
  return {};
}

// ---- construction ------------------------------------------------------------------------------

PolylineMesh PolylineMesh::from_parts(std::vector<PolylineMeshVertex> vertices, std::vector<PolylineMeshEdge> edges,
                                      std::vector<Polyline> polylines, std::vector<PolylineMeshFace> faces,
                                      std::map<CurveId, CurveInfo> curves, CurveId next_curve_id) {
  PolylineMesh m;
  m.vertices_ = std::move(vertices);
  m.edges_ = std::move(edges);
  m.polylines_ = std::move(polylines);
  m.faces_ = std::move(faces);
  m.curves_ = std::move(curves);
  m.next_curve_id_ = next_curve_id;
  for (auto& v : m.vertices_) v.edges.clear();
  for (EdgeIndex e = 0; e < m.edges_.size(); ++e) {
    auto& ed = m.edges_[e];
    ed.faces = {kNoIndex, kNoIndex};
    for (auto v : ed.vertices)
      if (v < m.vertices_.size()) m.vertices_[v].edges.push_back(e);
  }
  for (FaceIndex f = 0; f < m.faces_.size(); ++f)
    for (const auto& fe : m.faces_[f].edges) {
      if (fe.edge >= m.edges_.size()) continue;
      auto& fs = m.edges_[fe.edge].faces;
      if (fs[0] == kNoIndex)
        fs[0] = f;
      else if (fs[1] == kNoIndex)
        fs[1] = f;
      sort_faces(fs);
    }
  return m;
}

VertexIndex PolylineMesh::add_vertex(const Eigen::Vector3d& position, bool corner) {
  PolylineMeshVertex v;
  v.position = position;
  v.corner = corner;
  vertices_.push_back(std::move(v));
  return static_cast<VertexIndex>(vertices_.size() - 1);
}

namespace {
void fit_ends(Polyline& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const char* what) {
  if (p.points.size() < 2) throw std::invalid_argument(std::string(what) + ": a polyline needs at least two points.");
  if (p.params.empty()) p.params = chord_length_parameters(p.points);
  if (p.params.size() != p.points.size())
    throw std::invalid_argument(std::string(what) + ": the polyline has a different number of parameters and points.");
  if ((p.points.front() - a).norm() > 1e-6 || (p.points.back() - b).norm() > 1e-6)
    throw std::invalid_argument(std::string(what) + ": the polyline does not start and end at the edge's vertices.");
  p.points.front() = a;
  p.points.back() = b;
}
}  // namespace

EdgeIndex PolylineMesh::add_edge(VertexIndex a, VertexIndex b, Polyline polyline, CurveId curve) {
  if (a >= vertices_.size() || b >= vertices_.size()) throw std::invalid_argument("add_edge: unknown vertex.");
  if (a == b) throw std::invalid_argument("add_edge: an edge must connect two different vertices (invariant 1).");
  if (!curves_.count(curve)) throw std::invalid_argument("add_edge: curve " + std::to_string(curve) + " is unknown.");
  fit_ends(polyline, vertices_[a].position, vertices_[b].position, "add_edge");
  polylines_.push_back(std::move(polyline));
  PolylineMeshEdge e;
  e.vertices = {a, b};
  e.polyline = static_cast<PolylineIndex>(polylines_.size() - 1);
  e.curve = curve;
  edges_.push_back(e);
  const auto ei = static_cast<EdgeIndex>(edges_.size() - 1);
  vertices_[a].edges.push_back(ei);  // ei is the largest index: the lists stay sorted
  vertices_[b].edges.push_back(ei);
  return ei;
}

void PolylineMesh::set_edge_polyline(EdgeIndex e, Polyline polyline) {
  auto& ed = edges_.at(e);
  fit_ends(polyline, vertices_[ed.vertices[0]].position, vertices_[ed.vertices[1]].position, "set_edge_polyline");
  polylines_[ed.polyline] = std::move(polyline);
}

void PolylineMesh::check_face_sequence(const std::vector<FaceEdge>& es, FaceIndex replacing) const {
  if (es.empty()) throw std::invalid_argument("add_face: a face needs at least one edge.");
  std::map<EdgeIndex, int> count;
  for (const auto& fe : es) {
    if (fe.edge >= edges_.size()) throw std::invalid_argument("add_face: unknown edge.");
    count[fe.edge]++;
  }
  for (std::size_t i = 0; i < es.size(); ++i)
    if (end_vertex(es[i]) != start_vertex(es[(i + 1) % es.size()]))
      throw std::invalid_argument("add_face: the edge sequence is not closed (invariant 4).");
  for (const auto& [e, n] : count) {
    int existing = edges_[e].face_count();
    if (replacing != kNoIndex)
      for (auto f : edges_[e].faces) existing -= (f == replacing) ? 1 : 0;
    if (existing + n > 2)
      throw std::invalid_argument("add_face: edge " + std::to_string(e) +
                                  " would be shared by more than two faces (invariant 1).");
  }
}

void PolylineMesh::attach_face_to_edges(FaceIndex f) {
  for (const auto& fe : faces_[f].edges) {
    auto& fs = edges_[fe.edge].faces;
    if (fs[0] == kNoIndex)
      fs[0] = f;
    else
      fs[1] = f;
    sort_faces(fs);
  }
}

void PolylineMesh::detach_face_from_edges(FaceIndex f) {
  for (const auto& fe : faces_[f].edges) {
    auto& fs = edges_[fe.edge].faces;
    if (fs[0] == f)
      fs[0] = kNoIndex;
    else if (fs[1] == f)
      fs[1] = kNoIndex;
    sort_faces(fs);
  }
}

FaceIndex PolylineMesh::add_face(std::vector<FaceEdge> edges) {
  check_face_sequence(edges, kNoIndex);
  faces_.push_back(PolylineMeshFace{std::move(edges)});
  const auto f = static_cast<FaceIndex>(faces_.size() - 1);
  attach_face_to_edges(f);
  return f;
}

void PolylineMesh::set_face_edges(FaceIndex f, std::vector<FaceEdge> edges) {
  if (f >= faces_.size()) throw std::invalid_argument("set_face_edges: unknown face.");
  check_face_sequence(edges, f);
  detach_face_from_edges(f);
  faces_[f].edges = std::move(edges);
  attach_face_to_edges(f);
}

void PolylineMesh::remove_faces(std::vector<FaceIndex> faces) {
  faces = unique_sorted(std::move(faces));
  if (faces.empty()) return;
  for (auto f : faces) {
    if (f >= faces_.size()) throw std::invalid_argument("remove_faces: unknown face.");
    detach_face_from_edges(f);
  }
  const auto map = erase_map(faces_.size(), faces);
  erase_marked(faces_, map);
  for (auto& e : edges_) {
    for (auto& f : e.faces)
      if (f != kNoIndex) f = map[f];
    sort_faces(e.faces);
  }
}

void PolylineMesh::remove_edges(std::vector<EdgeIndex> edges) {
  edges = unique_sorted(std::move(edges));
  if (edges.empty()) return;
  std::vector<PolylineIndex> polys;
  for (auto e : edges) {
    if (e >= edges_.size()) throw std::invalid_argument("remove_edges: unknown edge.");
    if (edges_[e].face_count() > 0)
      throw std::invalid_argument("remove_edges: edge " + std::to_string(e) + " is still used by a face.");
    polys.push_back(edges_[e].polyline);
  }
  const auto emap = erase_map(edges_.size(), edges);
  const auto pmap = erase_map(polylines_.size(), unique_sorted(polys));
  erase_marked(edges_, emap);
  erase_marked(polylines_, pmap);
  for (auto& e : edges_) e.polyline = pmap[e.polyline];
  for (auto& v : vertices_) {
    std::vector<EdgeIndex> kept;
    for (auto e : v.edges)
      if (emap[e] != kNoIndex) kept.push_back(emap[e]);
    v.edges = std::move(kept);
  }
  for (auto& f : faces_)
    for (auto& fe : f.edges) fe.edge = emap[fe.edge];
}

void PolylineMesh::remove_vertices(std::vector<VertexIndex> vertices) {
  vertices = unique_sorted(std::move(vertices));
  if (vertices.empty()) return;
  for (auto v : vertices) {
    if (v >= vertices_.size()) throw std::invalid_argument("remove_vertices: unknown vertex.");
    if (!vertices_[v].edges.empty())
      throw std::invalid_argument("remove_vertices: vertex " + std::to_string(v) + " still has edges.");
  }
  const auto map = erase_map(vertices_.size(), vertices);
  erase_marked(vertices_, map);
  for (auto& e : edges_)
    for (auto& v : e.vertices) v = map[v];
}

std::size_t PolylineMesh::remove_isolated_vertices() {
  std::vector<VertexIndex> lonely;
  for (VertexIndex v = 0; v < vertices_.size(); ++v)
    if (vertices_[v].edges.empty()) lonely.push_back(v);
  remove_vertices(lonely);
  return lonely.size();
}

std::pair<VertexIndex, EdgeIndex> PolylineMesh::split_edge(EdgeIndex e, PolylineLocation where,
                                                           const Eigen::Vector3d& point) {
  if (e >= edges_.size()) throw std::invalid_argument("split_edge: unknown edge.");
  const Polyline old = polylines_[edges_[e].polyline];
  const std::size_t m = old.points.size();
  if (where.segment + 1 >= m || !(where.t >= 0.0 && where.t <= 1.0))
    throw std::invalid_argument("split_edge: the split location is outside the polyline.");
  std::size_t j = where.segment;
  double t = where.t;
  // A split point on (or within 1e-9 m of) a polyline point replaces that point.
  if ((point - old.points[j]).norm() <= 1e-9) t = 0.0;
  if ((point - old.points[j + 1]).norm() <= 1e-9) t = 1.0;
  if (t == 1.0 && j + 2 < m) {
    ++j;
    t = 0.0;
  }
  if ((j == 0 && t == 0.0) || (j + 2 == m && t == 1.0))
    throw std::invalid_argument("split_edge: the split point is an end vertex of the edge.");
  const double ts = old.params[j] + t * (old.params[j + 1] - old.params[j]);
  Polyline first, second;
  for (std::size_t i = 0; i <= j; ++i) {
    if (t == 0.0 && i == j) break;
    first.points.push_back(old.points[i]);
    first.params.push_back(old.params[i] / ts);
  }
  first.points.push_back(point);
  first.params.push_back(1.0);
  second.points.push_back(point);
  second.params.push_back(0.0);
  for (std::size_t i = j + 1; i < m; ++i) {
    second.points.push_back(old.points[i]);
    second.params.push_back((old.params[i] - ts) / (1.0 - ts));
  }
  first.params.front() = 0.0;
  second.params.back() = 1.0;

  const VertexIndex a = edges_[e].vertices[0], b = edges_[e].vertices[1];
  const VertexIndex nvx = add_vertex(point);
  polylines_[edges_[e].polyline] = std::move(first);
  polylines_.push_back(std::move(second));
  PolylineMeshEdge ne = edges_[e];
  ne.vertices = {nvx, b};
  ne.polyline = static_cast<PolylineIndex>(polylines_.size() - 1);
  edges_[e].vertices = {a, nvx};
  edges_.push_back(ne);
  const auto e2 = static_cast<EdgeIndex>(edges_.size() - 1);
  // b now ends e2 instead of e; the new vertex ends both.
  auto& bl = vertices_[b].edges;
  bl.erase(std::find(bl.begin(), bl.end(), e));
  bl.push_back(e2);
  std::sort(bl.begin(), bl.end());
  vertices_[nvx].edges = {e, e2};
  // Faces walking e now walk e then e2 (or e2 then e when reversed).
  for (auto& f : faces_) {
    for (std::size_t i = 0; i < f.edges.size(); ++i) {
      if (f.edges[i].edge != e) continue;
      if (!f.edges[i].reversed) {
        f.edges.insert(f.edges.begin() + static_cast<long>(i) + 1, FaceEdge{e2, false});
      } else {
        f.edges.insert(f.edges.begin() + static_cast<long>(i), FaceEdge{e2, true});
      }
      ++i;
    }
  }
  return {nvx, e2};
}

bool PolylineMesh::can_dissolve_vertex(VertexIndex v, std::size_t min_face_edges) const {
  if (v >= vertices_.size()) return false;
  const auto& es = vertices_[v].edges;
  if (es.size() != 2 || es[0] == es[1]) return false;
  if (opposite_vertex(es[0], v) == opposite_vertex(es[1], v)) return false;
  for (auto f : edges_[es[0]].faces)
    if (f != kNoIndex && faces_[f].edges.size() < min_face_edges + 1) return false;
  return true;
}

void PolylineMesh::dissolve_vertex(VertexIndex v) {
  if (!can_dissolve_vertex(v))
    throw std::invalid_argument("dissolve_vertex: vertex " + std::to_string(v) + " cannot be dissolved.");
  const EdgeIndex a = vertices_[v].edges[0], b = vertices_[v].edges[1];
  const VertexIndex x = opposite_vertex(a, v), y = opposite_vertex(b, v);
  const bool a_ends_at_v = edges_[a].vertices[1] == v;
  // Faces first (with the old vertex references): each pair of consecutive entries {a, b}
  // meeting at v becomes one entry of the joined edge, which runs x -> y when a ends at v and
  // y -> x otherwise.
  for (auto& f : faces_) {
    auto& es = f.edges;
    bool changed = true;
    while (changed) {
      changed = false;
      const std::size_t n = es.size();
      for (std::size_t i = 0; i < n && !changed && n > 1; ++i) {
        const std::size_t k = (i + 1) % n;
        const bool pair = (es[i].edge == a && es[k].edge == b) || (es[i].edge == b && es[k].edge == a);
        if (!pair || end_vertex(es[i]) != v) continue;
        const VertexIndex from = start_vertex(es[i]);
        const VertexIndex joined_start = a_ends_at_v ? x : y;
        es[i] = FaceEdge{a, from != joined_start};
        es.erase(es.begin() + static_cast<long>(k));
        changed = true;
      }
    }
  }
  // b's points directed away from v.
  std::vector<Eigen::Vector3d> bp = polylines_[edges_[b].polyline].points;
  if (edges_[b].vertices[0] != v) std::reverse(bp.begin(), bp.end());
  const std::vector<Eigen::Vector3d>& ap = polylines_[edges_[a].polyline].points;
  std::vector<Eigen::Vector3d> joined;
  if (a_ends_at_v) {  // a runs x -> v: append b
    joined = ap;
    joined.insert(joined.end(), bp.begin() + 1, bp.end());
    edges_[a].vertices = {x, y};
  } else {  // a runs v -> x: prepend reversed b
    joined.assign(bp.rbegin(), bp.rend());
    joined.insert(joined.end(), ap.begin() + 1, ap.end());
    edges_[a].vertices = {y, x};
  }
  polylines_[edges_[a].polyline] = make_polyline(std::move(joined));
  // Vertex references: y now ends a instead of b.
  auto& yl = vertices_[y].edges;
  yl.erase(std::find(yl.begin(), yl.end(), b));
  yl.push_back(a);
  yl = unique_sorted(yl);
  vertices_[v].edges.clear();
  edges_[b].faces = {kNoIndex, kNoIndex};
  remove_edges({b});
  remove_vertices({v});
}

void PolylineMesh::transform(const Eigen::Isometry3d& motion) {
  for (auto& v : vertices_) v.position = motion * v.position;
  for (auto& p : polylines_)
    for (auto& q : p.points) q = motion * q;
}

void PolylineMesh::flip_faces(const std::vector<FaceIndex>& faces) {
  for (auto f : faces) {
    auto& es = faces_.at(f).edges;
    std::reverse(es.begin(), es.end());
    for (auto& fe : es) fe.reversed = !fe.reversed;
  }
}

// ---- curves ------------------------------------------------------------------------------------

CurveId PolylineMesh::new_curve(CurveInfo info) {
  const CurveId id = next_curve_id_++;
  info.sharpness = std::clamp(info.sharpness, 0.0f, 1.0f);
  curves_[id] = info;
  return id;
}

void PolylineMesh::set_curve(CurveId id, CurveInfo info) {
  if (id == 0) throw std::invalid_argument("set_curve: curve id 0 is reserved.");
  curves_[id] = info;
  next_curve_id_ = std::max(next_curve_id_, id + 1);
}

void PolylineMesh::set_sharpness(CurveId id, float sharpness) {
  curves_.at(id).sharpness = std::clamp(sharpness, 0.0f, 1.0f);
}

void PolylineMesh::set_edge_curve(EdgeIndex e, CurveId id) {
  if (!curves_.count(id)) throw std::invalid_argument("set_edge_curve: curve " + std::to_string(id) + " is unknown.");
  edges_.at(e).curve = id;
}

std::size_t PolylineMesh::prune_curves() {
  std::set<CurveId> used;
  for (const auto& e : edges_) used.insert(e.curve);
  std::size_t n = 0;
  for (auto it = curves_.begin(); it != curves_.end();) {
    if (!used.count(it->first)) {
      it = curves_.erase(it);
      ++n;
    } else {
      ++it;
    }
  }
  return n;
}

}  // namespace fires::geometry
