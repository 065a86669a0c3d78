// Session measures (fires/sketch/measures.hpp).
#include "fires/sketch/measures.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <stdexcept>

#include "fires/geometry/iss/session.hpp"
#include "fires/geometry/simplify/triangle_bvh.hpp"

namespace fires::sketch {

namespace {

geometry::Vec3 to_vec3(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

double nearest_rank(const std::vector<double>& sorted, double q) {
  const auto n = sorted.size();
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(n)));
  return sorted[std::clamp<std::size_t>(rank, 1, n) - 1];
}

/// Fan triangulation of every face.
std::vector<std::array<int, 3>> triangles_of(const geometry::ControlMesh& m) {
  std::vector<std::array<int, 3>> t;
  for (int f = 0; f < m.num_faces(); ++f) {
    const auto loop = m.face(f);
    for (std::size_t k = 1; k + 1 < loop.size(); ++k) t.push_back({loop[0], loop[k], loop[k + 1]});
  }
  return t;
}

std::vector<double> distances(const std::vector<geometry::Vec3>& points, const geometry::TriangleBVH& tree) {
  std::vector<double> d;
  d.reserve(points.size());
  int hint = -1;
  for (const auto& p : points) {
    const auto hit = tree.closest(p, hint);
    hint = hit.triangle;
    d.push_back(std::sqrt(hit.distance_sq));
  }
  return d;
}

}  // namespace

DistanceSummary summarize(std::vector<double> v) {
  DistanceSummary s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.samples = v.size();
  s.mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  s.p95 = nearest_rank(v, 0.95);
  s.max = v.back();
  return s;
}

PercentileSummary percentiles(std::vector<double> v) {
  PercentileSummary s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.samples = v.size();
  s.p50 = nearest_rank(v, 0.5);
  s.p95 = nearest_rank(v, 0.95);
  s.max = v.back();
  return s;
}

SurfaceAccuracy measure_accuracy(const geometry::ControlMesh& surface, const motion::TruthShape& truth,
                                 double truth_spacing) {
  if (surface.num_faces() == 0) throw std::invalid_argument("measure_accuracy: the surface has no face");
  const motion::TruthMesh tm = truth.enclosed_mesh(truth_spacing);
  std::vector<geometry::Vec3> truth_points;
  for (const auto& p : tm.vertices) truth_points.push_back(to_vec3(p));
  // Only vertices the enclosed triangles use are samples of the enclosed part.
  std::vector<char> used(tm.vertices.size(), 0);
  for (const auto& t : tm.triangles)
    for (int k : t) used[k] = 1;
  std::vector<geometry::Vec3> truth_samples;
  for (std::size_t i = 0; i < truth_points.size(); ++i)
    if (used[i]) truth_samples.push_back(truth_points[i]);
  const geometry::TriangleBVH truth_tree(truth_points, tm.triangles);
  const geometry::TriangleBVH surface_tree(surface.points, triangles_of(surface));
  SurfaceAccuracy a;
  std::vector<char> on_face(surface.points.size(), 0);
  for (int v : surface.face_vertices) on_face[v] = 1;
  std::vector<geometry::Vec3> surface_samples;
  for (std::size_t i = 0; i < surface.points.size(); ++i)
    if (on_face[i]) surface_samples.push_back(surface.points[i]);
  a.surface_to_truth = summarize(distances(surface_samples, truth_tree));
  a.truth_to_surface = summarize(distances(truth_samples, surface_tree));
  return a;
}

