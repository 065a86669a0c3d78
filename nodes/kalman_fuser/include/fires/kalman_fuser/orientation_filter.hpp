// fires/kalman_fuser/orientation_filter.hpp — the sensor-fusion model of thesis §4.1.4.
//
// State x = [θ γ ω_θ ω_γ]ᵀ: pen pitch θ and roll γ with their rates. Discrete Kalman filter
// (eqs. 4.14–4.17) with the constant-rate transition of eqs. 4.18/4.20,
//   A = [1 0 dt 0; 0 1 0 dt; 0 0 1 0; 0 0 0 1],
// process noise from the continuous white-noise densities q_angle (on the angles) and q_rate (on
// the rates, a random walk), and the measurements of eqs. 4.19/4.21 (whose right-hand side is
// the state x(t), docs/thesis-readings.md):
//   α_v = [θ γ] + R_v   vision: the LED line gives the axis, hence θ; roll about a line of
//                       collinear LEDs is not observable, so only the θ row is used;
//   α_a = [θ γ] + R_a   accelerometer: pitch and roll from the gravity direction;
//   ω_g = [ω_θ ω_γ] + R_g   the gyroscope as a further measurement: the body rate mapped to
//                       pitch/roll rates at the current angles (pitch_roll_rates()).
// Angles follow fires::pen_driver's tilt convention: with u the world "up" in the pen frame,
// θ = asin(u_x), γ = atan2(u_y, u_z); roll innovations are wrapped to (−π, π].
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace fires::kalman_fuser {

struct OrientationParams {
  /// Process noise densities: angles, rad²/s; rates (random walk), (rad/s)²/s.
  double q_angle = 1e-6;
  double q_rate = 10.0;
  /// Initial variances, rad² and (rad/s)².
  double p0_angle = 0.1;
  double p0_rate = 1.0;
  /// Throws std::invalid_argument for negative or non-finite values.
  void validate() const;
};

/// Pitch/roll rates (θ̇, γ̇) produced by a body angular rate ω (pen frame, rad/s) at angles θ, γ:
/// θ̇ = sin γ ω_z − cos γ ω_y, γ̇ = ω_x − tan θ (cos γ ω_z + sin γ ω_y).
Eigen::Vector2d pitch_roll_rates(const Eigen::Vector3d& omega_pen, double pitch, double roll);

/// Pitch of a pen axis (unit, world) given the world up direction: asin(axis·up).
double pitch_of_axis(const Eigen::Vector3d& axis, const Eigen::Vector3d& up);

/// Pen orientation (pen frame → world) with axis `axis` and roll `roll` about it, in the
/// convention of fires::motion::pose_from_axis (roll 0: pen +z in the vertical plane through the
/// axis, on the up side). For a vertical axis roll is measured from an arbitrary horizontal z.
Eigen::Quaterniond orientation_from_axis(const Eigen::Vector3d& axis, double roll, const Eigen::Vector3d& up);

class OrientationFilter {
 public:
  using Vector4 = Eigen::Matrix<double, 4, 1>;
  using Matrix4 = Eigen::Matrix<double, 4, 4>;

  explicit OrientationFilter(OrientationParams p = {});
  bool initialised() const { return init_; }
  /// Starts the filter at the given angles (rates 0, initial variances from the params).
  void initialise(double pitch, double roll);
  /// eq. 4.20 over dt seconds (dt ≤ 0 does nothing).
  void predict(double dt);
  /// Vision pitch (θ row of eq. 4.21) with variance var (rad²).
  void update_vision_pitch(double pitch, double var);
  /// Accelerometer pitch and roll (rows 3–4 of eq. 4.21) with their variances.
  void update_accel(double pitch, double roll, double var_pitch, double var_roll);
  /// Gyroscope: the body rate converted at the current angles; var: (rad/s)² per axis. The roll
  /// rate is skipped where it is ill-conditioned (|cos θ| < 0.1).
  void update_gyro(const Eigen::Vector3d& omega_pen, double var);
  double pitch() const { return x_(0); }
  double roll() const { return x_(1); }
  const Vector4& state() const { return x_; }
  const Matrix4& covariance() const { return P_; }

 private:
  void update_row(int state_index, double z, double var, bool wrap);
  OrientationParams p_;
  bool init_ = false;
  Vector4 x_ = Vector4::Zero();
  Matrix4 P_ = Matrix4::Identity();
};

}  // namespace fires::kalman_fuser
