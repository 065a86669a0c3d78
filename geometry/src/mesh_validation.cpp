#include "fires/geometry/mesh_validation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <queue>
#include <sstream>

#include "openmesh_messages.hpp"

namespace fires::geometry {
namespace {

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

bool finite(const Vec3& p) { return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]); }

bool indices_valid(const std::vector<int>& f, std::size_t n_points) {
  if (f.size() < 3) return false;
  for (int i : f)
    if (i < 0 || static_cast<std::size_t>(i) >= n_points) return false;
  return true;
}

bool repeats_vertex(const std::vector<int>& f) {
  for (std::size_t i = 0; i < f.size(); ++i)
    for (std::size_t j = i + 1; j < f.size(); ++j)
      if (f[i] == f[j]) return true;
  return false;
}

// Area of a (possibly non-planar) polygon by Newell's method.
double face_area(const PolygonSoup& s, const std::vector<int>& f) {
  Vec3 n(0, 0, 0);
  const Vec3& o = s.points[f[0]];
  for (std::size_t k = 1; k + 1 < f.size(); ++k) n += OpenMesh::cross(s.points[f[k]] - o, s.points[f[k + 1]] - o);
  return 0.5 * n.norm();
}

// One directed traversal of an undirected edge by a face: face f goes from f[k] to f[k+1].
struct HalfedgeRecord {
  std::uint64_t key;  // (min vertex, max vertex)
  int face;
  int k;
  bool forward;  // traverses min → max
};

std::uint64_t edge_key(int a, int b) {
  const auto lo = static_cast<std::uint64_t>(std::min(a, b)), hi = static_cast<std::uint64_t>(std::max(a, b));
  return (lo << 32) | hi;
}

// Edge structure of the faces marked usable: halfedge records grouped by undirected edge.
struct EdgeTable {
  std::vector<HalfedgeRecord> records;   // sorted by key
  std::vector<std::size_t> group_begin;  // start of each edge's records; plus one sentinel
  std::size_t n_edges() const { return group_begin.empty() ? 0 : group_begin.size() - 1; }
  std::size_t count(std::size_t e) const { return group_begin[e + 1] - group_begin[e]; }
  const HalfedgeRecord& rec(std::size_t e, std::size_t i) const { return records[group_begin[e] + i]; }
  int v_lo(std::size_t e) const { return static_cast<int>(rec(e, 0).key >> 32); }
  int v_hi(std::size_t e) const { return static_cast<int>(rec(e, 0).key & 0xffffffffu); }
  // Exactly two faces traversing the edge in opposite directions: a manifold interior edge.
  bool consistent_pair(std::size_t e) const { return count(e) == 2 && rec(e, 0).forward != rec(e, 1).forward; }
};

EdgeTable build_edges(const PolygonSoup& s, const std::vector<char>& usable) {
  EdgeTable t;
  std::size_t n = 0;
  for (std::size_t f = 0; f < s.faces.size(); ++f)
    if (usable[f]) n += s.faces[f].size();
  t.records.reserve(n);
  for (std::size_t f = 0; f < s.faces.size(); ++f) {
    if (!usable[f]) continue;
    const auto& face = s.faces[f];
    for (std::size_t k = 0; k < face.size(); ++k) {
      const int a = face[k], b = face[(k + 1) % face.size()];
      t.records.push_back({edge_key(a, b), static_cast<int>(f), static_cast<int>(k), a < b});
    }
  }
  std::sort(t.records.begin(), t.records.end(), [](const HalfedgeRecord& x, const HalfedgeRecord& y) {
    return x.key != y.key ? x.key < y.key : x.face < y.face;
  });
  for (std::size_t i = 0; i < t.records.size(); ++i)
    if (i == 0 || t.records[i].key != t.records[i - 1].key) t.group_begin.push_back(i);
  t.group_begin.push_back(t.records.size());
  if (t.records.empty()) t.group_begin.clear();
  return t;
}

