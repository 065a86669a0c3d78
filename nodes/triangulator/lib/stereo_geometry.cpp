#include "fires/triangulator/stereo_geometry.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/LU>

namespace fires::triangulator {

namespace {
Eigen::Matrix2d pixel_matrix(const Eigen::Matrix3d& K) {
  Eigen::Matrix2d A;
  A << K(0, 0), K(0, 1), 0.0, K(1, 1);
  return A;
}
}  // namespace

Eigen::Vector2d CameraModel::distort(const Eigen::Vector2d& xn) const {
  const auto& [k1, k2, p1, p2, k3] = distortion;
  const double x = xn.x(), y = xn.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return {x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
          y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y};
}

Eigen::Matrix2d CameraModel::distort_jacobian(const Eigen::Vector2d& xn) const {
  const auto& [k1, k2, p1, p2, k3] = distortion;
  const double x = xn.x(), y = xn.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double dradial = k1 + 2.0 * k2 * r2 + 3.0 * k3 * r2 * r2;  // d radial / d(r²)
  Eigen::Matrix2d J;
  J(0, 0) = radial + 2.0 * x * x * dradial + 2.0 * p1 * y + 6.0 * p2 * x;
  J(0, 1) = 2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y;
  J(1, 0) = 2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y;
  J(1, 1) = radial + 2.0 * y * y * dradial + 6.0 * p1 * y + 2.0 * p2 * x;
  return J;
}

Eigen::Vector2d CameraModel::normalised_to_pixel(const Eigen::Vector2d& xn) const {
  const Eigen::Vector2d d = distort(xn);
  return pixel_matrix(K) * d + Eigen::Vector2d(K(0, 2), K(1, 2));
}

std::optional<Eigen::Vector2d> CameraModel::undistort(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d xd = pixel_matrix(K).inverse() * (pixel - Eigen::Vector2d(K(0, 2), K(1, 2)));
  Eigen::Vector2d x = xd;
  for (int it = 0; it < 50; ++it) {
    const Eigen::Vector2d r = distort(x) - xd;
    if (!r.allFinite()) return std::nullopt;
    if (r.norm() < 1e-13) break;
    const Eigen::Matrix2d J = distort_jacobian(x);
    if (std::abs(J.determinant()) < 1e-9) return std::nullopt;
    x -= J.inverse() * r;
  }
  if (!((distort(x) - xd).norm() < 1e-10)) return std::nullopt;
  // A solution beyond the fold of the distortion polynomial (where it stops being monotonic) is
  // a mathematical artefact, not the ray the pixel saw.
  const double r2 = x.squaredNorm();
  const auto& [k1, k2, p1, p2, k3] = distortion;
  if (!(1.0 + r2 * (k1 + r2 * (k2 + r2 * k3)) > 0) || !(distort_jacobian(x).determinant() > 0)) return std::nullopt;
  return x;
}

Eigen::Matrix2d CameraModel::undistort_jacobian(const Eigen::Vector2d& xn) const {
  return distort_jacobian(xn).inverse() * pixel_matrix(K).inverse();
}

std::optional<Eigen::Vector2d> CameraModel::project(const Eigen::Vector3d& p_cam) const {
  if (!(p_cam.z() > 1e-9) || !p_cam.allFinite()) return std::nullopt;
  return normalised_to_pixel(p_cam.head<2>() / p_cam.z());
}

void CameraModel::validate(const char* name) const {
  const std::string n(name);
  if (!K.allFinite()) throw std::invalid_argument(n + " camera matrix has non-finite entries");
  if (!(K(0, 0) > 0) || !(K(1, 1) > 0)) throw std::invalid_argument(n + " camera focal lengths must be > 0");
  if (K(1, 0) != 0 || K(2, 0) != 0 || K(2, 1) != 0 || K(2, 2) != 1)
    throw std::invalid_argument(n + " camera matrix must have the form [fx s cx; 0 fy cy; 0 0 1]");
  for (double d : distortion)
    if (!std::isfinite(d)) throw std::invalid_argument(n + " camera distortion has non-finite coefficients");
  if (width <= 0 || height <= 0) throw std::invalid_argument(n + " camera image size must be > 0");
}

Eigen::Matrix3d StereoGeometry::essential() const {
  Eigen::Matrix3d tx;
  tx << 0, -T.z(), T.y(), T.z(), 0, -T.x(), -T.y(), T.x(), 0;
  return tx * R;
}

Eigen::Matrix3d StereoGeometry::fundamental() const {
  return right.K.inverse().transpose() * essential() * left.K.inverse();
}

void StereoGeometry::validate() const {
  left.validate("left");
  right.validate("right");
  if (!R.allFinite() || !T.allFinite()) throw std::invalid_argument("stereo extrinsics R, T have non-finite entries");
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0)
    throw std::invalid_argument("stereo rotation R is not a rotation matrix");
  if (!(T.norm() > 1e-6)) throw std::invalid_argument("stereo baseline T is zero");
}

StereoGeometry StereoGeometry::parallel(double f, double cx, double cy, int width, int height, double baseline,
                                        double k1) {
  StereoGeometry g;
  CameraModel c;
  c.K << f, 0, cx, 0, f, cy, 0, 0, 1;
  c.distortion = {k1, 0, 0, 0, 0};
  c.width = width;
  c.height = height;
  g.left = g.right = c;
  g.T = Eigen::Vector3d(-baseline, 0, 0);
  return g;
}

}  // namespace fires::triangulator
