// Alignment (§5.3): 100 seeded rigid motions with 0.5 mm noise on the redrawn curve — rotation
// error ≤ 0.2°, residual ≤ 1.2× the noise, every proper sign case of PCA the winner at least
// once, the 4 reflections rejected, ICP never worse than PCA; a near-symmetric curve where PCA
// alone fails is recovered by ICP; a session saved, loaded and aligned continues the work.
#include <doctest/doctest.h>

#include <Eigen/Geometry>

#include <array>
#include <random>

#include "fires/geometry/iss/align.hpp"
#include "fires/geometry/iss/insert.hpp"
#include "fires/geometry/iss/session.hpp"
#include "iss_test_util.hpp"
#include "fires/test/support.hpp"

using namespace fires::geometry;
using namespace fires::geometry::iss;
using namespace iss_test;

namespace {

const IssTolerances tol;

Eigen::Isometry3d random_motion(std::mt19937& rng) {
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(-0.2, 0.2);
  Eigen::Quaterniond q(N(rng), N(rng), N(rng), N(rng));
  q.normalize();
  Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
  M.linear() = q.toRotationMatrix();
  M.translation() = Vector3d(U(rng), U(rng), 0.6 + U(rng));
  return M;
}

double rotation_error_deg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  const Eigen::AngleAxisd d(a.linear().transpose() * b.linear());
  return std::abs(d.angle()) * 180.0 / M_PI;
}

// The points of a curve of the network, in curve order is not needed (point sets).
Points curve_points(const PolylineMesh& m, CurveId id) {
  Points p;
  for (auto e : m.curve_edges(id)) {
    const auto& q = m.edge_polyline(e).points;
    p.insert(p.end(), q.begin(), q.end());
  }
  return p;
}

// The reference curve redrawn on the moved object: moved, sampled anew at another spacing and
// phase, with Gaussian noise of `rms` (3D RMS).
Points redraw(const Points& curve_in_order, const Eigen::Isometry3d& M, double rms, std::mt19937& rng,
              double from = 0.0, double to = 1.0) {
  const auto arc = arc_lengths(curve_in_order);
  const double L = arc.back();
  std::normal_distribution<double> N(0.0, rms / std::sqrt(3.0));
  Points out;
  for (double s = from * L + 0.0007; s <= to * L; s += 0.0013) {
    out.push_back(M * point_at_arc_length(curve_in_order, arc, s) + Vector3d(N(rng), N(rng), N(rng)));
  }
  return out;
}

// A disk-shaped network with an asymmetric bumpy 3D chord: the chord is the reference curve.
struct Scene {
  PolylineMesh mesh;
  CurveId reference = 0;
  Points chord;  // the reference as drawn, in order
};

Scene scene() {
  Scene s;
  s.mesh = insert_curve({}, {closed_circle({0, 0, 0}, 0.12, {1, 0, 0}, {0, 1, 0}, 600, 0.2)}, tol).mesh;
  for (int i = 0; i <= 400; ++i) {
    const double x = -0.12 + 0.24 * i / 400.0;
    // A 3D curve (tens of millimetres off its chord in both directions, as a curve drawn over an
    // object is), ending on the boundary circle.
    const double window = 1 - x * x / 0.0144;
    const double bump = (0.06 * std::exp(-std::pow((x - 0.04) / 0.035, 2)) + 0.02 * std::sin(8 * x)) * window;
    s.chord.push_back({x, 0.05 * std::sin(10 * x) * window, bump});
  }
  const auto r = insert_curve(s.mesh, {s.chord}, tol);
  s.mesh = r.mesh;
  s.reference = r.curve;
  return s;
}

}  // namespace

