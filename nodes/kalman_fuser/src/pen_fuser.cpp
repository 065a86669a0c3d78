#include "fires/kalman_fuser/pen_fuser.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/LU>

namespace fires::kalman_fuser {

namespace {
Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}
Eigen::Quaterniond exp_q(const Eigen::Vector3d& phi) {
  const double a = phi.norm();
  if (a < 1e-12) return Eigen::Quaterniond(1, 0.5 * phi.x(), 0.5 * phi.y(), 0.5 * phi.z()).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(a, phi / a));
}
}  // namespace

void FuserParams::validate() const {
  orientation.validate();
  auto nonneg = [](double v, const char* n) {
    if (!(v >= 0) || !std::isfinite(v))
      throw std::invalid_argument(std::string("fuser: ") + n + " must be finite and >= 0");
  };
  nonneg(accel_noise, "accel_noise");
  nonneg(accel_dynamic_gain, "accel_dynamic_gain");
  nonneg(gyro_noise, "gyro_noise");
  nonneg(accel_error_psd, "accel_error_psd");
  nonneg(gyro_psd, "gyro_psd");
  nonneg(gyro_bias_psd, "gyro_bias_psd");
  nonneg(gyro_bias_sd, "gyro_bias_sd");
  nonneg(vision_centroid_floor, "vision_centroid_floor");
  nonneg(vision_axis_floor, "vision_axis_floor");
  nonneg(vision_pitch_floor, "vision_pitch_floor");
  nonneg(max_dead_reckoning_s, "max_dead_reckoning_s");
  nonneg(vision_gate, "vision_gate");
  nonneg(vision_outlier_m, "vision_outlier_m");
  nonneg(vision_gate_max_age_s, "vision_gate_max_age_s");
  if (!(imu_timeout_s > 0)) throw std::invalid_argument("fuser: imu_timeout_s must be > 0");
  if (!(gravity > 0)) throw std::invalid_argument("fuser: gravity must be > 0");
  if (!(up.norm() > 0.5) || !up.allFinite()) throw std::invalid_argument("fuser: up must be a unit vector");
  if (!imu_position.allFinite()) throw std::invalid_argument("fuser: imu_position must be finite");
}

PenFuser::PenFuser(FuserParams p) : p_(std::move(p)), ori_(p_.orientation) {
  p_.validate();
  p_.up.normalize();
}

bool PenFuser::imu_present(double t) const { return last_imu_ && t - last_imu_->t <= p_.imu_timeout_s; }

void PenFuser::add_imu(const ImuInput& s) {
  if (!s.accel.allFinite() || !s.gyro.allFinite() || !std::isfinite(s.t)) return;
  if (started_ && s.t < t_) {
    ++late_imu_;
    orientation_measurements(s);  // still informative about the tilt; its motion is already past
    return;
  }
  auto it = std::upper_bound(buf_.begin(), buf_.end(), s.t, [](double t, const ImuInput& a) { return t < a.t; });
  buf_.insert(it, s);
  // Without vision the buffer would grow forever: consume what is more than a second old.
  while (!buf_.empty() && buf_.back().t - buf_.front().t > 1.0) {
    step_imu(buf_.front());
    buf_.pop_front();
  }
}

// ---- the thesis's pitch/roll filter (eqs. 4.18–4.21) -----------------------------------------

void PenFuser::orientation_measurements(const ImuInput& s) {
  const double n = s.accel.norm();
  if (!(n > 0)) return;
  const Eigen::Vector3d u = s.accel / n;
  const double pa = std::asin(std::clamp(u.x(), -1.0, 1.0));
  const double ra = std::atan2(u.y(), u.z());
  if (!ori_.initialised()) ori_.initialise(pa, ra);
  ori_.update_gyro(s.gyro, p_.gyro_noise * p_.gyro_noise);
  // The specific force points "up" only at rest: motion (the tip filter's acceleration when it
  // runs, else |‖f‖ − g| and the centripetal term at the sensor) makes the tilt less trustworthy.
  const double centripetal = s.gyro.squaredNorm() * p_.imu_position.norm();
  double dyn = (n - p_.gravity) * (n - p_.gravity) + centripetal * centripetal;
  if (tip_init_) dyn += last_acc_.squaredNorm();
  const double g2 = p_.gravity * p_.gravity;
  const double var = (p_.accel_noise * p_.accel_noise + p_.accel_dynamic_gain * dyn) / g2;
  const double c2 = std::max(std::cos(pa) * std::cos(pa), 0.01);
  ori_.update_accel(pa, ra, var, var / c2);
}

