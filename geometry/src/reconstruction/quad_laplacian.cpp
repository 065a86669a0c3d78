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

// Weight of diagonal a-c of quad p[0..3]: 1 when it is the Delaunay diagonal (the angles at b and d,
// opposite it, sum to less than those at a and c), 0 when b-d is, blended linearly within ±10° of a
// tie so the operator changes continuously with the shape (a rectangle gets ½ each).
double diagonal_ac_weight(const Eigen::Vector3d p[4], QuadTriangulation mode) {
  if (mode == QuadTriangulation::BothDiagonals) return 0.5;
  constexpr double kBlend = 10.0 * M_PI / 180.0;
  double angle[4];
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d e1 = p[(k + 3) % 4] - p[k], e2 = p[(k + 1) % 4] - p[k];
    angle[k] = std::atan2(e1.cross(e2).norm(), e1.dot(e2));
  }
  const double delta = (angle[0] + angle[2]) - (angle[1] + angle[3]);
  return std::clamp(0.5 + delta / (2 * kBlend), 0.0, 1.0);
}

// Triangle p[0..2]: the guarded cotangents at its corners (the weights of the opposite edges) and,
// per corner, the circumcentric (Voronoi) dual area and Meyer's mixed area.
struct TriangleTerms {
  std::array<double, 3> cot{}, voronoi{}, mixed{};
};
TriangleTerms triangle_terms(const Vec3& p0, const Vec3& p1, const Vec3& p2) {
  const Vec3 p[3] = {p0, p1, p2};
  TriangleTerms t;
  t.cot = triangle_cotangents(p0, p1, p2);
  const double twice = cross(p1 - p0, p2 - p0).norm();
  if (!(twice > 0)) return t;
  double dots[3], exact[3];
  for (int r = 0; r < 3; ++r) {
    dots[r] = dot(p[(r + 1) % 3] - p[r], p[(r + 2) % 3] - p[r]);
    exact[r] = dots[r] / twice;
  }
  for (int r = 0; r < 3; ++r) {
    const int j = (r + 1) % 3, k = (r + 2) % 3;
    t.voronoi[r] = 0.125 * ((p[k] - p[r]).sqrnorm() * exact[j] + (p[j] - p[r]).sqrnorm() * exact[k]);
    if (dots[r] < 0)
      t.mixed[r] = 0.25 * twice;  // obtuse at r: half the triangle
    else if (dots[j] < 0 || dots[k] < 0)
      t.mixed[r] = 0.125 * twice;  // obtuse elsewhere: a quarter
    else
      t.mixed[r] = t.voronoi[r];
  }
  return t;
}

// The circumcentric area where it is not much smaller than the mixed one (see the header).
double vertex_area(double voronoi, double mixed) { return voronoi >= 0.5 * mixed ? voronoi : mixed; }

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
    auto add_triangle = [&](int a, int b, int c, double w, int quad, int diagonal) {
      triangles_.push_back({{a, b, c}, w, quad, diagonal, {}});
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
  for (auto& t : triangles_)
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) t.slot[r][c] = slot_of(lbar_, t.v[r], t.v[c]);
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
  for (std::size_t q = 0; q < quads_.size(); ++q) {
    const Eigen::Vector3d p[4] = {row(x, quads_[q][0]), row(x, quads_[q][1]), row(x, quads_[q][2]),
                                  row(x, quads_[q][3])};
    quad_weight_[q] = diagonal_ac_weight(p, mode_);
  }
  // Each triangle once, for its three rows.
  for (const auto& t : triangles_) {
    const double w = t.quad < 0 ? t.weight : t.diagonal == 0 ? quad_weight_[t.quad] : 1.0 - quad_weight_[t.quad];
    if (w == 0) continue;
    const TriangleTerms terms =
        triangle_terms(to_vec3(row(x, t.v[0])), to_vec3(row(x, t.v[1])), to_vec3(row(x, t.v[2])));
    for (int r = 0; r < 3; ++r) {
      const int j = (r + 1) % 3, k = (r + 2) % 3;
      value[t.slot[r][j]] += w * terms.cot[k];
      value[t.slot[r][k]] += w * terms.cot[j];
      value[t.slot[r][r]] -= w * (terms.cot[j] + terms.cot[k]);
      voronoi_[t.v[r]] += w * terms.voronoi[r];
      area_[t.v[r]] += w * terms.mixed[r];
    }
  }
  for (int i = 0; i < n; ++i) area_[i] = vertex_area(voronoi_[i], area_[i]);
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