SurfaceTopology surface_topology(const geometry::ControlMesh& m) {
  SurfaceTopology t;
  t.vertices = m.points.size();
  t.faces = static_cast<std::size_t>(m.num_faces());
  std::map<std::pair<int, int>, int> uses;
  std::vector<int> parent(m.points.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (int f = 0; f < m.num_faces(); ++f) {
    const auto loop = m.face(f);
    for (std::size_t k = 0; k < loop.size(); ++k) {
      const int a = loop[k], b = loop[(k + 1) % loop.size()];
      ++uses[{std::min(a, b), std::max(a, b)}];
      parent[find(a)] = find(b);
    }
  }
  t.edges = uses.size();
  // Boundary loops: components of the graph of edges used once.
  std::map<int, int> bparent;
  std::function<int(int)> bfind = [&](int x) {
    auto it = bparent.find(x);
    if (it == bparent.end()) return bparent[x] = x;
    return it->second == x ? x : it->second = bfind(it->second);
  };
  for (const auto& [e, n] : uses)
    if (n == 1) bparent[bfind(e.first)] = bfind(e.second);
  std::size_t loops = 0;
  for (const auto& [v, p] : bparent) loops += bfind(v) == v;
  t.boundary_loops = loops;
  std::vector<char> has_face(m.points.size(), 0);
  for (int v : m.face_vertices) has_face[v] = 1;
  std::size_t comps = 0;
  for (std::size_t v = 0; v < m.points.size(); ++v) comps += has_face[v] && find(static_cast<int>(v)) == int(v);
  t.components = comps;
  std::size_t used_vertices = 0;
  for (char c : has_face) used_vertices += c;
  t.euler_characteristic = static_cast<long>(used_vertices) - static_cast<long>(t.edges) + static_cast<long>(t.faces);
  t.genus = (2 * static_cast<long>(comps) - t.euler_characteristic - static_cast<long>(loops)) / 2;
  return t;
}

TrueCurvesNetwork network_from_true_curves(const motion::Session& session, const motion::CompiledSession& compiled) {
  namespace iss = geometry::iss;
  iss::IssSession net;
  TrueCurvesNetwork out;
  // What the editor's multi-stroke tools collect (docs/interaction.md §4), fed with the true curves.
  motion::PenTool collecting = motion::PenTool::Draw;
  std::vector<iss::CurveInput> profiles, spines, glue_curves;
  std::vector<Eigen::Vector3d> picks;
  auto clear = [&] { profiles.clear(), spines.clear(), glue_curves.clear(), picks.clear(); };
  auto apply = [&](const iss::Operation& op, const std::string& stroke) {
    const auto r = net.apply(op);
    if (!r.applied) out.rejected.push_back("stroke '" + stroke + "': " + r.rule + ": " + r.text);
  };
  for (std::size_t i = 0; i < compiled.strokes.size() && i < session.strokes.size(); ++i) {
    const auto& st = session.strokes[i];
    const auto& cs = compiled.strokes[i];
    const bool sharp = std::find(st.during.begin(), st.during.end(), motion::PenAction::MarkSharp) != st.during.end();
    const iss::CurveInput curve(cs.true_curve, sharp);
    if (cs.tool != collecting) clear(), collecting = cs.tool;
    switch (cs.tool) {
      case motion::PenTool::Draw:
      case motion::PenTool::Insert:
        if (!cs.tap) apply(iss::InsertOp{curve, std::nullopt}, st.name);
        break;
      case motion::PenTool::Hole:
        if (!cs.tap) apply(iss::HoleOp{curve, std::nullopt}, st.name);
        break;
      case motion::PenTool::Skin:
        if (st.closed) {
          if (!spines.empty()) clear();  // a profile after a spine starts again, as the editor does
          profiles.push_back(curve);
        } else if (!cs.tap && profiles.size() >= 2) {
          spines.push_back(curve);
          if (spines.size() == 2) {
            iss::SkinOp op;
            op.input.profiles = profiles;
            op.input.spines = {spines[0], spines[1]};
            apply(op, st.name);
            clear();
          }
        }
        break;
      case motion::PenTool::Glue:
        if (!cs.tap) {
          if (glue_curves.size() < 2) glue_curves.push_back(curve);
        } else if (glue_curves.size() == 2) {
          Eigen::Vector3d c = Eigen::Vector3d::Zero();  // a tap picks at its centroid
          for (const auto& p : cs.true_curve) c += p;
          picks.push_back(c / static_cast<double>(cs.true_curve.size()));
          if (picks.size() == 2) {
            iss::GlueOp op;
            op.input.c1 = glue_curves[0];
            op.input.c2 = glue_curves[1];
            op.input.halves = {picks[0], picks[1]};
            apply(op, st.name);
            clear();
          }
        }
        break;
      default:
        out.rejected.push_back("stroke '" + st.name + "': tool " + motion::pen_tool_name(cs.tool) +
                               " is not replayed on the true curves");
    }
  }
  out.network = net.network();
  return out;
}

std::vector<StrokeLatency> stroke_latencies(const std::vector<std::int64_t>& releases,
                                            const std::vector<std::int64_t>& curves_ns,
                                            const std::vector<Publication>& networks,
                                            const std::vector<Publication>& surfaces,
                                            const std::vector<std::pair<std::uint64_t, std::int64_t>>& snapshots) {
  std::vector<StrokeLatency> out;
  for (std::size_t i = 0; i < releases.size(); ++i) {
    StrokeLatency l;
    l.release_ns = releases[i];
    const std::int64_t next = i + 1 < releases.size() ? releases[i + 1] : std::numeric_limits<std::int64_t>::max();
    for (const auto c : curves_ns)
      if (c > l.release_ns && c < next) {
        l.to_curve_s = 1e-9 * static_cast<double>(c - l.release_ns);
        break;
      }
    // The stroke's edit: the first network after its release and before the next release.
    for (const auto& n : networks)
      if (n.publish_ns > l.release_ns && n.publish_ns < next) {
        l.network_revision = n.revision;
        l.to_network_s = 1e-9 * static_cast<double>(n.publish_ns - l.release_ns);
        break;
      }
    if (l.network_revision > 0) {
      std::optional<std::uint64_t> surface_revision;
      for (const auto& s : surfaces)
        if (s.source_revision >= l.network_revision && s.publish_ns > l.release_ns) {
          l.to_surface_s = 1e-9 * static_cast<double>(s.publish_ns - l.release_ns);
          surface_revision = s.revision;
          break;
        }
      if (surface_revision) {
        std::optional<std::pair<std::uint64_t, std::int64_t>> best;
        for (const auto& sn : snapshots)
          if (sn.first >= *surface_revision && (!best || sn.first < best->first)) best = sn;
        if (best) l.to_snapshot_s = 1e-9 * static_cast<double>(best->second - l.release_ns);
      }
    }
    out.push_back(l);
  }
  return out;
}

}  // namespace fires::sketch
