// The linear variational deformations of §2.3.1 (stretch 2.57, bend 2.58, combined 2.59) with
// hard and soft constraints (2.63–2.66) and handle basis functions: on a planar disk patch with
// its outer two rings fixed and a central disk (radius a tenth of the patch) lifted, stretch is
// the logarithmic tent of the membrane and bend the C¹ clamped thin-plate bump, both against
// their axisymmetric closed forms; soft constraints converge to hard ones as λ grows; an open
// mesh with a free boundary deforms with its natural boundary conditions.
#include <doctest/doctest.h>

#include <Eigen/Dense>
#include <cmath>

#include "deform_test_support.hpp"
#include "fires/geometry/deformation/deformer.hpp"
#include "fires/geometry/deformation/vertex_selection.hpp"
#include "fires/geometry/laplacian.hpp"
#include "fires/geometry/primitives.hpp"

using namespace fires::geometry;
using fires::geometry::test::make_disk;

namespace {

constexpr double kLift = 0.1;

struct DiskCase {
  TriMesh mesh;
  std::vector<int> fixed, handle;
  double r_in = 0, r_out = 0, ring = 0;
};

// K rings on the unit disk; F = the outer two rings, H = every vertex within 0.1
DiskCase disk_case(int K) {
  DiskCase c;
  c.mesh = make_disk(K, 1.0);
  c.ring = 1.0 / K;
  c.r_out = 1.0 - c.ring;
  for (const auto v : c.mesh.vertices()) {
    const double r = c.mesh.point(v).norm();
    if (r >= c.r_out - 1e-9) c.fixed.push_back(v.idx());
    if (r <= 0.1 + 1e-9) {
      c.handle.push_back(v.idx());
      c.r_in = std::max(c.r_in, r);
    }
  }
  return c;
}

// d(r) = a + b r² + c ln r + e r² ln r with d(r_i) = h, d′(r_i) = 0, d(r_o) = 0, d′(r_o) = 0: the
// axisymmetric biharmonic displacement clamped at both ends.
std::function<double(double)> thin_plate(double ri, double ro, double h) {
  auto row = [](double r) { return Eigen::RowVector4d(1, r * r, std::log(r), r * r * std::log(r)); };
  auto drow = [](double r) { return Eigen::RowVector4d(0, 2 * r, 1 / r, 2 * r * std::log(r) + r); };
  Eigen::Matrix4d M;
  M << row(ri), drow(ri), row(ro), drow(ro);
  const Eigen::Vector4d c = M.fullPivLu().solve(Eigen::Vector4d(h, 0, 0, 0));
  return [row, c](double r) { return row(r).dot(c); };
}

struct Profile {
  double rms = 0, max = 0;  // against the closed form, in units of the lift
  double slope_outer = 0;   // secant slope next to the fixed rings / mean slope
  double slope_inner = 0;   // secant slope next to the handle rim / mean slope
};

Profile profile(const DiskCase& c, const Coordinates& Y, const std::function<double(double)>& exact) {
  Profile p;
  double sq = 0, zo = 0, zi = 0;
  int n = 0, no = 0, ni = 0;
  for (const auto v : c.mesh.vertices()) {
    const double r = c.mesh.point(v).norm(), z = Y(v.idx(), 2);
    if (std::abs(r - (c.r_out - c.ring)) < 1e-9) zo += z, ++no;
    if (std::abs(r - (c.r_in + c.ring)) < 1e-9) zi += z, ++ni;
    if (r <= c.r_in + 1e-9 || r >= c.r_out - 1e-9) continue;
    const double e = (z - exact(r)) / kLift;
    sq += e * e;
    p.max = std::max(p.max, std::abs(e));
    ++n;
  }
  p.rms = std::sqrt(sq / n);
  const double mean_slope = kLift / (c.r_out - c.r_in);
  p.slope_outer = (zo / no) / c.ring / mean_slope;
  p.slope_inner = (kLift - zi / ni) / c.ring / mean_slope;
  return p;
}

const Eigen::Affine3d kLiftT(Eigen::Translation3d(0, 0, kLift));

}  // namespace