// ---- the tip filter (error-state Kalman filter) ------------------------------------------------

void PenFuser::propagate(double dt, const Eigen::Vector3d& f, const Eigen::Vector3d& w) {
  if (!tip_init_ || !(dt > 0)) return;
  const Eigen::Vector3d wc = w - bias_g_;
  q_ = (q_ * exp_q(wc * dt)).normalized();
  const Eigen::Matrix3d R = q_.toRotationMatrix();
  const Eigen::Vector3d w_w = R * wc;
  const Eigen::Vector3d alpha = (w_w - last_omega_w_) / dt;
  const Eigen::Vector3d r = R * p_.imu_position;
  const Eigen::Vector3d Rf = R * f;
  const Eigen::Vector3d a = Rf - p_.gravity * p_.up - alpha.cross(r) - w_w.cross(w_w.cross(r));
  p_tip_ += v_tip_ * dt + 0.5 * a * dt * dt;
  v_tip_ += a * dt;
  last_acc_ = a;
  last_omega_w_ = w_w;

  MatrixN F = MatrixN::Zero();
  F.block<3, 3>(0, 3).setIdentity();
  F.block<3, 3>(3, 6) = -skew(Rf);
  F.block<3, 3>(6, 9) = -R;
  const MatrixN Fd = F * dt;
  const MatrixN Phi = MatrixN::Identity() + Fd + 0.5 * Fd * Fd;
  MatrixN Q = MatrixN::Zero();
  const double qa = p_.accel_error_psd;
  Q.block<3, 3>(0, 0).diagonal().setConstant(qa * dt * dt * dt / 3);
  Q.block<3, 3>(0, 3).diagonal().setConstant(qa * dt * dt / 2);
  Q.block<3, 3>(3, 0).diagonal().setConstant(qa * dt * dt / 2);
  Q.block<3, 3>(3, 3).diagonal().setConstant(qa * dt);
  Q.block<3, 3>(6, 6).diagonal().setConstant(p_.gyro_psd * dt);
  Q.block<3, 3>(9, 9).diagonal().setConstant(p_.gyro_bias_psd * dt);
  P_ = Phi * P_ * Phi.transpose() + Q;
}

template <int M>
bool PenFuser::correct(const Eigen::Matrix<double, M, 1>& residual, const Eigen::Matrix<double, M, N>& H,
                       const Eigen::Matrix<double, M, M>& R, double gate, double min_outlier) {
  const Eigen::Matrix<double, M, M> S = H * P_ * H.transpose() + R;
  const Eigen::Matrix<double, M, M> Si = S.inverse();
  if (gate > 0 && residual.dot(Si * residual) > gate && residual.template head<3>().norm() > min_outlier) return false;
  const Eigen::Matrix<double, N, M> K = P_ * H.transpose() * Si;
  const VectorN dx = K * residual;
  p_tip_ += dx.segment<3>(0);
  v_tip_ += dx.segment<3>(3);
  q_ = (exp_q(dx.segment<3>(6)) * q_).normalized();
  bias_g_ += dx.segment<3>(9);
  const MatrixN IKH = MatrixN::Identity() - K * H;
  P_ = IKH * P_ * IKH.transpose() + K * R * K.transpose();  // Joseph form
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  return true;
}

