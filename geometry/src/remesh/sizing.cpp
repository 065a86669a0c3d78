#include "fires/geometry/remesh/sizing.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <stdexcept>

#include "fires/geometry/coordinates.hpp"
#include "fires/geometry/curvature.hpp"
#include "fires/geometry/vertex_area.hpp"

namespace fires::geometry {
namespace {

void require_matching(const TriMesh& mesh, const MeshFeatures& f, const char* who) {
  require_compact(mesh, who);
  if (f.role.size() != mesh.n_vertices() || f.edge.size() != mesh.n_edges())
    throw std::invalid_argument(std::string(who) + ": the features were detected on another mesh");
}

}  // namespace

double edge_length_for_error(double kappa, double error) {
  if (!(kappa > 0)) return std::numeric_limits<double>::infinity();
  const double s = 6.0 * error / kappa - 3.0 * error * error;
  return s > 0 ? std::sqrt(s) : 0.0;
}

Eigen::VectorXd sizing_curvature(const TriMesh& mesh, const MeshFeatures& f, int smoothing) {
  require_matching(mesh, f, "sizing_curvature");
  if (smoothing < 0) throw std::invalid_argument("sizing_curvature: smoothing must be non-negative");
  const Eigen::Index n = static_cast<Eigen::Index>(mesh.n_vertices());
  const PrincipalCurvatures pc = principal_curvatures(mesh);
  const Eigen::VectorXd area = vertex_areas(mesh);
  Eigen::VectorXd kappa(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double k = std::max(std::abs(pc.k1[i]), std::abs(pc.k2[i]));
    kappa[i] = std::isfinite(k) ? k : 0.0;
  }
  auto is_free = [&](int i) { return f.role[i] == FeatureRole::Free; };
  // 1-ring area-weighted averages among non-feature vertices.
  for (int pass = 0; pass < smoothing; ++pass) {
    Eigen::VectorXd next = kappa;
    for (const auto v : mesh.vertices()) {
      if (!is_free(v.idx())) continue;
      double sum = area[v.idx()] * kappa[v.idx()], weight = area[v.idx()];
      for (const auto w : mesh.vv_range(v)) {
        if (!is_free(w.idx())) continue;
        sum += area[w.idx()] * kappa[w.idx()];
        weight += area[w.idx()];
      }
      next[v.idx()] = weight > 0 ? sum / weight : kappa[v.idx()];
    }
    kappa = next;
  }
  // Feature vertices: the polyline's curvature and the non-feature neighbours' curvature.
  Eigen::VectorXd out = kappa;
  for (const auto v : mesh.vertices()) {
    if (is_free(v.idx())) continue;
    double k = 0;
    std::vector<TriMesh::VertexHandle> along;
    for (const auto h : mesh.voh_range(v)) {
      const auto w = mesh.to_vertex_handle(h);
      if (f.edge[mesh.edge_handle(h).idx()])
        along.push_back(w);
      else if (is_free(w.idx()))
        k = std::max(k, kappa[w.idx()]);
    }
    if (along.size() == 2) {
      const Vec3 a = mesh.point(v) - mesh.point(along[0]), b = mesh.point(along[1]) - mesh.point(v);
      const double la = a.norm(), lb = b.norm();
      if (la > 0 && lb > 0) {
        const double turn = std::acos(std::clamp(OpenMesh::dot(a, b) / (la * lb), -1.0, 1.0));
        if (f.role[v.idx()] != FeatureRole::Corner) k = std::max(k, turn / (0.5 * (la + lb)));
      }
    }
    out[v.idx()] = k;
  }
  return out;
}

Eigen::VectorXd curvature_sizing(const TriMesh& mesh, const MeshFeatures& f, const Eigen::VectorXd& kappa,
                                 const SizingOptions& o) {
  require_matching(mesh, f, "curvature_sizing");
  if (!(o.error > 0) || !std::isfinite(o.error))
    throw std::invalid_argument("sizing: the error bound must be positive");
  if (!(o.min_length > 0) || !(o.max_length >= o.min_length) || !std::isfinite(o.max_length))
    throw std::invalid_argument("sizing: need 0 < minimum edge length <= maximum edge length");
  if (!(o.gradation > 0) || !std::isfinite(o.gradation))
    throw std::invalid_argument("sizing: the gradation must be positive");
  if (kappa.size() != static_cast<Eigen::Index>(mesh.n_vertices()))
    throw std::invalid_argument("sizing: one curvature per vertex is needed");
  const Eigen::Index n = kappa.size();
  Eigen::VectorXd l(n);
  for (Eigen::Index i = 0; i < n; ++i)
    l[i] = std::clamp(edge_length_for_error(kappa[i], o.error), o.min_length, o.max_length);
  // Creases of the piecewise-linear input that are not features (sizing.hpp): l ≤ 4ε / sin θ
  // where both faces reach at least 2ε / sin θ from the crease.
  if (o.creases) {
    const std::vector<double> dihedral = dihedral_angles(mesh);
    for (const auto e : mesh.edges()) {
      if (f.edge[e.idx()] || mesh.is_boundary(e)) continue;
      const double s = std::sin(dihedral[e.idx()]);
      if (!(s > 0)) continue;
      const TriMesh::HalfedgeHandle h0 = mesh.halfedge_handle(e, 0), h1 = mesh.halfedge_handle(e, 1);
      const Vec3 a = mesh.point(mesh.from_vertex_handle(h0)), b = mesh.point(mesh.to_vertex_handle(h0));
      const double len = (b - a).norm();
      if (!(len > 0)) continue;
      double arm = std::numeric_limits<double>::infinity();
      for (const auto h : {h0, h1}) {
        const Vec3 c = mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h)));
        arm = std::min(arm, OpenMesh::cross(b - a, c - a).norm() / len);
      }
      if (!(arm * s > 2.0 * o.error)) continue;
      const double bound = std::clamp(4.0 * o.error / s, o.min_length, o.max_length);
      for (const auto v : {mesh.from_vertex_handle(h0), mesh.to_vertex_handle(h0)})
        l[v.idx()] = std::min(l[v.idx()], bound);
    }
  }
  // Pinned vertices and corners: at most the mean of their chords to the neighbouring kept
  // polyline vertices.
  for (const auto& chain : f.polylines) {
    std::vector<int> kept;
    for (std::size_t k = 0; k < chain.size(); ++k)
      if (f.role[chain[k]] >= FeatureRole::Pinned) kept.push_back(chain[k]);
    if (kept.size() < 2) continue;
    auto p = [&](int i) { return mesh.point(TriMesh::VertexHandle(i)); };
    for (std::size_t k = 0; k < kept.size(); ++k) {
      double sum = 0;
      int count = 0;
      if (k > 0) sum += (p(kept[k]) - p(kept[k - 1])).norm(), ++count;
      if (k + 1 < kept.size()) sum += (p(kept[k + 1]) - p(kept[k])).norm(), ++count;
      if (count) l[kept[k]] = std::clamp(std::min(l[kept[k]], sum / count), o.min_length, o.max_length);
    }
  }
  grade_sizing(mesh, l, o.gradation);
  return l;
}