namespace fires::geometry {

Eigen::VectorXd quad_mean_curvature(const ControlMesh& mesh, QuadTriangulation mode, std::vector<char>* boundary) {
  const int n = mesh.num_vertices();
  std::vector<Eigen::Vector3d> lx(n, Eigen::Vector3d::Zero()), normal(n, Eigen::Vector3d::Zero());
  std::vector<double> voronoi(n, 0.0), mixed(n, 0.0);
  auto P = [&](int v) { return Eigen::Vector3d(mesh.points[v][0], mesh.points[v][1], mesh.points[v][2]); };
  auto triangle = [&](int a, int b, int c, double w) {
    if (w == 0) return;
    const int t[3] = {a, b, c};
    const TriangleTerms terms = triangle_terms(mesh.points[a], mesh.points[b], mesh.points[c]);
    for (int r = 0; r < 3; ++r) {
      const int j = (r + 1) % 3, k = (r + 2) % 3;
      lx[t[r]] += w * (terms.cot[k] * (P(t[j]) - P(t[r])) + terms.cot[j] * (P(t[k]) - P(t[r])));
      voronoi[t[r]] += w * terms.voronoi[r];
      mixed[t[r]] += w * terms.mixed[r];
    }
  };
  // Out-neighbours of every vertex (CSR): a directed edge a→b is on the boundary when b→a is absent.
  std::vector<int> start(n + 1, 0);
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int v : mesh.face(f)) ++start[v + 1];
  for (int i = 0; i < n; ++i) start[i + 1] += start[i];
  std::vector<int> out(start.back()), fill(start.begin(), start.end() - 1);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const auto loop = mesh.face(f);
    const int m = static_cast<int>(loop.size());
    if (m != 3 && m != 4)
      throw std::invalid_argument("quad_mean_curvature: face " + std::to_string(f) + " is not a triangle or a quad");
    for (int k = 0; k < m; ++k) out[fill[loop[k]]++] = loop[(k + 1) % m];
    Eigen::Vector3d area_vector;
    if (m == 3) {
      triangle(loop[0], loop[1], loop[2], 1.0);
      area_vector = 0.5 * (P(loop[1]) - P(loop[0])).cross(P(loop[2]) - P(loop[0]));
    } else {
      const Eigen::Vector3d p[4] = {P(loop[0]), P(loop[1]), P(loop[2]), P(loop[3])};
      const double w = diagonal_ac_weight(p, mode);
      triangle(loop[0], loop[1], loop[2], w);
      triangle(loop[0], loop[2], loop[3], w);
      triangle(loop[0], loop[1], loop[3], 1 - w);
      triangle(loop[1], loop[2], loop[3], 1 - w);
      area_vector = 0.5 * (p[2] - p[0]).cross(p[3] - p[1]);
    }
    for (int v : loop) normal[v] += area_vector;
  }
  std::vector<char> on_boundary(n, 0);
  for (int a = 0; a < n; ++a)
    for (int e = start[a]; e < start[a + 1]; ++e) {
      const int b = out[e];
      if (std::find(out.begin() + start[b], out.begin() + start[b + 1], a) == out.begin() + start[b + 1])
        on_boundary[a] = on_boundary[b] = 1;
    }
  double total = 0;
  for (int i = 0; i < n; ++i) total += mixed[i];
  const double floor_area = total > 0 ? 1e-12 * total / n : 1e-300;
  Eigen::VectorXd H(n);
  for (int i = 0; i < n; ++i) {
    const double area = std::max(vertex_area(voronoi[i], mixed[i]), floor_area);
    const double len = normal[i].norm();
    const Eigen::Vector3d N =
        len > 0 && std::isfinite(len) ? Eigen::Vector3d(normal[i] / len) : Eigen::Vector3d::UnitZ();
    H[i] = on_boundary[i] ? 0.0 : -lx[i].dot(N) / (2 * area);
  }
  if (boundary) *boundary = std::move(on_boundary);
  return H;
}

}  // namespace fires::geometry
