#include "fires/vision/camera_model.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/LU>

namespace fires::vision {

namespace {
/// Distorted coordinates and their 2×2 Jacobian with respect to the ideal ones.
Eigen::Vector2d distort_with_jacobian(const Distortion& d, const Eigen::Vector2d& xn, Eigen::Matrix2d* J) {
  const double x = xn.x(), y = xn.y();
  const double r2 = x * x + y * y;
  const double s = 1 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
  const Eigen::Vector2d out(x * s + 2 * d.p1 * x * y + d.p2 * (r2 + 2 * x * x),
                            y * s + d.p1 * (r2 + 2 * y * y) + 2 * d.p2 * x * y);
  if (J) {
    const double ds = d.k1 + r2 * (2 * d.k2 + 3 * d.k3 * r2);  // ∂s/∂r²
    (*J)(0, 0) = s + 2 * x * x * ds + 2 * d.p1 * y + 6 * d.p2 * x;
    (*J)(0, 1) = 2 * x * y * ds + 2 * d.p1 * x + 2 * d.p2 * y;
    (*J)(1, 0) = 2 * x * y * ds + 2 * d.p1 * x + 2 * d.p2 * y;
    (*J)(1, 1) = s + 2 * y * y * ds + 6 * d.p1 * y + 2 * d.p2 * x;
  }
  return out;
}
}  // namespace

Eigen::Matrix3d Intrinsics::K() const {
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

CameraModel CameraModel::from_hfov(std::string name, int width, int height, double hfov_rad, Distortion d) {
  if (width <= 0 || height <= 0) throw std::invalid_argument("camera '" + name + "': image size must be positive");
  if (!(hfov_rad > 0 && hfov_rad < M_PI))
    throw std::invalid_argument("camera '" + name + "': horizontal field of view must be in (0°, 180°)");
  CameraModel c;
  c.name = std::move(name);
  c.intr.width = width;
  c.intr.height = height;
  c.intr.fx = c.intr.fy = 0.5 * width / std::tan(0.5 * hfov_rad);
  c.intr.cx = 0.5 * (width - 1);
  c.intr.cy = 0.5 * (height - 1);
  c.intr.dist = d;
  return c;
}

void CameraModel::validate() const {
  const std::string who = "camera '" + name + "'";
  if (intr.width <= 0 || intr.height <= 0) throw std::invalid_argument(who + ": image size must be positive");
  if (!(intr.fx > 0 && intr.fy > 0 && std::isfinite(intr.fx) && std::isfinite(intr.fy)))
    throw std::invalid_argument(who + ": focal lengths must be positive and finite");
  if (!std::isfinite(intr.cx) || !std::isfinite(intr.cy))
    throw std::invalid_argument(who + ": principal point must be finite");
  const auto& d = intr.dist;
  if (!std::isfinite(d.k1 + d.k2 + d.p1 + d.p2 + d.k3))
    throw std::invalid_argument(who + ": distortion must be finite");
  if (!R.allFinite() || !t.allFinite()) throw std::invalid_argument(who + ": pose must be finite");
  if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0)
    throw std::invalid_argument(who + ": R is not a rotation matrix");
}

Eigen::Vector2d CameraModel::distort(const Eigen::Vector2d& xn) const {
  return distort_with_jacobian(intr.dist, xn, nullptr);
}

Eigen::Vector2d CameraModel::undistort(const Eigen::Vector2d& xd) const {
  if (intr.dist.is_zero()) return xd;
  Eigen::Vector2d x = xd;
  for (int it = 0; it < 50; ++it) {
    Eigen::Matrix2d J;
    const Eigen::Vector2d r = distort_with_jacobian(intr.dist, x, &J) - xd;
    if (r.squaredNorm() < 1e-26) break;
    const double det = J.determinant();
    if (!(std::abs(det) > 1e-12)) break;  // fold of the distortion: keep the best estimate
    x -= J.inverse() * r;
  }
  return x;
}

Eigen::Vector2d CameraModel::project_camera(const Eigen::Vector3d& cam) const {
  return normalized_to_pixel(distort({cam.x() / cam.z(), cam.y() / cam.z()}));
}

std::optional<Eigen::Vector2d> CameraModel::project(const Eigen::Vector3d& world, double min_depth) const {
  const Eigen::Vector3d c = to_camera(world);
  if (!(c.z() > min_depth)) return std::nullopt;
  return project_camera(c);
}

Eigen::Matrix<double, 2, 3> CameraModel::project_jacobian(const Eigen::Vector3d& world) const {
  const Eigen::Vector3d c = to_camera(world);
  const double iz = 1.0 / c.z();
  Eigen::Matrix<double, 2, 3> dn;  // ∂(x/z, y/z)/∂c
  dn << iz, 0, -c.x() * iz * iz, 0, iz, -c.y() * iz * iz;
  Eigen::Matrix2d Jd;
  distort_with_jacobian(intr.dist, {c.x() * iz, c.y() * iz}, &Jd);
  const Eigen::Matrix2d F = Eigen::Vector2d(intr.fx, intr.fy).asDiagonal();
  return F * Jd * dn * R;
}

Eigen::Vector3d CameraModel::ray(const Eigen::Vector2d& px) const {
  const Eigen::Vector2d xn = undistort(pixel_to_normalized(px));
  return (R.transpose() * Eigen::Vector3d(xn.x(), xn.y(), 1.0)).normalized();
}

Eigen::Matrix<double, 3, 4> CameraModel::projection_matrix() const {
  Eigen::Matrix<double, 3, 4> Rt;
  Rt.leftCols<3>() = R;
  Rt.col(3) = t;
  return intr.K() * Rt;
}

}  // namespace fires::vision