TEST_CASE("lifted disk: stretch is the membrane tent, bend the C1 thin-plate bump") {
  const DiskCase c = disk_case(30);
  REQUIRE(c.handle.size() > 10);
  const double ri = c.r_in, ro = c.r_out;
  auto membrane = [&](double r) { return kLift * std::log(ro / r) / std::log(ro / ri); };
  const auto plate = thin_plate(ri, ro, kLift);

  Deformer stretch(c.mesh, c.fixed, c.handle, {.method = DeformMethod::Stretch});
  Deformer bend(c.mesh, c.fixed, c.handle, {.method = DeformMethod::Bend});
  Deformer combined(c.mesh, c.fixed, c.handle, {.method = DeformMethod::Combined});
  const Coordinates& Ys = stretch.drag(kLiftT);
  const Coordinates& Yb = bend.drag(kLiftT);
  const Coordinates& Yc = combined.drag(kLiftT);
  const Profile ps = profile(c, Ys, membrane), pb = profile(c, Yb, plate), pc = profile(c, Yc, plate);
  MESSAGE("stretch vs ln profile: RMS " << ps.rms << ", max " << ps.max << " of the lift; slopes at rim / fixed ring "
                                        << ps.slope_inner << " / " << ps.slope_outer << " x mean");
  MESSAGE("bend vs clamped thin plate: RMS " << pb.rms << ", max " << pb.max << "; slopes " << pb.slope_inner << " / "
                                             << pb.slope_outer);
  MESSAGE("combined: slopes " << pc.slope_inner << " / " << pc.slope_outer);
  CHECK(ps.rms < 1e-3);  // the cotangent Laplacian is exact to O(h²) for ln r
  CHECK(ps.max < 5e-3);
  CHECK(pb.rms < 0.015);  // first order in the ring spacing (0.6 % at 40 rings, 1.2 % at 20)
  CHECK(pb.max < 0.03);
  // boundary tangents: bend leaves the fixed rings and the handle rim flat, stretch with a kink
  CHECK(pb.slope_outer < 0.2);
  CHECK(ps.slope_outer > 0.3);
  CHECK(pb.slope_inner < 0.5);
  CHECK(ps.slope_inner > 2.5);
  // combined lies between the two
  CHECK(pc.slope_inner > pb.slope_inner);
  CHECK(pc.slope_inner < ps.slope_inner);
  for (const Coordinates* Y : {&Ys, &Yb, &Yc}) {
    for (const int f : c.fixed) CHECK(Y->row(f) == stretch.rest_positions().row(f));
    for (const int h : c.handle) CHECK(std::abs((*Y)(h, 2) - kLift) < 1e-12);
    // no tangential motion on a lift of a plane
    CHECK(Y->leftCols<2>().isApprox(stretch.rest_positions().leftCols<2>(), 1e-9));
  }
}

TEST_CASE("handle basis: a drag is the solve of the constrained system for every affine handle motion") {
  const DiskCase c = disk_case(12);
  const Laplacian L = laplacian(c.mesh);
  const SparseMatrix bilap = L.Lbar * L.D.asDiagonal() * L.Lbar;
  Deformer d(c.mesh, c.fixed, c.handle, {.method = DeformMethod::Bend});
  REQUIRE(d.handle_basis().rows() == static_cast<Eigen::Index>(c.mesh.n_vertices()));
  const Eigen::Affine3d T = Eigen::Translation3d(0.1, -0.2, 0.3) *
                            Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()) * Eigen::Scaling(1.2);
  const Coordinates& Y = d.drag(T);
  // the free rows of L̄DL̄ (Y − X) vanish: Y solves the hard-constrained bend system
  std::vector<char> constrained(c.mesh.n_vertices(), 0);
  for (const int v : c.fixed) constrained[v] = 1;
  for (const int v : c.handle) constrained[v] = 1;
  const Eigen::MatrixXd g = bilap * (Y - d.rest_positions());
  double worst = 0, scale = 0;
  for (Eigen::Index i = 0; i < g.rows(); ++i) {
    scale = std::max(scale, (bilap.row(i).cwiseAbs() * (Y - d.rest_positions()).cwiseAbs()).maxCoeff());
    if (!constrained[static_cast<std::size_t>(i)]) worst = std::max(worst, g.row(i).norm());
  }
  CHECK(worst < 1e-9 * scale);
  for (const int h : c.handle) CHECK((Y.row(h).transpose() - T * d.rest_positions().row(h).transpose()).norm() < 1e-12);
}

