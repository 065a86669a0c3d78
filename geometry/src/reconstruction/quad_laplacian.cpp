#include "fires/geometry/reconstruction/quad_laplacian.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "fires/geometry/laplacian.hpp"

namespace fires::geometry {

namespace {

Eigen::Vector3d row(const Coordinates& x, int i) { return x.row(i).transpose(); }

// Index of entry (r, c) in the value array of a compressed column-major matrix.
int slot_of(const SparseMatrix& m, int r, int c) {
  const int* begin = m.innerIndexPtr() + m.outerIndexPtr()[c];
  const int* end = m.innerIndexPtr() + m.outerIndexPtr()[c + 1];
  const int* it = std::lower_bound(begin, end, r);
  if (it == end || *it != r) throw std::logic_error("QuadLaplacian: entry missing from the pattern");
  return static_cast<int>(it - m.innerIndexPtr());
}

}  // namespace

Coordinates to_coordinates(const std::vector<Vec3>& points) {
  Coordinates x(points.size(), 3);
  for (std::size_t i = 0; i < points.size(); ++i) x.row(i) << points[i][0], points[i][1], points[i][2];
  return x;
}

std::vector<Vec3> to_points(const Coordinates& x) {
  std::vector<Vec3> out(x.rows());
  for (Eigen::Index i = 0; i < x.rows(); ++i) out[i] = Vec3(x(i, 0), x(i, 1), x(i, 2));
  return out;
}

QuadLaplacian::QuadLaplacian(const ControlMesh& topology, QuadTriangulation mode) : mode_(mode) {
  const int n = topology.num_vertices();
  std::map<std::pair<int, int>, int> edge_use;
  for (int f = 0; f < topology.num_faces(); ++f) {
    const auto loop = topology.face(f);
    if (loop.size() != 3 && loop.size() != 4)
      throw std::invalid_argument("QuadLaplacian: face " + std::to_string(f) + " has " + std::to_string(loop.size()) +
                                  " corners (only triangles and quads)");
    for (int v : loop)
      if (v < 0 || v >= n) throw std::invalid_argument("QuadLaplacian: a face refers to a missing vertex");
    faces_.emplace_back(loop.begin(), loop.end());
    const int m = static_cast<int>(loop.size());
    for (int k = 0; k < m; ++k) ++edge_use[std::minmax(loop[k], loop[(k + 1) % m])];
    auto add_triangle = [&](int a, int b, int c, double w, int quad, int diagonal) {  // the three rows of abc
      triangles_.push_back({a, b, c, w, quad, diagonal, 0, 0, 0});
      triangles_.push_back({b, c, a, w, quad, diagonal, 0, 0, 0});
      triangles_.push_back({c, a, b, w, quad, diagonal, 0, 0, 0});
    };
    if (m == 3) {
      add_triangle(loop[0], loop[1], loop[2], 1.0, -1, 0);
    } else {
      const int q = static_cast<int>(quads_.size());
      quads_.push_back({loop[0], loop[1], loop[2], loop[3]});
      add_triangle(loop[0], loop[1], loop[2], 0.5, q, 0);  // diagonal 0: a-c
      add_triangle(loop[0], loop[2], loop[3], 0.5, q, 0);
      add_triangle(loop[0], loop[1], loop[3], 0.5, q, 1);  // diagonal 1: b-d
      add_triangle(loop[1], loop[2], loop[3], 0.5, q, 1);
    }
  }
  // Pattern: every pair of vertices sharing a face, and the diagonal.
  std::vector<Eigen::Triplet<double>> pattern;
  for (const auto& f : faces_)
    for (int a : f)
      for (int b : f) pattern.emplace_back(a, b, 0.0);
  for (int i = 0; i < n; ++i) pattern.emplace_back(i, i, 0.0);
  lbar_.resize(n, n);
  lbar_.setFromTriplets(pattern.begin(), pattern.end());
  lbar_.makeCompressed();
  for (auto& t : triangles_) {
    t.slot_ij = slot_of(lbar_, t.i, t.j);
    t.slot_ik = slot_of(lbar_, t.i, t.k);
    t.slot_ii = slot_of(lbar_, t.i, t.i);
  }
  boundary_.assign(n, 0);
  for (const auto& [e, uses] : edge_use)
    if (uses == 1) boundary_[e.first] = boundary_[e.second] = 1;
  area_ = Eigen::VectorXd::Zero(n);
  voronoi_ = Eigen::VectorXd::Zero(n);
  quad_weight_.assign(quads_.size(), 0.5);
  normal_ = Coordinates::Zero(n, 3);
}

void QuadLaplacian::assemble(const Coordinates& x) {
  const int n = size();
  if (x.rows() != n) throw std::invalid_argument("QuadLaplacian::assemble: wrong number of points");
  double* value = lbar_.valuePtr();
  std::fill(value, value + lbar_.nonZeros(), 0.0);
  area_.setZero();
  voronoi_.setZero();
  // Weight of diagonal a-c per quad: 1 when it is the Delaunay diagonal (the angles at b and d,
  // opposite it, sum to less than those at a and c), 0 when b-d is, blended linearly within
  // ±kBlend of a tie so the operator changes continuously with the shape (a rectangle gets ½ each).
  constexpr double kBlend = 10.0 * M_PI / 180.0;
  for (std::size_t q = 0; q < quads_.size(); ++q) {
    const auto& v = quads_[q];
    if (mode_ == QuadTriangulation::BothDiagonals) {
      quad_weight_[q] = 0.5;
      continue;
    }
    double angle[4];
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d p = row(x, v[k]), prev = row(x, v[(k + 3) % 4]), next = row(x, v[(k + 1) % 4]);
      const Eigen::Vector3d e1 = prev - p, e2 = next - p;
      angle[k] = std::atan2(e1.cross(e2).norm(), e1.dot(e2));
    }
    const double delta = (angle[0] + angle[2]) - (angle[1] + angle[3]);
    quad_weight_[q] = std::clamp(0.5 + delta / (2 * kBlend), 0.0, 1.0);
  }
  for (const auto& tri : triangles_) {
    RowTriangle t = tri;
    if (t.quad >= 0) t.weight = t.diagonal == 0 ? quad_weight_[t.quad] : 1.0 - quad_weight_[t.quad];
    if (t.weight == 0) continue;
    const Vec3 pi = to_vec3(row(x, t.i)), pj = to_vec3(row(x, t.j)), pk = to_vec3(row(x, t.k));
    const auto cot = triangle_cotangents(pi, pj, pk);  // at i, j, k
    value[t.slot_ij] += t.weight * cot[2];
    value[t.slot_ik] += t.weight * cot[1];
    value[t.slot_ii] -= t.weight * (cot[1] + cot[2]);
    // Circumcentric (Voronoi) dual area of corner i, signed, and Meyer's mixed area as the fallback.
    const double twice = cross(pj - pi, pk - pi).norm();
    if (!(twice > 0)) continue;
    const double cot_j = dot(pi - pj, pk - pj) / twice, cot_k = dot(pi - pk, pj - pk) / twice;
    const double voronoi = 0.125 * ((pk - pi).sqrnorm() * cot_j + (pj - pi).sqrnorm() * cot_k);
    double mixed;
    if (dot(pj - pi, pk - pi) < 0)
      mixed = 0.25 * twice;  // obtuse at i: half the triangle
    else if (cot_j < 0 || cot_k < 0)
      mixed = 0.125 * twice;  // obtuse elsewhere: a quarter
    else
      mixed = voronoi;
    voronoi_[t.i] += t.weight * voronoi;
    area_[t.i] += t.weight * mixed;
  }
  // The circumcentric area makes the cotangent H exact on a sphere (to 0.1 % on the 16n octant
  // meshes, where Meyer's obtuse rule is 37 % off at valence-3 vertices); it is used wherever it
  // is not much smaller than the mixed area (very obtuse neighbourhoods make it small or negative).
  for (int i = 0; i < n; ++i)
    if (voronoi_[i] >= 0.5 * area_[i]) area_[i] = voronoi_[i];
  const double mean = area_.sum() / std::max(1, n);
  const double floor_area = mean > 0 ? 1e-12 * mean : 1e-300;
  for (int i = 0; i < n; ++i) area_[i] = std::max(area_[i], floor_area);
  normal_.setZero();
  for (const auto& f : faces_) {
    Eigen::Vector3d a;
    if (f.size() == 4)
      a = 0.5 * (row(x, f[2]) - row(x, f[0])).cross(row(x, f[3]) - row(x, f[1]));
    else
      a = 0.5 * (row(x, f[1]) - row(x, f[0])).cross(row(x, f[2]) - row(x, f[0]));
    for (int v : f) normal_.row(v) += a.transpose();
  }
  for (int i = 0; i < n; ++i) {
    const double len = normal_.row(i).norm();
    if (len > 0 && std::isfinite(len))
      normal_.row(i) /= len;
    else
      normal_.row(i) << 0, 0, 1;
  }
}

Coordinates QuadLaplacian::laplace_beltrami(const Coordinates& x) const {
  Coordinates lx = lbar_ * x;
  for (int i = 0; i < size(); ++i) lx.row(i) /= 2 * area_[i];
  return lx;
}

Eigen::VectorXd QuadLaplacian::mean_curvature(const Coordinates& x) const {
  const Coordinates lx = laplace_beltrami(x);
  Eigen::VectorXd h(size());
  for (int i = 0; i < size(); ++i) h[i] = -lx.row(i).dot(normal_.row(i));
  return h;
}

}  // namespace fires::geometry