// Corner ids: corner_base[f] + k is the corner of face f at its k-th vertex.
std::vector<std::size_t> corner_bases(const PolygonSoup& s) {
  std::vector<std::size_t> base(s.faces.size() + 1, 0);
  for (std::size_t f = 0; f < s.faces.size(); ++f) base[f + 1] = base[f] + s.faces[f].size();
  return base;
}

// The corner of the record's face at vertex v (v is one end of the record's edge).
std::size_t corner_at(const PolygonSoup& s, const std::vector<std::size_t>& base, const HalfedgeRecord& r, int v) {
  const auto& face = s.faces[r.face];
  const std::size_t k = static_cast<std::size_t>(r.k);
  return face[k] == v ? base[r.face] + k : base[r.face] + (k + 1) % face.size();
}

// Groups the corners of every vertex into fans: corners are joined across edges shared by
// exactly two faces (when `consistent_only`, only across consistently oriented pairs).
UnionFind fan_classes(const PolygonSoup& s, const std::vector<std::size_t>& base, const EdgeTable& t,
                      bool consistent_only) {
  UnionFind uf(base.back());
  for (std::size_t e = 0; e < t.n_edges(); ++e) {
    if (t.count(e) != 2) continue;
    if (consistent_only && !t.consistent_pair(e)) continue;
    for (int v : {t.v_lo(e), t.v_hi(e)}) {
      uf.unite(static_cast<int>(corner_at(s, base, t.rec(e, 0), v)),
               static_cast<int>(corner_at(s, base, t.rec(e, 1), v)));
    }
  }
  return uf;
}

double mean_edge_length(const PolygonSoup& s, const std::vector<char>& usable) {
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t f = 0; f < s.faces.size(); ++f) {
    if (!usable[f]) continue;
    const auto& face = s.faces[f];
    for (std::size_t k = 0; k < face.size(); ++k) {
      const double l = (s.points[face[k]] - s.points[face[(k + 1) % face.size()]]).norm();
      if (std::isfinite(l)) {
        sum += l;
        ++n;
      }
    }
  }
  return n ? sum / static_cast<double>(n) : 0.0;
}

// Faces whose vertex set equals that of an earlier face (the later ones are flagged).
std::vector<char> duplicate_flags(const PolygonSoup& s, const std::vector<char>& usable) {
  std::vector<char> dup(s.faces.size(), 0);
  // Triangles (the common case) as sorted fixed-size keys; longer faces separately.
  std::vector<std::pair<std::array<int, 3>, int>> tri;
  std::vector<std::pair<std::vector<int>, int>> poly;
  tri.reserve(s.faces.size());
  for (std::size_t f = 0; f < s.faces.size(); ++f) {
    if (!usable[f]) continue;
    const auto& face = s.faces[f];
    if (face.size() == 3) {
      std::array<int, 3> k{face[0], face[1], face[2]};
      std::sort(k.begin(), k.end());
      tri.emplace_back(k, static_cast<int>(f));
    } else {
      std::vector<int> k = face;
      std::sort(k.begin(), k.end());
      poly.emplace_back(std::move(k), static_cast<int>(f));
    }
  }
  std::sort(tri.begin(), tri.end());
  for (std::size_t i = 1; i < tri.size(); ++i)
    if (tri[i].first == tri[i - 1].first) dup[tri[i].second] = 1;
  std::sort(poly.begin(), poly.end());
  for (std::size_t i = 1; i < poly.size(); ++i)
    if (poly[i].first == poly[i - 1].first) dup[poly[i].second] = 1;
  return dup;
}

std::string plural(std::size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

}  // namespace