void PenFuser::gravity_update(const ImuInput& s) {
  // A zero-acceleration pseudo-measurement: at rest f/|f| = Rᵀ up. Its variance grows with the
  // estimated kinematic acceleration, so it only acts while the pen is (nearly) still.
  const double n = s.accel.norm();
  if (!(n > 0)) return;
  const Eigen::Matrix3d R = q_.toRotationMatrix();
  const Eigen::Vector3d z = s.accel / n;
  const Eigen::Vector3d h = R.transpose() * p_.up;
  const double dyn = last_acc_.squaredNorm() + (n - p_.gravity) * (n - p_.gravity);
  const double var = (p_.accel_noise * p_.accel_noise + p_.accel_dynamic_gain * dyn) / (p_.gravity * p_.gravity);
  Eigen::Matrix<double, 3, N> H = Eigen::Matrix<double, 3, N>::Zero();
  H.block<3, 3>(0, 6) = R.transpose() * skew(p_.up);
  correct<3>(z - h, H, Eigen::Matrix3d::Identity() * var);
}

void PenFuser::step_imu(const ImuInput& s) {
  if (!started_) {
    started_ = true;
    t_ = s.t;
  }
  if (s.t < t_) {
    ++late_imu_;
    orientation_measurements(s);
    return;
  }
  const double dt = s.t - t_;
  ori_.predict(dt);
  const bool continuous = last_imu_ && s.t - last_imu_->t <= p_.imu_timeout_s;
  // Trapezoidal: the mean of the previous and this sample over the interval.
  const Eigen::Vector3d f = continuous ? Eigen::Vector3d(0.5 * (last_imu_->accel + s.accel)) : s.accel;
  const Eigen::Vector3d w = continuous ? Eigen::Vector3d(0.5 * (last_imu_->gyro + s.gyro)) : s.gyro;
  propagate(dt, f, w);
  last_imu_ = s;
  t_ = s.t;
  orientation_measurements(s);
  if (tip_init_) gravity_update(s);
}

void PenFuser::advance_to(double t) {
  while (!buf_.empty() && buf_.front().t <= t) {
    step_imu(buf_.front());
    buf_.pop_front();
  }
  if (!started_) {
    started_ = true;
    t_ = t;
    return;
  }
  if (t <= t_) return;
  const double dt = t - t_;
  ori_.predict(dt);
  // Hold the last IMU sample up to t (its successors are still in transit).
  if (imu_present(t)) propagate(dt, last_imu_->accel, last_imu_->gyro);
  t_ = t;
}

FusedPose PenFuser::output(double t, Source src) const {
  FusedPose o;
  o.t = t;
  o.valid = true;
  o.source = src;
  o.tip = p_tip_;
  o.velocity = v_tip_;
  o.tip_cov = P_.topLeftCorner<3, 3>();
  o.direction = q_ * Eigen::Vector3d::UnitX();
  o.pitch = ori_.pitch();
  o.roll = ori_.roll();
  o.since_vision_s = std::max(0.0, t - last_fix_t_);
  constexpr double ref = 1e-6;  // (1 mm)²: confidence 0.5 at 1 mm RMS per axis
  o.confidence = ref / (ref + o.tip_cov.trace() / 3);
  return o;
}

FusedPose PenFuser::predict(double t) {
  if (started_ && t < t_) {
    ++late_vision_;
    t = t_;
  }
  advance_to(t);
  const double since = t - last_fix_t_;
  if (tip_init_ && imu_present(t) && since <= p_.max_dead_reckoning_s) {
    FusedPose o = output(t, Source::DeadReckoned);
    const double decay = p_.max_dead_reckoning_s > 0 ? 1.0 - since / p_.max_dead_reckoning_s : 0.0;
    o.confidence = std::min(o.confidence, last_fix_conf_) * std::max(decay, 0.0);
    return o;
  }
  FusedPose o;
  o.t = t;
  o.valid = false;
  o.since_vision_s = last_fix_t_ > -1e299 ? since : -1;
  o.pitch = ori_.pitch();
  o.roll = ori_.roll();
  return o;
}

