#include "fires/geometry/remesh/remesh_metrics.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <utility>
#include <vector>

#include "fires/geometry/coordinates.hpp"
#include "fires/geometry/curvature.hpp"
#include "fires/geometry/mesh_measures.hpp"
#include "fires/geometry/remesh/features.hpp"
#include "fires/geometry/simplify/triangle_bvh.hpp"
#include "fires/geometry/vertex_area.hpp"

namespace fires::geometry {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A small static kd-tree for nearest-vertex queries.
class PointTree {
 public:
  explicit PointTree(std::vector<Vec3> p) : p_(std::move(p)), idx_(p_.size()) {
    std::iota(idx_.begin(), idx_.end(), 0);
    build(0, static_cast<int>(idx_.size()), 0);
  }
  int nearest(const Vec3& q) const {
    int best = -1;
    double best_d = std::numeric_limits<double>::infinity();
    search(0, static_cast<int>(idx_.size()), 0, q, best, best_d);
    return best;
  }

 private:
  void build(int lo, int hi, int depth) {
    if (hi - lo <= 8) return;
    const int axis = depth % 3, mid = (lo + hi) / 2;
    std::nth_element(idx_.begin() + lo, idx_.begin() + mid, idx_.begin() + hi,
                     [&](int a, int b) { return p_[a][axis] < p_[b][axis]; });
    build(lo, mid, depth + 1);
    build(mid + 1, hi, depth + 1);
  }
  void search(int lo, int hi, int depth, const Vec3& q, int& best, double& best_d) const {
    if (hi - lo <= 8) {
      for (int k = lo; k < hi; ++k) {
        const double d = (p_[idx_[k]] - q).sqrnorm();
        if (d < best_d) best_d = d, best = idx_[k];
      }
      return;
    }
    const int axis = depth % 3, mid = (lo + hi) / 2;
    const Vec3& m = p_[idx_[mid]];
    const double d = (m - q).sqrnorm();
    if (d < best_d) best_d = d, best = idx_[mid];
    const double diff = q[axis] - m[axis];
    if (diff < 0) {
      search(lo, mid, depth + 1, q, best, best_d);
      if (diff * diff < best_d) search(mid + 1, hi, depth + 1, q, best, best_d);
    } else {
      search(mid + 1, hi, depth + 1, q, best, best_d);
      if (diff * diff < best_d) search(lo, mid, depth + 1, q, best, best_d);
    }
  }
  std::vector<Vec3> p_;
  std::vector<int> idx_;
};

void require_usable(const TriMesh& m, const char* who) {
  require_compact(m, who);
  if (m.n_faces() == 0) throw std::invalid_argument(std::string(who) + ": a mesh has no faces");
}

Eigen::VectorXd local_edge_variance(const TriMesh& m) {
  Eigen::VectorXd v = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(m.n_vertices()));
  for (const auto vh : m.vertices()) {
    double mean = 0;
    int d = 0;
    for (const auto h : m.voh_range(vh)) mean += m.calc_edge_length(h), ++d;
    if (!d) continue;
    mean /= d;
    double s = 0;
    for (const auto h : m.voh_range(vh)) {
      const double e = m.calc_edge_length(h) - mean;
      s += e * e;
    }
    v[vh.idx()] = s / d;
  }
  return v;
}

double sum_of_squares_about_mean(const Eigen::VectorXd& a, const std::vector<char>& use) {
  double mean = 0;
  int n = 0;
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (use[i]) mean += a[i], ++n;
  if (!n) return 0;
  mean /= n;
  double s = 0;
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (use[i]) s += (a[i] - mean) * (a[i] - mean);
  return s;
}

std::vector<Vec3> sample_points(const TriMesh& m) {
  std::vector<Vec3> s;
  s.reserve(m.n_vertices() + m.n_edges() + m.n_faces());
  for (const auto v : m.vertices()) s.push_back(m.point(v));
  for (const auto e : m.edges()) {
    const auto h = m.halfedge_handle(e, 0);
    s.push_back(0.5 * (m.point(m.from_vertex_handle(h)) + m.point(m.to_vertex_handle(h))));
  }
  for (const auto f : m.faces()) {
    Vec3 c(0, 0, 0);
    for (const auto v : m.fv_range(f)) c += m.point(v);
    s.push_back(c / 3.0);
  }
  return s;
}

}  // namespace