ValidationReport validate(const PolygonSoup& s) {
  ValidationReport r;
  r.vertices = s.points.size();
  r.faces = s.faces.size();
  std::vector<char> point_ok(s.points.size());
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    point_ok[i] = finite(s.points[i]);
    if (!point_ok[i]) ++r.nonfinite_vertices;
  }
  // Faces taking part in the topology analysis: valid indices, no repeated vertex.
  std::vector<char> usable(s.faces.size(), 0);
  for (std::size_t f = 0; f < s.faces.size(); ++f) {
    const auto& face = s.faces[f];
    if (!indices_valid(face, s.points.size())) {
      ++r.invalid_faces;
      continue;
    }
    if (repeats_vertex(face)) {
      ++r.degenerate_faces;
      continue;
    }
    usable[f] = 1;
    (face.size() == 3 ? r.triangles : r.polygons) += 1;
  }
  const std::vector<char> dup = duplicate_flags(s, usable);
  r.duplicate_faces = static_cast<std::size_t>(std::count(dup.begin(), dup.end(), 1));

  const double e_mean = mean_edge_length(s, usable);
  const double zero_area = 1e-12 * e_mean * e_mean;
  std::vector<char> used(s.points.size(), 0);
  for (std::size_t f = 0; f < s.faces.size(); ++f) {
    if (!usable[f]) continue;
    bool all_finite = true;
    for (int v : s.faces[f]) {
      used[v] = 1;
      all_finite = all_finite && point_ok[v];
    }
    if (all_finite && face_area(s, s.faces[f]) <= zero_area) ++r.zero_area_faces;
  }
  // A vertex referenced only by invalid/degenerate faces still counts as used by the file; we
  // report it as unused because no usable face holds it.
  std::size_t n_used = 0;
  for (char u : used) n_used += u;
  r.unused_vertices = s.points.size() - n_used;

  const EdgeTable t = build_edges(s, usable);
  r.edges = t.n_edges();
  UnionFind boundary_uf(s.points.size());
  std::vector<char> on_boundary(s.points.size(), 0);
  UnionFind comp(s.points.size());
  for (std::size_t e = 0; e < t.n_edges(); ++e) {
    const std::size_t c = t.count(e);
    comp.unite(t.v_lo(e), t.v_hi(e));
    if (c == 1) {
      ++r.boundary_edges;
      boundary_uf.unite(t.v_lo(e), t.v_hi(e));
      on_boundary[t.v_lo(e)] = on_boundary[t.v_hi(e)] = 1;
    } else if (c == 2) {
      if (!t.consistent_pair(e)) ++r.inconsistent_edges;
    } else {
      ++r.non_manifold_edges;
    }
  }
  const auto base = corner_bases(s);
  {
    UnionFind fans = fan_classes(s, base, t, /*consistent_only=*/false);
    std::vector<std::vector<int>> roots(s.points.size());
    for (std::size_t f = 0; f < s.faces.size(); ++f) {
      if (!usable[f]) continue;
      for (std::size_t k = 0; k < s.faces[f].size(); ++k)
        roots[s.faces[f][k]].push_back(fans.find(static_cast<int>(base[f] + k)));
    }
    for (auto& rv : roots) {
      std::sort(rv.begin(), rv.end());
      if (std::unique(rv.begin(), rv.end()) - rv.begin() > 1) ++r.non_manifold_vertices;
    }
  }
  // Components, Euler characteristic and genus per component.
  std::vector<long> comp_v(s.points.size(), 0), comp_e(s.points.size(), 0), comp_f(s.points.size(), 0),
      comp_b(s.points.size(), 0);
  for (std::size_t v = 0; v < s.points.size(); ++v) {
    if (!used[v]) continue;
    const int c = comp.find(static_cast<int>(v));
    if (comp_v[c]++ == 0) ++r.components;
    if (on_boundary[v] && boundary_uf.find(static_cast<int>(v)) == static_cast<int>(v)) {
      ++comp_b[c];
      ++r.boundary_loops;
    }
  }
  for (std::size_t e = 0; e < t.n_edges(); ++e) ++comp_e[comp.find(t.v_lo(e))];
  for (std::size_t f = 0; f < s.faces.size(); ++f)
    if (usable[f]) ++comp_f[comp.find(s.faces[f][0])];
  r.euler_characteristic =
      static_cast<long>(n_used) - static_cast<long>(r.edges) + static_cast<long>(r.triangles + r.polygons);
  if (r.non_manifold_edges == 0 && r.inconsistent_edges == 0 && r.non_manifold_vertices == 0 && r.components > 0) {
    long g = 0;
    for (std::size_t c = 0; c < s.points.size(); ++c) {
      if (comp_v[c] == 0) continue;
      const long chi = comp_v[c] - comp_e[c] + comp_f[c];
      g += (2 - chi - comp_b[c]) / 2;
    }
    r.genus = g;
  }
  return r;
}