FusedPose PenFuser::add_vision(const VisionInput& v) {
  if (!v.valid || !v.tip.allFinite() || !v.direction.allFinite() || !(v.direction.norm() > 0)) return predict(v.t);
  double t = v.t;
  if (started_ && t < t_) {
    ++late_vision_;
    t = t_;
  }
  advance_to(t);
  const Eigen::Vector3d dv = v.direction.normalized();
  const Eigen::Vector3d& up = p_.up;

  // Thesis model: the vision pitch, variance from the axis covariance (dθ = g·dd,
  // g = (up − (up·d) d)/cos θ).
  const double pitch_v = pitch_of_axis(dv, up);
  const double c = std::max(std::cos(pitch_v), 1e-3);
  const Eigen::Vector3d g = (up - up.dot(dv) * dv) / c;
  if (!ori_.initialised()) ori_.initialise(pitch_v, 0.0);
  ori_.update_vision_pitch(pitch_v, g.dot(v.direction_cov * g) + p_.vision_pitch_floor);

  const double since = t - last_fix_t_;
  if (!imu_present(t)) {
    last_fix_t_ = t;
    last_fix_conf_ = v.confidence;
    // Vision only: pass the measurement through; the tip filter restarts when the IMU returns.
    tip_init_ = false;
    FusedPose o;
    o.t = t;
    o.valid = true;
    o.source = Source::Vision;
    o.tip = v.tip;
    o.direction = dv;
    o.tip_cov = v.tip_cov;
    o.pitch = ori_.pitch();
    o.roll = ori_.roll();
    o.confidence = v.confidence;
    return o;
  }

  const Eigen::Vector3d centroid = v.tip + v.lever * dv;
  const Eigen::Matrix3d Rc = v.centroid_cov + Eigen::Matrix3d::Identity() * p_.vision_centroid_floor;
  const Eigen::Matrix3d Rd = v.direction_cov + Eigen::Matrix3d::Identity() * p_.vision_axis_floor;
  if (!tip_init_ || since > p_.max_dead_reckoning_s) {
    // (Re)start at the vision pose, rolled as the accelerometer (thesis filter) says.
    p_tip_ = v.tip;
    v_tip_.setZero();
    q_ = orientation_from_axis(dv, ori_.roll(), up);
    P_.setZero();
    P_.block<3, 3>(0, 0) = v.tip_cov + Eigen::Matrix3d::Identity() * p_.vision_centroid_floor;
    P_.block<3, 3>(3, 3) = Eigen::Matrix3d::Identity() * 0.25;  // (0.5 m/s)²
    const double axis_var = 0.5 * Rd.trace();
    P_.block<3, 3>(6, 6) = axis_var * (Eigen::Matrix3d::Identity() - dv * dv.transpose()) + 0.05 * dv * dv.transpose();
    P_.block<3, 3>(9, 9) = Eigen::Matrix3d::Identity() * p_.gyro_bias_sd * p_.gyro_bias_sd;
    last_omega_w_ = q_ * (last_imu_->gyro - bias_g_);
    tip_init_ = true;
    last_fix_t_ = t;
    last_fix_conf_ = v.confidence;
    return output(t, Source::Fused);
  }

  // Vision update: centroid C' = p + L·R x̂ and axis R x̂ (δ(R x̂) = −[R x̂]× φ).
  const Eigen::Vector3d d = q_ * Eigen::Vector3d::UnitX();
  Eigen::Matrix<double, 6, 1> r;
  r.head<3>() = centroid - (p_tip_ + v.lever * d);
  r.tail<3>() = dv - d;
  Eigen::Matrix<double, 6, N> H = Eigen::Matrix<double, 6, N>::Zero();
  H.block<3, 3>(0, 0).setIdentity();
  H.block<3, 3>(0, 6) = -v.lever * skew(d);
  H.block<3, 3>(3, 6) = -skew(d);
  Eigen::Matrix<double, 6, 6> R = Eigen::Matrix<double, 6, 6>::Zero();
  R.block<3, 3>(0, 0) = Rc;
  R.block<3, 3>(3, 3) = Rd;
  const double gate = since <= p_.vision_gate_max_age_s ? p_.vision_gate : 0.0;
  if (!correct<6>(r, H, R, gate, p_.vision_outlier_m)) {
    // An outlier: answer from the prediction, like a frame without a fix.
    ++rejected_vision_;
    return predict(t);
  }
  last_fix_t_ = t;
  last_fix_conf_ = v.confidence;
  return output(t, Source::Fused);
}

}  // namespace fires::kalman_fuser
