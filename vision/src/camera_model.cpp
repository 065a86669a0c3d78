#include "fires/vision/camera_model.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/LU>

namespace fires::vision {

namespace {
/// The 2×2 upper-left block of K: pixel = A·x_d + (cx, cy).
Eigen::Matrix2d pixel_matrix(const CameraModel& c) {
  Eigen::Matrix2d A;
  A << c.fx, c.skew, 0.0, c.fy;
  return A;
}
}  // namespace

void Pose::validate(const std::string& who) const {
  if (!R.allFinite() || !t.allFinite()) throw std::invalid_argument(who + ": pose must be finite");
  if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0)
    throw std::invalid_argument(who + ": R is not a rotation matrix");
}

Eigen::Matrix3d CameraModel::K() const {
  Eigen::Matrix3d k;
  k << fx, skew, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

CameraModel CameraModel::from_hfov(std::string name, int width, int height, double hfov_rad, Distortion d) {
  if (width <= 0 || height <= 0) throw std::invalid_argument("camera '" + name + "': image size must be positive");
  if (!(hfov_rad > 0 && hfov_rad < M_PI))
    throw std::invalid_argument("camera '" + name + "': horizontal field of view must be in (0°, 180°)");
  CameraModel c;
  c.name = std::move(name);
  c.width = width;
  c.height = height;
  c.fx = c.fy = 0.5 * width / std::tan(0.5 * hfov_rad);
  c.cx = 0.5 * (width - 1);
  c.cy = 0.5 * (height - 1);
  c.dist = d;
  return c;
}

CameraModel CameraModel::from_K(std::string name, const Eigen::Matrix3d& K, const Distortion& d, int width,
                                int height) {
  if (K(1, 0) != 0 || K(2, 0) != 0 || K(2, 1) != 0 || K(2, 2) != 1)
    throw std::invalid_argument("camera '" + name +
                                "': the camera matrix must have the form [fx s cx; 0 fy cy; 0 0 1]");
  CameraModel c;
  c.name = std::move(name);
  c.width = width;
  c.height = height;
  c.fx = K(0, 0);
  c.skew = K(0, 1);
  c.cx = K(0, 2);
  c.fy = K(1, 1);
  c.cy = K(1, 2);
  c.dist = d;
  return c;
}

void CameraModel::validate() const {
  const std::string who = "camera '" + name + "'";
  if (width <= 0 || height <= 0) throw std::invalid_argument(who + ": image size must be positive");
  if (!(fx > 0 && fy > 0 && std::isfinite(fx) && std::isfinite(fy)))
    throw std::invalid_argument(who + ": focal lengths must be positive and finite");
  if (!std::isfinite(cx) || !std::isfinite(cy) || !std::isfinite(skew))
    throw std::invalid_argument(who + ": principal point and skew must be finite");
  if (!std::isfinite(dist.k1) || !std::isfinite(dist.k2) || !std::isfinite(dist.p1) || !std::isfinite(dist.p2) ||
      !std::isfinite(dist.k3))
    throw std::invalid_argument(who + ": distortion must be finite");
}

Eigen::Vector2d CameraModel::distort(const Eigen::Vector2d& xn) const {
  const auto& [k1, k2, p1, p2, k3] = dist;
  const double x = xn.x(), y = xn.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return {x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
          y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y};
}

Eigen::Matrix2d CameraModel::distort_jacobian(const Eigen::Vector2d& xn) const {
  const auto& [k1, k2, p1, p2, k3] = dist;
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

Eigen::Vector2d CameraModel::distorted_to_pixel(const Eigen::Vector2d& xd) const {
  return pixel_matrix(*this) * xd + Eigen::Vector2d(cx, cy);
}

Eigen::Vector2d CameraModel::pixel_to_distorted(const Eigen::Vector2d& px) const {
  return pixel_matrix(*this).inverse() * (px - Eigen::Vector2d(cx, cy));
}

std::optional<Eigen::Vector2d> CameraModel::undistort(const Eigen::Vector2d& px) const {
  const Eigen::Vector2d xd = pixel_to_distorted(px);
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
  // A solution beyond the fold of the distortion polynomial is not the ray the pixel saw.
  const double r2 = x.squaredNorm();
  const auto& [k1, k2, p1, p2, k3] = dist;
  if (!(1.0 + r2 * (k1 + r2 * (k2 + r2 * k3)) > 0) || !(distort_jacobian(x).determinant() > 0)) return std::nullopt;
  return x;
}

Eigen::Matrix2d CameraModel::undistort_jacobian(const Eigen::Vector2d& xn) const {
  return distort_jacobian(xn).inverse() * pixel_matrix(*this).inverse();
}

std::optional<Eigen::Vector2d> CameraModel::undistort_pixel(const Eigen::Vector2d& px) const {
  const auto xn = undistort(px);
  if (!xn) return std::nullopt;
  return Eigen::Vector2d(pixel_matrix(*this) * *xn + Eigen::Vector2d(cx, cy));
}

std::optional<Eigen::Vector2d> CameraModel::project(const Eigen::Vector3d& p_cam, double min_depth) const {
  if (!(p_cam.z() > min_depth) || !p_cam.allFinite()) return std::nullopt;
  return normalised_to_pixel(p_cam.head<2>() / p_cam.z());
}

Eigen::Matrix<double, 2, 3> CameraModel::project_jacobian(const Eigen::Vector3d& c) const {
  const double iz = 1.0 / c.z();
  Eigen::Matrix<double, 2, 3> dn;  // ∂(x/z, y/z)/∂c
  dn << iz, 0, -c.x() * iz * iz, 0, iz, -c.y() * iz * iz;
  return pixel_matrix(*this) * distort_jacobian({c.x() * iz, c.y() * iz}) * dn;
}

std::optional<Eigen::Vector3d> CameraModel::ray(const Eigen::Vector2d& px) const {
  const auto xn = undistort(px);
  if (!xn) return std::nullopt;
  return Eigen::Vector3d(xn->x(), xn->y(), 1.0).normalized();
}

Eigen::Matrix<double, 3, 4> CameraModel::projection_matrix(const Pose& pose) const {
  Eigen::Matrix<double, 3, 4> Rt;
  Rt.leftCols<3>() = pose.R;
  Rt.col(3) = pose.t;
  return K() * Rt;
}

}  // namespace fires::vision