std::vector<std::string> ValidationReport::problems() const {
  std::vector<std::string> p;
  if (nonfinite_vertices)
    p.push_back(plural(nonfinite_vertices, "vertex", "vertices") + " with NaN or infinite coordinates");
  if (invalid_faces)
    p.push_back(plural(invalid_faces, "face", "faces") + " with an out-of-range vertex index or fewer than 3 corners");
  if (degenerate_faces)
    p.push_back(plural(degenerate_faces, "degenerate face", "degenerate faces") + " (a vertex repeated)");
  if (duplicate_faces) p.push_back(plural(duplicate_faces, "duplicate face", "duplicate faces"));
  if (non_manifold_edges)
    p.push_back(plural(non_manifold_edges, "non-manifold edge", "non-manifold edges") +
                " (shared by more than two faces)");
  if (inconsistent_edges)
    p.push_back(plural(inconsistent_edges, "inconsistently oriented edge", "inconsistently oriented edges"));
  if (non_manifold_vertices)
    p.push_back(plural(non_manifold_vertices, "non-manifold vertex", "non-manifold vertices") +
                " (more than one fan of faces)");
  if (unused_vertices) p.push_back(plural(unused_vertices, "unused vertex", "unused vertices"));
  if (triangles + polygons == 0) p.push_back("no usable face");
  return p;
}

std::vector<std::string> ValidationReport::warnings() const {
  std::vector<std::string> w;
  if (zero_area_faces) w.push_back(plural(zero_area_faces, "zero-area face", "zero-area faces"));
  if (boundary_edges)
    w.push_back(plural(boundary_loops, "boundary loop", "boundary loops") + " (" +
                plural(boundary_edges, "boundary edge", "boundary edges") + ")");
  return w;
}

std::string ValidationReport::text() const {
  std::ostringstream o;
  o << "vertices " << vertices << ", faces " << faces << " (" << triangles << " triangles, " << polygons
    << " polygons), edges " << edges << "\n";
  o << "components " << components << ", Euler characteristic " << euler_characteristic << ", genus ";
  if (genus >= 0)
    o << genus;
  else
    o << "n/a (not an orientable manifold)";
  o << ", " << (closed() ? "closed" : "with boundary") << "\n";
  for (const auto& p : problems()) o << "problem: " << p << "\n";
  for (const auto& w : warnings()) o << "note: " << w << "\n";
  return o.str();
}