TEST_CASE("soft constraints approach the hard ones as lambda grows; lambda follows the system's scale") {
  const DiskCase c = disk_case(12);
  Deformer hard(c.mesh, c.fixed, c.handle, {.method = DeformMethod::Bend});
  const Coordinates Yh = hard.drag(kLiftT);
  double last_error = 1e300, last_gap = 1e300;
  for (const double w : {1.0, 10.0, 100.0, 1e3, 1e4, 1e5}) {
    Deformer soft(c.mesh, c.fixed, c.handle,
                  {.method = DeformMethod::Bend, .constraints = ConstraintMode::Soft, .soft_weight = w});
    const Coordinates& Y = soft.drag(kLiftT);
    double err = 0, fixed_move = 0;
    for (const int h : c.handle) err = std::max(err, std::abs(Y(h, 2) - kLift));
    for (const int f : c.fixed) fixed_move = std::max(fixed_move, (Y.row(f) - soft.rest_positions().row(f)).norm());
    const double gap = (Y - Yh).cwiseAbs().maxCoeff();
    MESSAGE("soft weight " << w << " (lambda " << soft.soft_lambda() << "): handle error " << err / kLift
                           << " of the lift, fixed moved " << fixed_move / kLift << ", gap to hard " << gap / kLift);
    CHECK(err < last_error);
    CHECK(gap < last_gap);
    last_error = err;
    last_gap = gap;
  }
  CHECK(last_error < 1e-5 * kLift);
  // λ scales with the mesh: the same weight gives the same relative error on a scaled copy
  TriMesh big = c.mesh;
  for (const auto v : big.vertices()) big.set_point(v, big.point(v) * 10.0);
  Deformer s1(c.mesh, c.fixed, c.handle, {.method = DeformMethod::Bend, .constraints = ConstraintMode::Soft});
  Deformer s10(big, c.fixed, c.handle, {.method = DeformMethod::Bend, .constraints = ConstraintMode::Soft});
  const Coordinates& Y1 = s1.drag(kLiftT);
  const Coordinates& Y10 = s10.drag(Eigen::Affine3d(Eigen::Translation3d(0, 0, 10 * kLift)));
  CHECK((Y10 / 10.0 - Y1).cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE("open mesh with a free boundary: a cantilever strip follows its handle smoothly") {
  // 2 × 0.5 strip, F = the two left columns, H = the two right columns lifted; the long sides are free
  TriMesh strip = make_grid(41, 11, 2.0, 0.5);
  const auto F = vertices_in_slab(strip, 0, 0.0, 0.026), H = vertices_in_slab(strip, 0, 0.974, 1.0);
  REQUIRE(F.size() == 22);
  REQUIRE(H.size() == 22);
  for (const DeformMethod m : {DeformMethod::Stretch, DeformMethod::Bend, DeformMethod::Combined}) {
    CAPTURE(std::string(to_string(m)));
    Deformer d(strip, F, H, {.method = m});
    const Coordinates& Y = d.drag(kLiftT);
    REQUIRE(Y.allFinite());
    // deflection grows monotonically along the strip and varies little across it
    double across = 0;
    for (int col = 1; col < 41; ++col) {
      double lo = 1e9, hi = -1e9, prev_mid = 0;
      for (int row = 0; row < 11; ++row) {
        const int v = row * 41 + col;
        lo = std::min(lo, Y(v, 2));
        hi = std::max(hi, Y(v, 2));
      }
      across = std::max(across, hi - lo);
      const double mid = Y(5 * 41 + col, 2);
      prev_mid = Y(5 * 41 + col - 1, 2);
      CHECK(mid >= prev_mid - 1e-12);
    }
    MESSAGE(std::string(to_string(m)) << ": largest variation across the strip " << across / kLift << " of the lift");
    CHECK(across < 0.1 * kLift);
    // the free boundary rows moved (they are not silently fixed)
    CHECK(Y(20, 2) > 0.2 * kLift);
  }
}