TEST_CASE("100 seeded rigid motions with 0.5 mm noise: PCA candidates, reflections rejected, ICP refinement") {
  const Scene sc = scene();
  REQUIRE(sc.mesh.validate().ok);
  // The reference curve in order (its polylines chained): the drawn chord refitted.
  const Points ref_ordered = [&] {
    Points p;
    for (auto e : sc.mesh.curve_edges(sc.reference)) {
      const auto& q = sc.mesh.edge_polyline(e).points;
      p.insert(p.end(), q.begin(), q.end());
    }
    std::sort(p.begin(), p.end(), [](const Vector3d& a, const Vector3d& b) { return a.x() < b.x(); });
    return p;
  }();
  std::mt19937 rng(20261217);
  std::array<int, 4> wins{0, 0, 0, 0};
  double worst_rot = 0.0, worst_ratio = 0.0, worst_pca_rot = 0.0;
  const double noise = 0.0005;
  for (int trial = 0; trial < 100; ++trial) {
    CAPTURE(trial);
    const Eigen::Isometry3d truth = random_motion(rng);
    const Points obj = redraw(ref_ordered, truth, noise, rng);
    const AlignResult r = align_network(sc.mesh, sc.reference, obj, tol);
    require_valid(r.mesh);
    wins[static_cast<std::size_t>(r.pca_sign_case)]++;
    CHECK(r.reflections_rejected == 4);
    CHECK(r.motion.linear().determinant() == doctest::Approx(1.0).epsilon(1e-12));
    CHECK(r.rms <= r.pca_rms + 1e-15);  // ICP never worse than PCA
    const double rot = rotation_error_deg(truth, r.motion);
    worst_rot = std::max(worst_rot, rot);
    worst_pca_rot = std::max(worst_pca_rot, rotation_error_deg(truth, r.pca_motion));
    CHECK(rot <= 0.2);
    worst_ratio = std::max(worst_ratio, r.rms / noise);
    CHECK(r.rms <= 1.2 * noise);
    // The whole network moved: every vertex lands where the motion takes it.
    for (VertexIndex v = 0; v < sc.mesh.n_vertices(); ++v)
      CHECK((r.mesh.vertex(v).position - truth * sc.mesh.vertex(v).position).norm() < 0.002);
  }
  for (int k = 0; k < 4; ++k) CHECK_MESSAGE(wins[static_cast<std::size_t>(k)] >= 1, "sign case " << k << " never won");
  MESSAGE("sign case wins " << wins[0] << " " << wins[1] << " " << wins[2] << " " << wins[3]
                            << "; worst rotation error " << worst_rot << " deg (PCA alone " << worst_pca_rot
                            << " deg); worst residual " << worst_ratio << " x noise");
}

TEST_CASE("a near-symmetric curve where PCA alone fails is recovered by ICP") {
  // A nearly round boundary with one bump: two PCA eigenvalues almost equal, so the in-plane
  // axes are decided by the sampling; the person redraws 300 of its 360 degrees.
  Points loop;
  for (int i = 0; i < 720; ++i) {
    const double t = 2 * M_PI * i / 720.0;
    const double r = 0.08 + 0.012 * std::exp(-std::pow(std::remainder(t - 1.0, 2 * M_PI) / 0.25, 2));
    loop.push_back({r * std::cos(t), r * std::sin(t), 0.004 * std::sin(2 * t)});
  }
  Points closed = loop;
  closed.push_back(loop.front());
  const auto ins = insert_curve({}, {closed}, tol);
  std::mt19937 rng(7);
  const Eigen::Isometry3d truth = random_motion(rng);
  const Points obj = redraw(closed, truth, 0.0005, rng, 0.05, 0.88);
  const AlignResult r = align_network(ins.mesh, ins.curve, obj, tol);
  CHECK(r.degenerate);
  const double pca_err = rotation_error_deg(truth, r.pca_motion);
  const double err = rotation_error_deg(truth, r.motion);
  MESSAGE("near-symmetric: PCA alone " << pca_err << " deg, " << r.pca_rms * 1000 << " mm RMS; with ICP " << err
                                       << " deg, " << r.rms * 1000 << " mm RMS (start " << r.icp_start << ")");
  CHECK(pca_err > 0.2);
  CHECK(err <= 0.2);
  CHECK(r.rms <= 1.2 * 0.0005);
}

TEST_CASE("load + alignment continues a work session") {
  const Scene sc = scene();
  fires::test::TempDir dir;
  IssSession s(sc.mesh, tol);
  s.save(dir / "session.json");
  IssSession loaded = IssSession::load(dir / "session.json");
  CHECK(loaded.network() == sc.mesh);
  std::mt19937 rng(3);
  const Eigen::Isometry3d moved = random_motion(rng);
  AlignOp op;
  const auto& mid = sc.mesh.edge_polyline(sc.mesh.curve_edges(sc.reference).front()).points;
  op.reference_near = mid[mid.size() / 2];  // on the chord, away from the boundary
  op.points = redraw(
      [&] {
        Points p = curve_points(sc.mesh, sc.reference);
        std::sort(p.begin(), p.end(), [](const Vector3d& a, const Vector3d& b) { return a.x() < b.x(); });
        return p;
      }(),
      moved, 0.0005, rng);
  const auto out = loaded.apply(op);
  REQUIRE_MESSAGE(out.applied, out.text);
  REQUIRE(out.alignment.has_value());
  CHECK(rotation_error_deg(moved, out.alignment->motion) <= 0.2);
  // Drawing continues in the new frame: a chord across one half of the moved disk.
  const Vector3d a = moved * Vector3d(-0.0849, -0.0849, 0), b = moved * Vector3d(0.0849, -0.0849, 0);
  const auto next = loaded.apply(InsertOp{CurveInput(segment(a, b)), std::nullopt});
  CHECK_MESSAGE(next.applied, next.text);
  CHECK(loaded.network().validate().ok);
  CHECK(loaded.network().n_faces() == 3);
}
