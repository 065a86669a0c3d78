#include "fires/kalman_fuser/orientation_filter.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fires::kalman_fuser {

namespace {
double wrap_pi(double a) {
  a = std::fmod(a + M_PI, 2 * M_PI);
  if (a < 0) a += 2 * M_PI;
  return a - M_PI;
}
}  // namespace

void OrientationParams::validate() const {
  for (double v : {q_angle, q_rate, p0_angle, p0_rate})
    if (!(v >= 0) || !std::isfinite(v))
      throw std::invalid_argument("orientation filter noise values must be finite and >= 0");
}

Eigen::Vector2d pitch_roll_rates(const Eigen::Vector3d& w, double pitch, double roll) {
  const double sg = std::sin(roll), cg = std::cos(roll);
  return {sg * w.z() - cg * w.y(), w.x() - std::tan(pitch) * (cg * w.z() + sg * w.y())};
}

double pitch_of_axis(const Eigen::Vector3d& axis, const Eigen::Vector3d& up) {
  return std::asin(std::clamp(axis.normalized().dot(up.normalized()), -1.0, 1.0));
}

Eigen::Quaterniond orientation_from_axis(const Eigen::Vector3d& axis, double roll, const Eigen::Vector3d& up) {
  const Eigen::Vector3d x = axis.normalized();
  const Eigen::Vector3d u = up.normalized();
  Eigen::Vector3d z0 = u - u.dot(x) * x;
  if (z0.norm() < 1e-9) {
    // Vertical axis: any horizontal direction will do for roll 0.
    z0 = x.unitOrthogonal();
  }
  z0.normalize();
  const Eigen::Vector3d y0 = z0.cross(x);
  Eigen::Matrix3d R0;
  R0.col(0) = x;
  R0.col(1) = y0;
  R0.col(2) = z0;
  return Eigen::Quaterniond(R0 * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()).toRotationMatrix()).normalized();
}

OrientationFilter::OrientationFilter(OrientationParams p) : p_(p) { p_.validate(); }

void OrientationFilter::initialise(double pitch, double roll) {
  x_ << pitch, roll, 0, 0;
  P_.setZero();
  P_(0, 0) = P_(1, 1) = p_.p0_angle;
  P_(2, 2) = P_(3, 3) = p_.p0_rate;
  init_ = true;
}

void OrientationFilter::predict(double dt) {
  if (!(dt > 0)) return;
  Matrix4 A = Matrix4::Identity();  // eq. 4.20
  A(0, 2) = A(1, 3) = dt;
  x_ = A * x_;
  x_(1) = wrap_pi(x_(1));
  // Discretised white-noise densities: rate random walk integrates into the angles.
  Matrix4 Q = Matrix4::Zero();
  const double qa = p_.q_angle, qr = p_.q_rate;
  for (int k = 0; k < 2; ++k) {
    Q(k, k) = qa * dt + qr * dt * dt * dt / 3;
    Q(k, k + 2) = Q(k + 2, k) = qr * dt * dt / 2;
    Q(k + 2, k + 2) = qr * dt;
  }
  P_ = A * P_ * A.transpose() + Q;
}

void OrientationFilter::update_row(int i, double z, double var, bool wrap) {
  if (!(var > 0) || !std::isfinite(z)) return;
  double innov = z - x_(i);
  if (wrap) innov = wrap_pi(innov);
  const double S = P_(i, i) + var;
  const Vector4 K = P_.col(i) / S;
  x_ += K * innov;
  x_(1) = wrap_pi(x_(1));
  // Joseph-free form is fine for a scalar update with S > 0; symmetrise against round-off.
  P_ -= K * P_.row(i);
  P_ = 0.5 * (P_ + P_.transpose()).eval();
}

void OrientationFilter::update_vision_pitch(double pitch, double var) { update_row(0, pitch, var, false); }

void OrientationFilter::update_accel(double pitch, double roll, double var_pitch, double var_roll) {
  update_row(0, pitch, var_pitch, false);
  if (std::cos(x_(0)) > 0.1) update_row(1, roll, var_roll, true);
}

void OrientationFilter::update_gyro(const Eigen::Vector3d& omega_pen, double var) {
  const Eigen::Vector2d r = pitch_roll_rates(omega_pen, x_(0), x_(1));
  update_row(2, r(0), var, false);
  const double c = std::cos(x_(0));
  if (std::abs(c) > 0.1) update_row(3, r(1), var / (c * c), false);  // tan θ amplifies the noise
}

}  // namespace fires::kalman_fuser