RepairReport repair(PolygonSoup& s) {
  RepairReport rep;
  const std::size_t n_points0 = s.points.size();
  std::vector<char> keep(s.faces.size(), 1);
  std::vector<char> point_ok(s.points.size());
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    point_ok[i] = finite(s.points[i]);
    if (!point_ok[i]) ++rep.removed_nonfinite_vertices;
  }
  for (std::size_t f = 0; f < s.faces.size(); ++f) {
    const auto& face = s.faces[f];
    if (!indices_valid(face, s.points.size())) {
      keep[f] = 0;
      ++rep.removed_invalid_faces;
    } else if (std::any_of(face.begin(), face.end(), [&](int v) { return !point_ok[v]; })) {
      keep[f] = 0;
      ++rep.removed_faces_at_nonfinite;
    } else if (repeats_vertex(face)) {
      keep[f] = 0;
      ++rep.removed_degenerate_faces;
    }
  }
  {
    const auto dup = duplicate_flags(s, keep);
    for (std::size_t f = 0; f < s.faces.size(); ++f)
      if (dup[f]) {
        keep[f] = 0;
        ++rep.removed_duplicate_faces;
      }
  }
  {
    const double e_mean = mean_edge_length(s, keep);
    const double zero_area = 1e-12 * e_mean * e_mean;
    for (std::size_t f = 0; f < s.faces.size(); ++f)
      if (keep[f] && face_area(s, s.faces[f]) <= zero_area) {
        keep[f] = 0;
        ++rep.removed_zero_area_faces;
      }
  }
  auto compact_faces = [&]() {
    std::size_t w = 0;
    for (std::size_t f = 0; f < s.faces.size(); ++f) {
      if (!keep[f]) continue;
      if (w != f) s.faces[w] = std::move(s.faces[f]);  // a self-move would empty the face
      ++w;
    }
    s.faces.resize(w);
    keep.assign(s.faces.size(), 1);
  };
  compact_faces();

  // Consistent orientation: breadth-first over faces joined by edges with exactly two faces;
  // per component the orientation needing fewer flips wins.
  {
    const EdgeTable t = build_edges(s, keep);
    std::vector<std::vector<std::pair<int, bool>>> adj(s.faces.size());  // (neighbour, same direction)
    for (std::size_t e = 0; e < t.n_edges(); ++e) {
      if (t.count(e) != 2) continue;
      const auto& a = t.rec(e, 0);
      const auto& b = t.rec(e, 1);
      const bool same = a.forward == b.forward;
      adj[a.face].push_back({b.face, same});
      adj[b.face].push_back({a.face, same});
    }
    std::vector<int> flip(s.faces.size(), -1);
    for (std::size_t seed = 0; seed < s.faces.size(); ++seed) {
      if (flip[seed] != -1) continue;
      std::vector<int> members{static_cast<int>(seed)};
      std::queue<int> q;
      flip[seed] = 0;
      q.push(static_cast<int>(seed));
      while (!q.empty()) {
        const int f = q.front();
        q.pop();
        for (auto [g, same] : adj[f]) {
          if (flip[g] != -1) continue;  // conflicts (non-orientable) are cut by the split below
          flip[g] = same ? 1 - flip[f] : flip[f];
          members.push_back(g);
          q.push(g);
        }
      }
      std::size_t flips = 0;
      for (int f : members) flips += flip[f];
      const bool invert = 2 * flips > members.size();
      for (int f : members) {
        if ((flip[f] == 1) != invert) {
          std::reverse(s.faces[f].begin(), s.faces[f].end());
          ++rep.reoriented_faces;
        }
      }
    }
  }

  // Split vertices into fans; faces still clashing on an edge afterwards are detached.
  for (int round = 0; round < 4; ++round) {
    const EdgeTable t = build_edges(s, keep);
    const auto base = corner_bases(s);
    UnionFind fans = fan_classes(s, base, t, /*consistent_only=*/true);
    std::vector<std::vector<std::pair<int, std::size_t>>> corners(s.points.size());  // (root, corner)
    for (std::size_t f = 0; f < s.faces.size(); ++f)
      for (std::size_t k = 0; k < s.faces[f].size(); ++k)
        corners[s.faces[f][k]].push_back({fans.find(static_cast<int>(base[f] + k)), base[f] + k});
    // corner id → (face, k)
    std::vector<std::pair<int, int>> corner_face(base.back());
    for (std::size_t f = 0; f < s.faces.size(); ++f)
      for (std::size_t k = 0; k < s.faces[f].size(); ++k)
        corner_face[base[f] + k] = {static_cast<int>(f), static_cast<int>(k)};
    std::size_t splits = 0;
    const std::size_t n_points = s.points.size();
    for (std::size_t v = 0; v < n_points; ++v) {
      auto& cs = corners[v];
      if (cs.size() < 2) continue;
      std::sort(cs.begin(), cs.end());
      int first_root = cs.front().first;
      int current_root = first_root;
      int current_vertex = static_cast<int>(v);
      for (const auto& [root, corner] : cs) {
        if (root != current_root) {
          current_root = root;
          s.points.push_back(s.points[v]);
          current_vertex = static_cast<int>(s.points.size()) - 1;
          ++splits;
        }
        if (root != first_root) {
          const auto [f, k] = corner_face[corner];
          s.faces[f][k] = current_vertex;
        }
      }
    }
    rep.split_vertices += splits;
    // Any edge still shared by more than two faces, or by two equally oriented faces, keeps its
    // first face; the others get their own vertices.
    const EdgeTable t2 = build_edges(s, keep);
    std::vector<char> detach(s.faces.size(), 0);
    for (std::size_t e = 0; e < t2.n_edges(); ++e) {
      const std::size_t c = t2.count(e);
      if (c <= 1 || t2.consistent_pair(e)) continue;
      for (std::size_t i = 1; i < c; ++i) detach[t2.rec(e, i).face] = 1;
    }
    std::size_t detached = 0;
    for (std::size_t f = 0; f < s.faces.size(); ++f) {
      if (!detach[f]) continue;
      for (int& v : s.faces[f]) {
        s.points.push_back(s.points[v]);
        v = static_cast<int>(s.points.size()) - 1;
      }
      ++detached;
    }
    rep.detached_faces += detached;
    if (splits == 0 && detached == 0) break;
  }

  // Drop unused vertices, keeping the order of the rest.
  {
    std::vector<int> remap(s.points.size(), -1);
    for (const auto& f : s.faces)
      for (int v : f) remap[v] = 0;
    std::size_t w = 0;
    std::size_t dropped_original = 0;
    for (std::size_t i = 0; i < s.points.size(); ++i) {
      if (remap[i] == -1) {
        if (i < n_points0 && point_ok[i]) ++dropped_original;
        continue;
      }
      remap[i] = static_cast<int>(w);
      s.points[w++] = s.points[i];
    }
    s.points.resize(w);
    for (auto& f : s.faces)
      for (int& v : f) v = remap[v];
    rep.removed_unused_vertices = dropped_original;
  }

  auto say = [&](std::size_t n, const std::string& what) {
    if (n) rep.changes.push_back(what);
  };
  say(rep.removed_invalid_faces, "removed " + plural(rep.removed_invalid_faces, "face", "faces") +
                                     " with an out-of-range index or fewer than 3 corners");
  say(rep.removed_nonfinite_vertices, "removed " + plural(rep.removed_nonfinite_vertices, "vertex", "vertices") +
                                          " with NaN or infinite coordinates and the " +
                                          plural(rep.removed_faces_at_nonfinite, "face", "faces") + " using them");
  say(rep.removed_degenerate_faces, "removed " +
                                        plural(rep.removed_degenerate_faces, "degenerate face", "degenerate faces") +
                                        " (a vertex repeated)");
  say(rep.removed_duplicate_faces,
      "removed " + plural(rep.removed_duplicate_faces, "duplicate face", "duplicate faces"));
  say(rep.removed_zero_area_faces,
      "removed " + plural(rep.removed_zero_area_faces, "zero-area face", "zero-area faces"));
  say(rep.reoriented_faces,
      "flipped " + plural(rep.reoriented_faces, "face", "faces") + " to make the orientation consistent");
  say(rep.split_vertices, "split non-manifold vertices and edges into separate fans (" +
                              plural(rep.split_vertices, "vertex copy", "vertex copies") + " added)");
  say(rep.detached_faces, "detached " + plural(rep.detached_faces, "face", "faces") +
                              " that still clashed on an edge (given their own vertices)");
  say(rep.removed_unused_vertices,
      "removed " + plural(rep.removed_unused_vertices, "unused vertex", "unused vertices"));
  return rep;
}