void grade_sizing(const TriMesh& mesh, Eigen::VectorXd& l, double gradation) {
  require_compact(mesh, "grade_sizing");
  if (l.size() != static_cast<Eigen::Index>(mesh.n_vertices()))
    throw std::invalid_argument("grade_sizing: one length per vertex is needed");
  const Eigen::Index n = l.size();
  // Gradation: Dijkstra from the smallest targets, l_j ≤ l_i + γ |X_i − X_j|.
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  for (Eigen::Index i = 0; i < n; ++i) queue.push({l[i], static_cast<int>(i)});
  std::vector<char> done(n, 0);
  while (!queue.empty()) {
    const auto [li, i] = queue.top();
    queue.pop();
    if (done[i] || li > l[i]) continue;
    done[i] = 1;
    const auto v = TriMesh::VertexHandle(i);
    for (const auto w : mesh.vv_range(v)) {
      const double bound = li + gradation * (mesh.point(w) - mesh.point(v)).norm();
      if (bound < l[w.idx()]) {
        l[w.idx()] = bound;
        queue.push({bound, w.idx()});
      }
    }
  }
}

double predicted_vertex_count(const TriMesh& mesh, const Eigen::VectorXd& sizing) {
  double count = 0;
  for (const auto fh : mesh.faces()) {
    if (mesh.status(fh).deleted()) continue;
    Vec3 p[3];
    double inv = 0;
    int k = 0;
    for (const auto v : mesh.fv_range(fh)) {
      p[k++] = mesh.point(v);
      const double l = sizing[v.idx()];
      inv += 1.0 / (l * l);
    }
    const double area = 0.5 * OpenMesh::cross(p[1] - p[0], p[2] - p[0]).norm();
    count += area * (inv / 3.0) * 2.0 / std::sqrt(3.0);
  }
  return count;
}

}  // namespace fires::geometry
