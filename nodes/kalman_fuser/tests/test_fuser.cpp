// Sensor fusion (thesis §4.1.4, eqs. 4.18–4.21): the orientation filter converges on a synthetic
// rotation and beats each sensor alone; the tip filter beats vision alone on a moving pen and
// dead-reckons through an occlusion for at most the configured time.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "fires/kalman_fuser/pen_fuser.hpp"
#include "fires/motion/motion.hpp"

using namespace fires::kalman_fuser;

namespace {

const Eigen::Vector3d kUp(0, -1, 0);
constexpr double g = 9.80665;

struct Tilt {
  double pitch, roll;
};
// Tilt of an orientation in fires::pen_driver's convention, computed from scratch.
Tilt tilt_of(const Eigen::Quaterniond& q) {
  const Eigen::Vector3d u = q.conjugate() * kUp;
  return {std::asin(u.x()), std::atan2(u.y(), u.z())};
}

// Body rate of an orientation trajectory by central differences.
template <class F>
Eigen::Vector3d body_rate(F&& R, double t) {
  const double h = 1e-5;
  const Eigen::Quaterniond d = R(t - h).conjugate() * R(t + h);
  const Eigen::AngleAxisd aa(d);
  return aa.axis() * aa.angle() / (2 * h);
}

double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

}  // namespace

TEST_CASE("orientation_from_axis follows fires::motion::pose_from_axis and the tilt convention") {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    const double roll = 3 * u(rng);
    const Eigen::Quaterniond mine = orientation_from_axis(axis, roll, kUp);
    const Eigen::Quaterniond theirs = fires::motion::pose_from_axis({0, 0, 0.5}, axis, roll, kUp).orientation;
    CHECK(mine.angularDistance(theirs) < 1e-9);
    const Tilt t = tilt_of(mine);
    CHECK(t.pitch == doctest::Approx(pitch_of_axis(axis, kUp)).epsilon(1e-9));
    CHECK(wrap(t.roll - roll) == doctest::Approx(0).epsilon(1e-9));
  }
}

TEST_CASE("pitch_roll_rates is the derivative of the tilt along a rotation") {
  auto R = [](double t) {
    return orientation_from_axis(Eigen::Vector3d(std::cos(0.7 * t), -0.8 + 0.3 * std::sin(t), 0.4).normalized(),
                                 0.2 + std::sin(1.3 * t), kUp);
  };
  for (double t = 0.1; t < 3; t += 0.37) {
    const Eigen::Vector3d w = body_rate(R, t);
    const Tilt a = tilt_of(R(t - 1e-5)), b = tilt_of(R(t + 1e-5));
    const Eigen::Vector2d num((b.pitch - a.pitch) / 2e-5, wrap(b.roll - a.roll) / 2e-5);
    const Tilt now = tilt_of(R(t));
    const Eigen::Vector2d ana = pitch_roll_rates(w, now.pitch, now.roll);
    CHECK((num - ana).norm() < 1e-4);
  }
}