namespace {

template <class Mesh>
Mesh build_validated(const PolygonSoup& s, const ValidationReport& r, const std::string& what) {
  Mesh mesh;
  mesh.reserve(s.points.size(), r.edges, s.faces.size());
  for (const auto& p : s.points) mesh.add_vertex(p);
  std::vector<typename Mesh::VertexHandle> vh;
  std::size_t failed = 0;
  {
    detail::CaptureOpenMeshMessages quiet;  // failures are counted and reported below
    for (const auto& f : s.faces) {
      vh.clear();
      for (int i : f) vh.push_back(typename Mesh::VertexHandle(i));
      if (!mesh.add_face(vh).is_valid()) ++failed;
    }
  }
  if (failed) {
    // Validation guarantees a manifold, so this means a connectivity case we do not detect.
    throw MeshInputError(what + ": OpenMesh rejected " + std::to_string(failed) +
                         " faces as non-manifold; rerun with --repair.");
  }
  mesh.update_normals();
  return mesh;
}

template <class Mesh>
Mesh build_mesh(const PolygonSoup& s, const std::string& what) {
  const ValidationReport r = validate(s);
  if (!r.ok()) {
    std::string list;
    for (const auto& p : r.problems()) list += (list.empty() ? "" : ", ") + p;
    throw MeshInputError(what + ": cannot build a manifold mesh: " + list + ".");
  }
  return build_validated<Mesh>(s, r, what);
}

}  // namespace

