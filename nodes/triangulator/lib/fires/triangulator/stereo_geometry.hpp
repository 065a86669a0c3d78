// fires/triangulator/stereo_geometry.hpp — the calibrated stereo pair as the tracking chain uses
// it: two pinhole cameras with OpenCV's radial-tangential distortion and the rigid motion between
// them, with pixel ↔ undistorted normalised coordinate conversions and their Jacobians.
//
// Conventions (docs/architecture.md §4, OpenCV stereoCalibrate): world = left camera frame (x right, y down,
// z forward); a point X in the left frame is R·X + T in the right frame, so the right camera
// centre in the world is C_r = −Rᵀ T (thesis eq. 4.1 writes M̃_r = R(M̃_l − C_r)). Pixel
// coordinates have their origin at the centre of the top-left pixel (camera.fbs).
//
//   StereoGeometry g = StereoGeometry::parallel(554.3, 319.5, 239.5, 640, 480, 0.060, -0.05);
//   Eigen::Vector2d px = g.project_left({0.01, 0.02, 0.5});
//   Eigen::Vector2d m  = g.left.undistort(px);          // ≈ (0.02, 0.04)
#pragma once

#include <array>
#include <optional>

#include <Eigen/Core>

namespace fires::triangulator {

/// One pinhole camera with distortion coefficients (k1, k2, p1, p2, k3), OpenCV's model.
struct CameraModel {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  std::array<double, 5> distortion{0, 0, 0, 0, 0};
  int width = 0;
  int height = 0;

  double fx() const { return K(0, 0); }
  double fy() const { return K(1, 1); }
  /// Undistorted normalised coordinates → distorted normalised coordinates (OpenCV's model).
  Eigen::Vector2d distort(const Eigen::Vector2d& xn) const;
  /// Jacobian of distort() at xn.
  Eigen::Matrix2d distort_jacobian(const Eigen::Vector2d& xn) const;
  /// Undistorted normalised coordinates → pixel.
  Eigen::Vector2d normalised_to_pixel(const Eigen::Vector2d& xn) const;
  /// Pixel → undistorted normalised coordinates: Newton iterations on distort() until the
  /// residual is below 1e-13 (normalised units). std::nullopt when it does not converge (a pixel
  /// far outside the region where the distortion polynomial is invertible).
  std::optional<Eigen::Vector2d> undistort(const Eigen::Vector2d& pixel) const;
  /// d(undistorted normalised)/d(pixel) at the undistorted point xn.
  Eigen::Matrix2d undistort_jacobian(const Eigen::Vector2d& xn) const;
  /// Camera-frame point → pixel; std::nullopt when the point is not in front of the camera.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_cam) const;
  /// Throws std::invalid_argument naming the problem (non-finite entries, f ≤ 0, size ≤ 0).
  void validate(const char* name) const;
};

/// A calibrated stereo pair.
struct StereoGeometry {
  CameraModel left, right;
  /// Left frame → right frame: X_r = R·X_l + T.
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d T = Eigen::Vector3d::Zero();

  /// Right camera centre in the world (left) frame, C_r = −Rᵀ T.
  Eigen::Vector3d right_center() const { return -R.transpose() * T; }
  /// Baseline length, m.
  double baseline() const { return T.norm(); }
  /// Essential matrix E = [T]× R: x_rᵀ E x_l = 0 for normalised coordinates.
  Eigen::Matrix3d essential() const;
  /// Fundamental matrix for undistorted pixel coordinates, K_r⁻ᵀ E K_l⁻¹.
  Eigen::Matrix3d fundamental() const;
  /// World point → right camera frame.
  Eigen::Vector3d to_right(const Eigen::Vector3d& p) const { return R * p + T; }
  std::optional<Eigen::Vector2d> project_left(const Eigen::Vector3d& p) const { return left.project(p); }
  std::optional<Eigen::Vector2d> project_right(const Eigen::Vector3d& p) const { return right.project(to_right(p)); }
  /// Throws std::invalid_argument when a camera is invalid, R is not a rotation (|RᵀR − I| >
  /// 1e-6, det < 0) or the baseline is zero.
  void validate() const;

  /// Two identical cameras with parallel axes, the right one `baseline` metres along +x
  /// (T = (−baseline, 0, 0)), radial distortion k1 only. For tests and simulations.
  static StereoGeometry parallel(double f, double cx, double cy, int width, int height, double baseline,
                                 double k1 = 0.0);
};

}  // namespace fires::triangulator
