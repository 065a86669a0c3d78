// fires/kalman_fuser/pen_fuser.hpp — vision + inertial fusion of the pen pose (thesis §4,
// §4.1.4): "Inertial data from the smart-pen sensors is combined with the vision system data in a
// Kalman filter to detect the correct pen orientation, used to compute the pen-tip position ...
// the pen-tip position can be obtained through integration of the pen acceleration in time
// starting from the last known position computed by the vision system."
//
// Two filters run on one time line (seconds, CLOCK_MONOTONIC):
//  1. OrientationFilter — the thesis's model, eqs. 4.18–4.21 (pitch, roll, rates): gyroscope
//     rates and accelerometer tilt at the IMU rate, the vision pitch at the camera rate. Its pitch
//     and roll are what the fused PenPose reports.
//  2. A tip filter, an error-state Kalman filter over the tip position p, velocity v, the full
//     pen orientation R and the gyroscope bias b_g (12 error states). The IMU drives it: R
//     integrates the bias-corrected rate, and the tip's kinematic acceleration is the specific
//     force rotated to the world with gravity added back (a = R f + g_w) minus the rigid-body
//     terms of the IMU's lever arm r (α×r + ω×(ω×r)). Vision updates it with the LED centroid
//     C' = p + (C+T)·R x̂ and the LED axis R x̂ (eq. 4.13 split in its two measured parts), and
//     the accelerometer's gravity direction updates it with a variance that grows with the
//     estimated motion. Roll about the LED line, which vision cannot see and the accelerometer
//     sees biased while the pen accelerates, becomes observable through the position: a roll
//     error leaks gravity into a, and the vision fixes see the drift. The thesis model alone
//     cannot remove gravity correctly while the pen accelerates (its α_a assumes rest), which is
//     why the tip and the orientation used for gravity removal come from this filter.
//
// Time: IMU samples are buffered; a vision pose at time t first consumes the samples up to t,
// then updates, so measurements are fused in time order whatever their transport latencies
// (IMU samples that arrive after a later vision pose was fused are counted as late and only
// update the pitch/roll filter). Vision times are the matcher's common instant of both cameras
// (the desynchronisation is compensated there, on the blob tracks, before triangulation).
//
// Dead reckoning: a frame without a vision fix (fewer than two LEDs) is answered from the tip
// filter's prediction for at most max_dead_reckoning_s after the last fix (source
// DeadReckoned, confidence decaying to 0), then the pose is invalid until vision returns.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "fires/kalman_fuser/orientation_filter.hpp"