std::size_t triangulate(PolygonSoup& soup) {
  std::size_t split = 0;
  const std::size_t n = soup.faces.size();
  for (std::size_t f = 0; f < n; ++f) {
    if (soup.faces[f].size() <= 3 || !indices_valid(soup.faces[f], soup.points.size())) continue;
    const std::vector<int> poly = soup.faces[f];
    soup.faces[f] = {poly[0], poly[1], poly[2]};
    for (std::size_t k = 2; k + 1 < poly.size(); ++k) soup.faces.push_back({poly[0], poly[k], poly[k + 1]});
    ++split;
  }
  return split;
}

TriMesh build_trimesh(const PolygonSoup& soup, const std::string& what) {
  for (const auto& f : soup.faces) {
    if (f.size() > 3) {
      PolygonSoup tri = soup;
      triangulate(tri);
      return build_mesh<TriMesh>(tri, what);
    }
  }
  return build_mesh<TriMesh>(soup, what);
}
PolyMesh build_polymesh(const PolygonSoup& soup, const std::string& what) { return build_mesh<PolyMesh>(soup, what); }

std::size_t drop_unreferenced_vertices(PolygonSoup& s) {
  const int n = static_cast<int>(s.points.size());
  std::vector<int> remap(s.points.size(), -1);
  for (const auto& f : s.faces)
    for (int v : f) {
      if (v < 0 || v >= n) return 0;  // validate() reports it; renumbering would hide it
      remap[v] = 0;
    }
  std::size_t w = 0;
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    if (remap[i] == -1) continue;
    remap[i] = static_cast<int>(w);
    s.points[w++] = s.points[i];
  }
  const std::size_t dropped = s.points.size() - w;
  if (dropped == 0) return 0;
  s.points.resize(w);
  for (auto& f : s.faces)
    for (int& v : f) v = remap[v];
  return dropped;
}

LoadedTriMesh load_trimesh(const std::string& path, const LoadOptions& options) {
  LoadedTriMesh out;
  PolygonSoup soup = read_polygon_soup(path);
  out.input = validate(soup);
  if (options.drop_unused_vertices) out.dropped_unused_vertices = drop_unreferenced_vertices(soup);
  // The file's own defects, once the points that hold no face are gone.
  const ValidationReport own_report = out.dropped_unused_vertices ? validate(soup) : out.input;
  out.triangulated_polygons = triangulate(soup);
  const ValidationReport triangulated = out.triangulated_polygons ? validate(soup) : own_report;
  if (!triangulated.ok()) {
    if (!options.repair) {
      std::string list;
      // Name the file's own defects; only a clean polygon file is judged after triangulation.
      const bool own = !own_report.ok();
      for (const auto& p : (own ? own_report : triangulated).problems()) list += (list.empty() ? "" : ", ") + p;
      throw MeshInputError(path + ": refused: " + list + (own ? "" : " after triangulating its polygons") +
                           " (rerun with --repair to fix this).");
    }
    out.repair = repair(soup);
    out.result = validate(soup);
    if (!out.result.ok()) {
      std::string list;
      for (const auto& p : out.result.problems()) list += (list.empty() ? "" : ", ") + p;
      throw MeshInputError(path + ": nothing usable is left after repair: " + list + ".");
    }
  } else {
    out.result = triangulated;
  }
  out.mesh = build_validated<TriMesh>(soup, out.result, path);  // already triangulated and validated
  return out;
}

}  // namespace fires::geometry
