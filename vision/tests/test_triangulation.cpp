// Triangulation (thesis §4.1.1): the three methods agree to 1e-9 m on noise-free data, are
// compared under centroid noise, and the published covariance and reprojection error mean what
// they say.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "fires/vision/triangulation.hpp"
#include "rigs.hpp"

using namespace fires::vision;

namespace {

using test_rigs::converging;
using test_rigs::minoru;

// A point of the working volume of issue 8: z ∈ [0.2, 1.5] m, |x| ≤ 0.3 z, |y| ≤ 0.2 z.
Eigen::Vector3d volume_point(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1, 1), zd(0.2, 1.5);
  const double z = zd(rng);
  return {0.3 * z * u(rng), 0.2 * z * u(rng), z};
}

constexpr TriangulationMethod kMethods[] = {TriangulationMethod::DepthLeastSquares, TriangulationMethod::Linear,
                                            TriangulationMethod::Midpoint};

}  // namespace

TEST_CASE("the three methods agree with the truth to 1e-9 m on noise-free data") {
  for (const StereoRig& g : {minoru(), converging()}) {
    std::mt19937_64 rng(11);
    double worst = 0;
    for (int i = 0; i < 2000; ++i) {
      const Eigen::Vector3d p = volume_point(rng);
      const auto pl = g.project_left(p), pr = g.project_right(p);
      REQUIRE(pl);
      REQUIRE(pr);
      for (TriangulationMethod m : kMethods) {
        const auto t = triangulate(g, m, PixelPair{*pl, *pr});
        REQUIRE(t);
        worst = std::max(worst, (t->position - p).norm());
        CHECK(t->reprojection_error_px < 1e-6);
        CHECK(t->depth_left == doctest::Approx(p.z()).epsilon(1e-9));
        CHECK(t->depth_right > 0);
      }
    }
    CAPTURE(worst);
    CHECK(worst < 1e-9);
  }
}

TEST_CASE("under centroid noise: methods compared, covariance consistent with the errors") {
  const StereoRig g = minoru();
  const double sigma = 0.05;  // px, the centroid noise the bounds assume
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0, sigma);
  double se[3] = {0, 0, 0}, nees[3] = {0, 0, 0}, reproj[3] = {0, 0, 0}, diff_lin_mid = 0;
  const int N = 4000;
  for (int i = 0; i < N; ++i) {
    const Eigen::Vector3d p = volume_point(rng);
    PixelPair obs{*g.project_left(p), *g.project_right(p)};
    obs.left += Eigen::Vector2d(n(rng), n(rng));
    obs.right += Eigen::Vector2d(n(rng), n(rng));
    obs.left_cov = obs.right_cov = Eigen::Matrix2d::Identity() * sigma * sigma;
    Eigen::Vector3d pos[3];
    for (int k = 0; k < 3; ++k) {
      const auto t = triangulate(g, kMethods[k], obs);
      REQUIRE(t);
      pos[k] = t->position;
      const Eigen::Vector3d e = t->position - p;
      se[k] += e.squaredNorm();
      nees[k] += e.dot(t->covariance.ldlt().solve(e));
      reproj[k] += t->reprojection_error_px;
    }
    diff_lin_mid += (pos[1] - pos[2]).squaredNorm();
  }
  double rmse[3];
  for (int k = 0; k < 3; ++k) {
    rmse[k] = std::sqrt(se[k] / N);
    nees[k] /= N;
    reproj[k] /= N;
    MESSAGE(std::string(triangulation_method_name(kMethods[k]))
            << ": RMSE " << rmse[k] * 1e3 << " mm, NEES " << nees[k] << " (3 expected), mean reprojection " << reproj[k]
            << " px");
  }
  // All three are first-order equivalent on a rectified-like rig: same RMSE within 5 %.
  CHECK(rmse[0] == doctest::Approx(rmse[2]).epsilon(0.05));
  CHECK(rmse[1] == doctest::Approx(rmse[2]).epsilon(0.05));
  // Linear and midpoint nearly coincide; their differences are far below the error itself.
  CHECK(std::sqrt(diff_lin_mid / N) < 0.05 * rmse[2]);
  // The error is what the covariance predicts: mean normalised squared error ≈ 3 (χ² with 3 dof).
  for (int k = 0; k < 3; ++k) CHECK(nees[k] == doctest::Approx(3.0).epsilon(0.1));
  // The reprojection error reflects the injected noise: 4 measured coordinates, 3 unknowns,
  // so one residual degree of freedom — the RMS over the two cameras is about σ/√2 on average.
  for (int k = 0; k < 3; ++k) {
    CHECK(reproj[k] > 0.1 * sigma);
    CHECK(reproj[k] < 1.5 * sigma);
  }
}

TEST_CASE("depth error grows as z²·σ_d/(f·b) on the parallel rig") {
  const StereoRig g = minoru();
  const double sigma = 0.05, f = g.left.fx, b = g.baseline();
  for (double z : {0.5, 1.0, 1.5}) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(z * 100));
    std::normal_distribution<double> n(0, sigma);
    double se = 0;
    const int N = 3000;
    for (int i = 0; i < N; ++i) {
      const Eigen::Vector3d p(0.02, -0.01, z);
      PixelPair obs{*g.project_left(p) + Eigen::Vector2d(n(rng), n(rng)),
                    *g.project_right(p) + Eigen::Vector2d(n(rng), n(rng))};
      se += std::pow(triangulate(g, TriangulationMethod::Midpoint, obs)->position.z() - z, 2);
    }
    const double predicted = z * z * std::sqrt(2.0) * sigma / (f * b);
    CAPTURE(z);
    CHECK(std::sqrt(se / N) == doctest::Approx(predicted).epsilon(0.08));
  }
}

TEST_CASE("degenerate input: parallel rays and pixels that cannot be undistorted") {
  const StereoRig g = minoru();
  for (TriangulationMethod m : kMethods) CHECK_FALSE(triangulate_normalised(m, {0.1, 0.1}, {0.1, 0.1}, g.R, g.T));
  StereoRig bad = g;
  bad.left.dist = {-2.0, 0, 0, 0, 0};  // not invertible far out
  CHECK_FALSE(triangulate(bad, TriangulationMethod::Linear, PixelPair{{-4000, -4000}, {100, 100}}));
  CHECK(parse_triangulation_method("midpoint") == TriangulationMethod::Midpoint);
  CHECK_THROWS_AS(parse_triangulation_method("optimal"), std::invalid_argument);
  StereoRig zero = g;
  zero.T.setZero();
  CHECK_THROWS_AS(zero.validate(), std::invalid_argument);
}