TEST_CASE("orientation filter: converges on a synthetic rotation and beats each sensor alone") {
  // The pen swings in pitch and roll and turns in azimuth; IMU at 100 Hz, vision at 30 Hz.
  auto R = [](double t) {
    const double pitch = 0.9 + 0.35 * std::sin(2 * M_PI * 0.4 * t);
    const double az = 0.5 * std::sin(2 * M_PI * 0.15 * t);
    const Eigen::Vector3d up = kUp;
    const Eigen::Vector3d h = Eigen::Vector3d(std::cos(az), 0, -std::sin(az));
    return orientation_from_axis(std::cos(pitch) * h + std::sin(pitch) * up, 0.3 + 0.5 * std::sin(2 * M_PI * 0.3 * t),
                                 up);
  };
  std::mt19937_64 rng(2);
  std::normal_distribution<double> n(0, 1);
  const double accel_sd = 0.05, gyro_sd = 0.01, vision_sd = 0.015;  // m/s², rad/s, rad
  const Eigen::Vector3d gyro_bias(0.02, -0.015, 0.01);
  OrientationParams op;
  OrientationFilter f(op);
  f.initialise(0.0, 0.0);  // far from the truth: the filter must converge
  double se_f = 0, se_v = 0, se_a = 0, se_g = 0, se_fr = 0, se_ar = 0, se_gr = 0;
  int nv = 0, na = 0;
  Tilt gyro_only = tilt_of(R(0));
  double err_after_1s = 0;
  const double dt = 0.01;
  for (int k = 1; k <= 2000; ++k) {
    const double t = k * dt;
    const Eigen::Quaterniond q = R(t);
    const Tilt truth = tilt_of(q);
    // Accelerometer: gravity plus a hand's small swinging acceleration and white noise.
    const Eigen::Vector3d a_dyn(0.3 * std::sin(7 * t), 0.2 * std::cos(5 * t), 0.25 * std::sin(3 * t));
    const Eigen::Vector3d f_pen =
        q.conjugate() * (a_dyn + g * kUp) + accel_sd * Eigen::Vector3d(n(rng), n(rng), n(rng));
    const Eigen::Vector3d w = body_rate(R, t) + gyro_bias + gyro_sd * Eigen::Vector3d(n(rng), n(rng), n(rng));
    f.predict(dt);
    f.update_gyro(w, gyro_sd * gyro_sd);
    const Eigen::Vector3d u = f_pen.normalized();
    const double pa = std::asin(u.x()), ra = std::atan2(u.y(), u.z());
    const double var_a = std::pow(0.04, 2);  // what the dynamic acceleration does to the tilt
    f.update_accel(pa, ra, var_a, var_a / std::pow(std::cos(pa), 2));
    // Gyro only: integrate the measured rates from the true start.
    const Eigen::Vector2d rates = pitch_roll_rates(w, gyro_only.pitch, gyro_only.roll);
    gyro_only.pitch += rates(0) * dt;
    gyro_only.roll += rates(1) * dt;
    if (k % 3 == 0) {
      const double pv = truth.pitch + vision_sd * n(rng);
      f.update_vision_pitch(pv, vision_sd * vision_sd);
      if (t > 2) {
        se_v += std::pow(pv - truth.pitch, 2);
        ++nv;
      }
    }
    if (std::abs(t - 1.0) < 1e-9)
      err_after_1s = std::abs(f.pitch() - truth.pitch) + std::abs(wrap(f.roll() - truth.roll));
    if (t > 2) {
      se_f += std::pow(f.pitch() - truth.pitch, 2);
      se_fr += std::pow(wrap(f.roll() - truth.roll), 2);
      se_a += std::pow(pa - truth.pitch, 2);
      se_ar += std::pow(wrap(ra - truth.roll), 2);
      se_g += std::pow(gyro_only.pitch - truth.pitch, 2);
      se_gr += std::pow(wrap(gyro_only.roll - truth.roll), 2);
      ++na;
    }
  }
  const double rf = std::sqrt(se_f / na), rv = std::sqrt(se_v / nv), ra = std::sqrt(se_a / na),
               rg = std::sqrt(se_g / na);
  const double rfr = std::sqrt(se_fr / na), rar = std::sqrt(se_ar / na), rgr = std::sqrt(se_gr / na);
  MESSAGE("pitch RMSE (mrad): fused " << rf * 1e3 << ", vision " << rv * 1e3 << ", accelerometer " << ra * 1e3
                                      << ", gyro integration " << rg * 1e3);
  MESSAGE("roll RMSE (mrad): fused " << rfr * 1e3 << ", accelerometer " << rar * 1e3 << ", gyro " << rgr * 1e3);
  CHECK(err_after_1s < 0.05);  // converged from a 0.9 rad initial error within a second
  CHECK(rf < 0.7 * rv);
  CHECK(rf < 0.7 * ra);
  CHECK(rf < 0.7 * rg);
  CHECK(rfr < 0.7 * rar);
  CHECK(rfr < 0.7 * rgr);
}