namespace fires::kalman_fuser {

struct FuserParams {
  OrientationParams orientation;
  /// World up (unit) and gravity magnitude; gravity in the world is −g·up.
  Eigen::Vector3d up{0, -1, 0};
  double gravity = 9.80665;
  /// IMU position in the pen frame, m (the lever arm from the tip).
  Eigen::Vector3d imu_position{0.09, 0, 0};
  /// Accelerometer white noise, m/s² per sample (sets the tilt measurement variance).
  double accel_noise = 0.05;
  /// Extra tilt variance per (m/s²)² of |‖f‖ − g| (motion makes f deviate from gravity).
  double accel_dynamic_gain = 1.0;
  /// Gyroscope white noise, rad/s per sample.
  double gyro_noise = 0.01;
  /// Tip filter: white-noise density of the acceleration error (accelerometer noise and bias,
  /// lever-arm terms), m²/s³; gyroscope angle random walk, rad²/s; gyro bias random walk,
  /// (rad/s)²/s.
  double accel_error_psd = 0.003;
  double gyro_psd = 1e-6;
  double gyro_bias_psd = 1e-6;
  /// Initial gyro bias standard deviation, rad/s.
  double gyro_bias_sd = 0.02;
  /// Floors added to the vision covariances: centroid, m²; axis, rad²; pitch, rad².
  double vision_centroid_floor = 1e-8;
  double vision_axis_floor = 1e-6;
  double vision_pitch_floor = 1e-6;
  /// Vision fixes whose normalised innovation (χ², 6 dof: centroid and axis) exceeds this and
  /// whose centroid is more than vision_outlier_m from the prediction are rejected as outliers
  /// (blended blobs, a wrong pairing); vision_gate 0 = accept all. The first fix after a gap
  /// longer than vision_gate_max_age_s is always accepted (the prediction has drifted).
  double vision_gate = 40.0;
  double vision_outlier_m = 0.003;
  double vision_gate_max_age_s = 0.1;
  /// Longest dead-reckoned span after the last vision fix, s.
  double max_dead_reckoning_s = 0.3;
  /// IMU considered present when its last sample is at most this old, s.
  double imu_timeout_s = 0.1;
  /// Throws std::invalid_argument naming the first bad value.
  void validate() const;
};

struct ImuInput {
  double t = 0;
  /// Specific force, pen frame, m/s².
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();
  /// Angular rate, pen frame, rad/s.
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();
};

struct VisionInput {
  double t = 0;
  /// False when fewer than two LEDs were identified.
  bool valid = false;
  /// eq. 4.13's tip, its axis (unit, tip → LEDs) and their covariances.
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();
  Eigen::Matrix3d tip_cov = Eigen::Matrix3d::Identity() * 1e-6;
  Eigen::Matrix3d direction_cov = Eigen::Matrix3d::Identity() * 1e-4;
  /// Covariance of the LED centroid C' (= tip + lever·direction), m².
  Eigen::Matrix3d centroid_cov = Eigen::Matrix3d::Identity() * 2.5e-7;
  /// Distance from the tip to the LED centroid along the axis, C + T of eq. 4.13, m.
  double lever = 0.08;
  double confidence = 1.0;
};

enum class Source { Vision, Fused, DeadReckoned };

struct FusedPose {
  double t = 0;
  bool valid = false;
  Source source = Source::Vision;
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Matrix3d tip_cov = Eigen::Matrix3d::Zero();
  double pitch = 0, roll = 0;
  /// Time since the last vision fix, s.
  double since_vision_s = 0;
  double confidence = 0;
};

class PenFuser {
 public:
  explicit PenFuser(FuserParams p = {});
  /// An IMU sample (any order; samples older than the filter time count as late).
  void add_imu(const ImuInput& s);
  /// A camera frame's vision result; returns the fused pose at its time.
  FusedPose add_vision(const VisionInput& v);
  /// The state predicted to time t without a measurement (same rules as a frame without a fix).
  FusedPose predict(double t);

  std::uint64_t late_imu() const { return late_imu_; }
  std::uint64_t late_vision() const { return late_vision_; }
  std::uint64_t rejected_vision() const { return rejected_vision_; }
  const OrientationFilter& orientation() const { return ori_; }
  /// True when an IMU sample at most imu_timeout_s old (relative to t) has been fused.
  bool imu_present(double t) const;

 private:
  static constexpr int N = 12;  // error state: δp, δv, φ (world attitude), δb_g
  using VectorN = Eigen::Matrix<double, N, 1>;
  using MatrixN = Eigen::Matrix<double, N, N>;
  void advance_to(double t);
  void step_imu(const ImuInput& s);
  // Propagates the tip filter over dt with specific force f and body rate w (pen frame).
  void propagate(double dt, const Eigen::Vector3d& f, const Eigen::Vector3d& w);
  /// Returns false (and changes nothing) when the normalised innovation exceeds `gate` (> 0)
  /// and the first three residuals are longer than `min_outlier`.
  template <int M>
  bool correct(const Eigen::Matrix<double, M, 1>& residual, const Eigen::Matrix<double, M, N>& H,
               const Eigen::Matrix<double, M, M>& R, double gate = 0, double min_outlier = 0);
  void gravity_update(const ImuInput& s);
  void orientation_measurements(const ImuInput& s);
  FusedPose output(double t, Source src) const;

  FuserParams p_;
  OrientationFilter ori_;
  bool started_ = false;
  double t_ = 0;
  std::deque<ImuInput> buf_;
  std::optional<ImuInput> last_imu_;
  Eigen::Vector3d last_omega_w_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d last_acc_ = Eigen::Vector3d::Zero();  // tip acceleration at the last IMU sample
  bool tip_init_ = false;
  Eigen::Vector3d p_tip_ = Eigen::Vector3d::Zero(), v_tip_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d bias_g_ = Eigen::Vector3d::Zero();
  MatrixN P_ = MatrixN::Identity();
  double last_fix_t_ = -1e300;
  double last_fix_conf_ = 0;
  std::uint64_t late_imu_ = 0, late_vision_ = 0, rejected_vision_ = 0;
};

}  // namespace fires::kalman_fuser
