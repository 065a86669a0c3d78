// fires/vision/stereo_rig.hpp — a calibrated stereo pair (thesis §4.1.1, Zhang's method): the two
// cameras, the rigid motion between them, its epipolar geometry and rectification, and the
// calibration file that `calibrate` writes and every downstream node reads.
//
// Conventions (docs/architecture.md §4, OpenCV stereoCalibrate): world = left camera frame (x right,
// y down, z forward); a point X in the left frame is R·X + T in the right frame, so the right camera
// centre in the world is C_r = −Rᵀ T (thesis eq. 4.1 writes M̃_r = R(M̃_l − C_r)).
//
// File (OpenCV FileStorage YAML, `%YAML:1.0`, matrices as `!!opencv-matrix`, lengths in metres):
//   rig, camera_left, camera_right   names
//   image_width, image_height        px (both cameras)
//   K1, D1, K2, D2                   3×3 camera matrices, 1×5 distortion (k1 k2 p1 p2 k3)
//   R, T                             x_right = R·x_left + T (T in metres)
//   E, F                             essential and fundamental matrices (x_rᵀ F x_l = 0, px; F(2,2) = 1)
//   R1, R2, P1, P2, Q                cv::stereoRectify outputs (alpha = 0)
//   rms_left, rms_right, rms_stereo  reprojection RMS, px
//   views                            image pairs used
//   created                          ISO 8601 time of writing
// E and F are written for other tools; this code always derives them from K, R, T.
//
//   StereoRig rig = load_stereo_rig("", "minoru-sim");   // a calibration file, or a rig's ideal one
//   auto pl = rig.project_left(X), pr = rig.project_right(X);
//   auto ml = rig.left.undistort(*pl);                  // ideal normalised coordinates
#pragma once

#include <optional>
#include <string>

#include <Eigen/Core>

#include "fires/vision/camera_model.hpp"

namespace fires::vision {

/// cv::stereoRectify's outputs (alpha 0): rectifying rotations and projections, disparity → depth.
struct Rectification {
  Eigen::Matrix3d R1 = Eigen::Matrix3d::Identity(), R2 = Eigen::Matrix3d::Identity();
  Eigen::Matrix<double, 3, 4> P1 = Eigen::Matrix<double, 3, 4>::Zero(), P2 = Eigen::Matrix<double, 3, 4>::Zero();
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();
};

struct StereoRig {
  /// Rig name (the `rig` key of the file).
  std::string name;
  CameraModel left, right;
  /// Left frame → right frame: X_r = R·X_l + T.
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d T = Eigen::Vector3d::Zero();
  Rectification rectification;
  /// Reprojection RMS of the calibration, px, and the image pairs it used (0 for an ideal rig).
  double rms_left = 0, rms_right = 0, rms_stereo = 0;
  int views = 0;

  /// The cameras' poses in the world (= left) frame.
  Pose left_pose() const { return {}; }
  Pose right_pose() const { return {R, T}; }
  /// Right camera centre in the world (left) frame, C_r = −Rᵀ T.
  Eigen::Vector3d right_center() const { return -R.transpose() * T; }
  /// Baseline |T|, m.
  double baseline() const { return T.norm(); }
  /// World point → right camera frame.
  Eigen::Vector3d to_right(const Eigen::Vector3d& p) const { return R * p + T; }
  std::optional<Eigen::Vector2d> project_left(const Eigen::Vector3d& p) const { return left.project(p); }
  std::optional<Eigen::Vector2d> project_right(const Eigen::Vector3d& p) const { return right.project(to_right(p)); }
  /// Essential matrix E = [T]× R: x_rᵀ E x_l = 0 for ideal normalised coordinates.
  Eigen::Matrix3d essential() const;
  /// Fundamental matrix for undistorted pixel coordinates, K_r⁻ᵀ E K_l⁻¹ (not normalised).
  Eigen::Matrix3d fundamental() const;
  /// Throws std::invalid_argument when a camera is invalid, R is not a rotation (|RᵀR − I| > 1e-6,
  /// det < 0), an entry is not finite or the baseline is zero.
  void validate() const;
  /// Recomputes the rectification (cv::stereoRectify, alpha 0). Throws std::invalid_argument when
  /// the cameras differ in image size or the baseline is 0.
  void update_rectification();

  /// Two identical cameras with parallel axes, the right one `baseline` metres along +x
  /// (T = (−baseline, 0, 0)), radial distortion k1 only, no rectification. For tests and simulations.
  static StereoRig parallel(double f, double cx, double cy, int width, int height, double baseline, double k1 = 0.0);

  /// Reads a calibration file. Throws std::invalid_argument "FILE: problem" (unreadable, missing or
  /// malformed key, inconsistent sizes, unusable cameras).
  static StereoRig load(const std::string& path);
  /// Writes the calibration file atomically (temp file + rename). Throws std::runtime_error on I/O errors.
  void save(const std::string& path) const;
};

/// The stereo rig a tracking node works with: `calibration` non-empty: that calibration file;
/// else the ideal calibration of `rig` (a name in config/rigs/ or a path, see rig.hpp). Throws
/// std::invalid_argument naming the file and the problem.
StereoRig load_stereo_rig(const std::string& calibration, const std::string& rig);

}  // namespace fires::vision