RegularizationMetrics regularization_metrics(const TriMesh& original, const TriMesh& result) {
  require_usable(original, "regularization_metrics");
  require_usable(result, "regularization_metrics");
  RegularizationMetrics r;
  const Eigen::VectorXd A0 = vertex_areas(original), A = vertex_areas(result);
  r.area_variance_original = (A0.array() - A0.mean()).square().sum();
  r.area_variance = (A.array() - A.mean()).square().sum();
  r.delta_var_a_pct = r.area_variance_original > 0
                          ? 100.0 * std::abs(r.area_variance - r.area_variance_original) / r.area_variance_original
                          : 0;

  std::vector<Vec3> pts;
  pts.reserve(result.n_vertices());
  for (const auto v : result.vertices()) pts.push_back(result.point(v));
  const PointTree tree(pts);
  std::vector<int> pair(original.n_vertices());
  for (const auto v : original.vertices()) pair[v.idx()] = tree.nearest(original.point(v));

  const Eigen::VectorXd H0 = mean_curvature(original), H = mean_curvature(result);
  std::vector<char> in0(original.n_vertices(), 1), in(result.n_vertices(), 1);
  for (const auto v : original.vertices()) in0[v.idx()] = !original.is_boundary(v);
  for (const auto v : result.vertices()) in[v.idx()] = !result.is_boundary(v);
  double num = 0, den = 0;
  for (const auto v : original.vertices()) {
    if (!in0[v.idx()] || !in[pair[v.idx()]]) continue;
    const double d = H[pair[v.idx()]] - H0[v.idx()];
    num += d * d;
    den += H0[v.idx()] * H0[v.idx()];
  }
  r.delta_h_pct = den > 0 ? 100.0 * std::sqrt(num / den) : 0;
  const double vh0 = sum_of_squares_about_mean(H0, in0), vh = sum_of_squares_about_mean(H, in);
  r.delta_var_h_pct = vh0 > 0 ? 100.0 * std::abs(vh - vh0) / vh0 : 0;

  const Eigen::VectorXd E0 = local_edge_variance(original), E = local_edge_variance(result);
  r.paired_by_index = original.n_vertices() == result.n_vertices() && original.n_faces() == result.n_faces();
  num = den = 0;
  for (const auto v : original.vertices()) {
    const int j = r.paired_by_index ? v.idx() : pair[v.idx()];
    const double d = E[j] - E0[v.idx()];
    num += d * d;
    den += E0[v.idx()] * E0[v.idx()];
  }
  r.delta_var_e_pct = den > 0 ? 100.0 * std::sqrt(num / den) : 0;

  const TriangleBVH surface(result);
  double sum = 0;
  int hint = -1;
  for (const auto v : original.vertices()) {
    const auto hit = surface.closest(original.point(v), hint);
    hint = hit.triangle;
    sum += std::sqrt(hit.distance_sq);
  }
  r.mean_distance = sum / static_cast<double>(original.n_vertices());
  const double diag = bounding_box_diagonal(original), ebar = edge_lengths(original).mean;
  r.mean_distance_diagonal = diag > 0 ? r.mean_distance / diag : 0;
  r.mean_distance_edge = ebar > 0 ? r.mean_distance / ebar : 0;
  return r;
}

SampledDistance sampled_distance(const TriMesh& from, const TriMesh& to) {
  if (to.n_faces() == 0) throw std::invalid_argument("sampled_distance: the target mesh has no faces");
  const TriangleBVH surface(to);
  const std::vector<Vec3> s = sample_points(from);
  SampledDistance d;
  d.samples = s.size();
  int hint = -1;
  double sum = 0;
  for (const Vec3& p : s) {
    const auto hit = surface.closest(p, hint);
    hint = hit.triangle;
    const double dist = std::sqrt(hit.distance_sq);
    sum += dist;
    d.max = std::max(d.max, dist);
  }
  d.mean = s.empty() ? 0 : sum / static_cast<double>(s.size());
  return d;
}