namespace {

// Ideal IMU of a pen motion (the physics of fires-pen-sim's model, without quantisation).
ImuInput ideal_imu(const fires::motion::PenState& s, const Eigen::Vector3d& imu_pos, double t) {
  ImuInput i;
  i.t = t;
  const Eigen::Vector3d a = s.point_acceleration(imu_pos);
  i.accel = s.orientation.conjugate() * (a - Eigen::Vector3d(0, g, 0));
  i.gyro = s.angular_velocity_pen();
  return i;
}

struct RunResult {
  double vision_rmse = 0, fused_rmse = 0, dr_rmse = 0, dr_max = 0;
  int dr_frames = 0, invalid_frames = 0, fused_frames = 0;
};

// A pen drawing a figure-eight at 0.7 m, vision 30 Hz with 1 mm noise, IMU 100 Hz; vision is
// lost for `gap_s` from t = 3 s.
RunResult run_pen(double gap_s, std::uint64_t seed, double noise = 1.0) {
  using namespace fires::motion;
  const PenMotion m =
      MotionBuilder(pose_from_axis({0, 0, 0.7}, {0.2, -0.9, -0.4}, 0.3))
          .hold(0.5)
          .figure_eight(
              {.center = {0, 0, 0.7}, .width = 0.15, .height = 0.08, .normal = {0, 0, 1}, .period_s = 3, .turns = 2})
          .build();
  FuserParams fp;
  PenFuser fuser(fp);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0, 1);
  // Vision as eq. 4.13 produces it: a noisy LED centroid and a noisy axis, tip = C' − lever·d.
  const double centroid_sd = 0.0005 * noise, dir_sd = 0.008 * noise + 1e-9, lever = 0.085;
  RunResult r;
  double se_v = 0, se_f = 0, se_d = 0;
  int nv = 0;
  int next_imu = 0, next_cam = 0;
  const double t_end = 6.5;
  while (true) {
    const double ti = next_imu * 0.01, tc = next_cam / 30.0 + 0.004;
    if (ti > t_end && tc > t_end) break;
    if (ti <= tc) {
      ImuInput s = ideal_imu(m.at(ti), fp.imu_position, ti);
      s.accel += noise * (0.02 * Eigen::Vector3d(n(rng), n(rng), n(rng)) + Eigen::Vector3d(0.02, -0.01, 0.015));
      s.gyro += noise * (0.004 * Eigen::Vector3d(n(rng), n(rng), n(rng)) + Eigen::Vector3d(0.01, -0.005, 0.008));
      fuser.add_imu(s);
      ++next_imu;
    } else {
      const PenState st = m.at(tc);
      VisionInput v;
      v.t = tc;
      v.valid = !(tc >= 3.0 && tc < 3.0 + gap_s);
      v.direction = (st.axis() + dir_sd * Eigen::Vector3d(n(rng), n(rng), n(rng))).normalized();
      const Eigen::Vector3d centroid =
          st.tip + lever * st.axis() + centroid_sd * Eigen::Vector3d(n(rng), n(rng), n(rng));
      v.tip = centroid - lever * v.direction;
      v.tip_cov = Eigen::Matrix3d::Identity() * (centroid_sd * centroid_sd + lever * lever * dir_sd * dir_sd);
      v.direction_cov = Eigen::Matrix3d::Identity() * dir_sd * dir_sd;
      v.centroid_cov = Eigen::Matrix3d::Identity() * (centroid_sd * centroid_sd + 1e-12);
      v.lever = lever;
      const FusedPose f = fuser.add_vision(v);
      if (tc > 1.0) {
        if (v.valid) {
          CHECK(f.valid);
          CHECK(f.source == Source::Fused);
          se_v += (v.tip - st.tip).squaredNorm();
          se_f += (f.tip - st.tip).squaredNorm();
          ++nv;
        } else if (f.valid) {
          CHECK(f.source == Source::DeadReckoned);
          CHECK(f.since_vision_s <= fp.max_dead_reckoning_s + 1e-9);
          const double e = (f.tip - st.tip).norm();
          se_d += e * e;
          r.dr_max = std::max(r.dr_max, e);
          ++r.dr_frames;
        } else {
          ++r.invalid_frames;
        }
      }
      ++next_cam;
    }
  }
  r.vision_rmse = std::sqrt(se_v / nv);
  r.fused_rmse = std::sqrt(se_f / nv);
  r.dr_rmse = r.dr_frames ? std::sqrt(se_d / r.dr_frames) : 0;
  r.fused_frames = nv;
  MESSAGE("rejected vision fixes: " << fuser.rejected_vision() << ", late IMU: " << fuser.late_imu());
  return r;
}

}  // namespace

TEST_CASE("tip fusion: noise-free sensors reproduce the motion") {
  const RunResult z = run_pen(0.25, 3, 0.0);
  MESSAGE("noise-free: vision " << z.vision_rmse * 1e3 << " mm, fused " << z.fused_rmse * 1e3
                                << " mm, dead-reckoned max " << z.dr_max * 1e3 << " mm");
  CHECK(z.dr_max < 0.002);  // integration (trapezoid, held samples between IMU ticks) over 0.25 s
}

TEST_CASE("tip fusion: beats vision alone on a moving pen; dead reckoning bounded in time and error") {
  const RunResult a = run_pen(0.25, 3);
  MESSAGE("tip RMSE: vision " << a.vision_rmse * 1e3 << " mm, fused " << a.fused_rmse * 1e3 << " mm; dead-reckoned "
                              << a.dr_frames << " frames, RMSE " << a.dr_rmse * 1e3 << " mm, max " << a.dr_max * 1e3
                              << " mm");
  CHECK(a.fused_rmse < 0.8 * a.vision_rmse);
  CHECK(a.dr_frames >= 6);  // 0.25 s at 30 Hz: every frame of the gap dead-reckoned
  CHECK(a.invalid_frames == 0);
  CHECK(a.dr_max < 0.006);

  // A 0.6 s gap: dead reckoning stops after 0.3 s (frames flagged invalid), vision resumes.
  const RunResult b = run_pen(0.6, 4);
  CHECK(b.dr_frames >= 8);
  CHECK(b.dr_frames <= 10);
  CHECK(b.invalid_frames >= 8);
  CHECK(b.fused_rmse < 0.8 * b.vision_rmse);
}

TEST_CASE("tip fusion: without an IMU the vision pose passes through; late samples are counted") {
  PenFuser f;
  VisionInput v;
  v.valid = true;
  v.t = 1.0;
  v.tip = {0.01, 0.02, 0.5};
  v.direction = Eigen::Vector3d(0, -1, 0);
  const FusedPose p = f.add_vision(v);
  CHECK(p.valid);
  CHECK(p.source == Source::Vision);
  CHECK((p.tip - v.tip).norm() < 1e-12);
  v.valid = false;
  v.t = 1.05;
  CHECK_FALSE(f.add_vision(v).valid);  // no IMU: no dead reckoning
  ImuInput late;
  late.t = 0.5;
  late.accel = {0, 0, g};
  f.add_imu(late);
  CHECK(f.late_imu() == 1);
  FuserParams bad;
  bad.imu_timeout_s = 0;
  CHECK_THROWS_AS(PenFuser{bad}, std::invalid_argument);
}
