// fires/vision/calibration.hpp — a stereo calibration (thesis §4.1.1, Zhang's method) and its
// file: OpenCV FileStorage YAML written by `calibrate` and read by every downstream node.
//
// File (`%YAML:1.0`, matrices as `!!opencv-matrix`, all lengths in metres):
//   rig, camera_left, camera_right   names
//   image_width, image_height        px (both cameras)
//   K1, D1, K2, D2                   3×3 camera matrices, 1×5 distortion (k1 k2 p1 p2 k3)
//   R, T                             right camera pose: x_right = R·x_left + T (T in metres)
//   E, F                             essential and fundamental matrices (x_rᵀ F x_l = 0, px)
//   R1, R2, P1, P2, Q                cv::stereoRectify outputs (alpha = 0)
//   rms_left, rms_right, rms_stereo  reprojection RMS, px
//   views                            image pairs used
//   created                          ISO 8601 time of writing
// The world frame of the system is the left camera frame of this file (docs/architecture.md §4).
//
//   auto cal = StereoCalibration::load("config/calib/minoru.yaml");
//   auto px = cal.left.project(X);    // distortion included
//   Eigen::Matrix<double,3,4> P = cal.right.projection_matrix();
#pragma once

#include <string>

#include <Eigen/Core>

#include "fires/vision/camera_model.hpp"

namespace fires::vision {

struct StereoCalibration {
  std::string rig;
  /// Left camera: identity pose (it defines the world).
  CameraModel left;
  /// Right camera: R, t = stereo R, T.
  CameraModel right;
  Eigen::Matrix3d E = Eigen::Matrix3d::Zero(), F = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d R1 = Eigen::Matrix3d::Identity(), R2 = Eigen::Matrix3d::Identity();
  Eigen::Matrix<double, 3, 4> P1 = Eigen::Matrix<double, 3, 4>::Zero(), P2 = Eigen::Matrix<double, 3, 4>::Zero();
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();
  double rms_left = 0, rms_right = 0, rms_stereo = 0;
  int views = 0;

  /// Baseline |T|, m.
  double baseline() const { return right.t.norm(); }
  /// Recomputes E, F (from K, R, T) and R1, R2, P1, P2, Q (cv::stereoRectify, alpha 0).
  /// Throws std::invalid_argument when the cameras differ in image size or the baseline is 0.
  void update_derived();

  /// Reads a calibration file. Throws std::invalid_argument "FILE: problem" (unreadable,
  /// missing or malformed key, inconsistent sizes).
  static StereoCalibration load(const std::string& path);
  /// Writes the file atomically (temp file + rename). Throws std::runtime_error on I/O errors.
  void save(const std::string& path) const;
};

}  // namespace fires::vision