MeshQuality mesh_quality(const TriMesh& mesh, double feature_angle_deg, double sector_angle_deg) {
  require_usable(mesh, "mesh_quality");
  MeshQuality q;
  q.vertices = mesh.n_vertices();
  q.faces = mesh.n_faces();
  FeatureOptions fo;
  fo.angle_deg = feature_angle_deg;
  const MeshFeatures features = detect_features(mesh, fo);
  const auto sectors = narrow_feature_sectors(mesh, features, sector_angle_deg * kPi / 180.0);
  q.narrow_sectors = sectors.size();
  // Excused: every angle of the faces inside a narrow sector where the wedge is narrower than two
  // edge lengths — faces reached from the sector's faces across non-feature edges whose vertices
  // are all within 2ē/θ of the corner (ē the mean length of the corner's edges in the sector, θ
  // the sector angle) — and of the faces spanning the wedge with all three vertices on feature
  // curves. No triangulation that keeps the curves can give those faces large angles.
  std::vector<char> strip(mesh.n_faces(), 0);
  q.smallest_sector_deg = 0;
  for (const auto& s : sectors) {
    const Vec3 corner = mesh.point(TriMesh::VertexHandle(s.vertex));
    double elen = 0;
    int count = 0;
    for (int f : s.faces)
      for (const auto w : mesh.fv_range(TriMesh::FaceHandle(f)))
        if (w.idx() != s.vertex) elen += (mesh.point(w) - corner).norm(), ++count;
    const double reach = count ? 2.0 * (elen / count) / s.angle : 0.0;
    std::vector<int> stack;
    for (int f : s.faces) {
      strip[f] = 1;
      stack.push_back(f);
    }
    while (!stack.empty()) {
      const TriMesh::FaceHandle f(stack.back());
      stack.pop_back();
      for (const auto h : mesh.fh_range(f)) {
        if (features.edge[mesh.edge_handle(h).idx()]) continue;
        const auto g = mesh.opposite_face_handle(h);
        if (!g.is_valid() || strip[g.idx()]) continue;
        bool on_curves = true, near = true;
        for (const auto w : mesh.fv_range(g)) {
          on_curves = on_curves && features.role[w.idx()] != FeatureRole::Free;
          near = near && (mesh.point(w) - corner).norm() <= reach;
        }
        if (!on_curves && !near) continue;
        strip[g.idx()] = 1;
        stack.push_back(g.idx());
      }
    }
    const double deg = s.angle * 180.0 / kPi;
    q.smallest_sector_deg = q.smallest_sector_deg == 0 ? deg : std::min(q.smallest_sector_deg, deg);
  }
  double mn = 180, mx = 0, mn_out = 180;
  std::size_t below = 0, angles = 0;
  for (const auto f : mesh.faces()) {
    TriMesh::VertexHandle v[3];
    int k = 0;
    for (const auto w : mesh.fv_range(f)) v[k++] = w;
    for (int c = 0; c < 3; ++c) {
      const Vec3 a = mesh.point(v[(c + 1) % 3]) - mesh.point(v[c]), b = mesh.point(v[(c + 2) % 3]) - mesh.point(v[c]);
      const double na = a.norm(), nb = b.norm();
      const double ang =
          (na > 0 && nb > 0) ? std::acos(std::clamp(OpenMesh::dot(a, b) / (na * nb), -1.0, 1.0)) * 180.0 / kPi : 0.0;
      mn = std::min(mn, ang);
      mx = std::max(mx, ang);
      below += ang < 30.0;
      ++angles;
      if (!strip[f.idx()]) mn_out = std::min(mn_out, ang);
    }
  }
  q.min_angle_deg = mn;
  q.max_angle_deg = mx;
  q.min_angle_outside_sectors_deg = mn_out;
  q.below_30_pct = angles ? 100.0 * static_cast<double>(below) / static_cast<double>(angles) : 0;
  std::size_t interior = 0, six = 0;
  for (const auto v : mesh.vertices()) {
    if (mesh.is_boundary(v)) continue;
    ++interior;
    six += mesh.valence(v) == 6;
  }
  q.valence6_pct = interior ? 100.0 * static_cast<double>(six) / static_cast<double>(interior) : 0;
  return q;
}

}  // namespace fires::geometry
