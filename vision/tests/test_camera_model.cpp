// Camera model (OpenCV distortion, projection, Jacobian, rays), rig files, calibration files.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "fires/vision/calibration.hpp"
#include "fires/vision/rig.hpp"
#include "test_support.hpp"

using namespace fires;
using namespace fires::vision;

namespace {
CameraModel test_camera() {
  CameraModel c = CameraModel::from_hfov("cam", 640, 480, 60 * M_PI / 180, {-0.05, 0.01, 0.001, -0.0005, 0.002});
  c.intr.cy = 241.3;
  c.R = Eigen::AngleAxisd(0.1, Eigen::Vector3d(0.2, 1, 0.1).normalized()).toRotationMatrix();
  c.t = {-0.06, 0.01, 0.02};
  return c;
}
}  // namespace

TEST_CASE("projection equals cv::projectPoints with the same 5 distortion coefficients") {
  const CameraModel c = test_camera();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.3, 0.3), z(0.4, 1.5);
  std::vector<cv::Point3d> pts;
  for (int i = 0; i < 200; ++i) pts.emplace_back(u(rng), u(rng), z(rng));
  cv::Mat K, R, rvec, t,
      D = (cv::Mat_<double>(1, 5) << c.intr.dist.k1, c.intr.dist.k2, c.intr.dist.p1, c.intr.dist.p2, c.intr.dist.k3);
  cv::eigen2cv(c.intr.K(), K);
  cv::eigen2cv(c.R, R);
  cv::Rodrigues(R, rvec);
  cv::eigen2cv(Eigen::Vector3d(c.t), t);
  std::vector<cv::Point2d> ref;
  cv::projectPoints(pts, rvec, t, K, D, ref);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto p = c.project({pts[i].x, pts[i].y, pts[i].z});
    REQUIRE(p);
    CHECK(p->x() == doctest::Approx(ref[i].x).epsilon(1e-9));
    CHECK(p->y() == doctest::Approx(ref[i].y).epsilon(1e-9));
  }
  CHECK_FALSE(c.project(c.centre() - c.R.transpose() * Eigen::Vector3d(0, 0, 1)));  // behind the camera
}

TEST_CASE("undistort inverts distort; rays go back through the pixel; the Jacobian matches finite differences") {
  const CameraModel c = test_camera();
  for (double x = -0.55; x <= 0.55; x += 0.11)
    for (double y = -0.42; y <= 0.42; y += 0.07) {
      const Eigen::Vector2d xn(x, y);
      CHECK((c.undistort(c.distort(xn)) - xn).norm() < 1e-12);
    }
  const Eigen::Vector3d X(0.12, -0.08, 0.7);
  const Eigen::Vector2d px = *c.project(X);
  const Eigen::Vector3d d = c.ray(px);
  const Eigen::Vector3d back = c.centre() + d * (X - c.centre()).norm();
  CHECK((back - X).norm() < 1e-9);
  const auto J = c.project_jacobian(X);
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d h = Eigen::Vector3d::Zero();
    h[k] = 1e-6;
    const Eigen::Vector2d num = (*c.project(X + h) - *c.project(X - h)) / 2e-6;
    CHECK((J.col(k) - num).norm() < 1e-4 * num.norm() + 1e-6);
  }
  const Eigen::Vector4d Xh(X.x(), X.y(), X.z(), 1);
  const Eigen::Vector3d p = c.projection_matrix() * Xh;
  CHECK((p.head<2>() / p.z() - c.undistort_pixel(px)).norm() < 1e-9);
}

TEST_CASE("config/rigs/minoru-sim.yaml is the rig of docs/architecture.md §7") {
  const Rig rig = Rig::load(test::source("config/rigs/minoru-sim.yaml"));
  CHECK(rig.name == "minoru-sim");
  CHECK(rig.kind == "images");
  REQUIRE(rig.cameras.size() == 2);
  const auto& l = rig.cameras[0].model;
  const auto& r = rig.cameras[1].model;
  CHECK(l.intr.width == 640);
  CHECK(l.intr.height == 480);
  CHECK(2 * std::atan(320.0 / l.intr.fx) * 180 / M_PI == doctest::Approx(60));
  CHECK(l.intr.dist.k1 == -0.05);
  CHECK((r.centre() - Eigen::Vector3d(0.06, 0, 0)).norm() < 1e-12);
  CHECK(rig.cameras[1].exposure_offset_frames <= 0.5);
  CHECK(rig.sensor.background_dn == 10);
  CHECK(rig.sensor.read_noise_dn == 2);
  CHECK(rig.spot.sigma_at(0.5) == doctest::Approx(1.2));
  CHECK(rig.spot.sigma_at(1.0) == doctest::Approx(0.6));
  const Rig w = Rig::load(test::source("config/rigs/wiimote-sim.yaml"));
  CHECK(w.is_wiimote());
  CHECK(w.fps == 100);
  CHECK(w.cameras[0].model.intr.width == 1024);
  CHECK(w.cameras[0].model.intr.width / w.wiimote.sensor_width == 8);
  CHECK(w.cameras[1].model.centre().x() == doctest::Approx(0.2));
  CHECK(Rig::resolve("minoru-sim").find("config/rigs/minoru-sim.yaml") != std::string::npos);
}

TEST_CASE("rig files: every error names the file and line") {
  auto err = [](const std::string& text) {
    try {
      Rig::parse(text, "bad.yaml");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK(err("rig: x\ncameras: []\n").find("bad.yaml:1: the rig needs a non-empty list 'cameras'") != std::string::npos);
  CHECK(err("rig: x\ncameras:\n  - {name: l, width: 640}\n").find("bad.yaml:3:") != std::string::npos);
  CHECK(err("rig: x\ncameras:\n  - {name: l, width: 640, height: 480, hfov_deg: 60, colour: red}\n")
            .find("unknown key 'colour'") != std::string::npos);
  CHECK(err("rig: x\nfps: -3\ncameras:\n  - {name: l, width: 640, height: 480, hfov_deg: 60}\n")
            .find("bad.yaml:2: fps must be in") != std::string::npos);
  CHECK(err("rig: x\ncameras:\n  - {name: l, width: 640, height: 480, hfov_deg: 60, rotation: [1,0,0,0,1,0,0,0,2]}\n")
            .find("not a rotation matrix") != std::string::npos);
  CHECK(err("rig: x\ncameras: [{name: l, width: 640, height: 480, hfov_deg: 60}, {name: l, width: 640, height: 480, "
            "hfov_deg: 60}]\n")
            .find("duplicate camera name 'l'") != std::string::npos);
  CHECK(err("rig: x\nkind: wiimote\ncameras: [{name: l, width: 1000, height: 768, hfov_deg: 45}]\n")
            .find("integer multiple") != std::string::npos);
  CHECK(err("rig: [\n").find("bad.yaml:") != std::string::npos);
  CHECK_THROWS_WITH_AS(Rig::resolve("no-such-rig"), doctest::Contains("rig 'no-such-rig' not found"),
                       std::invalid_argument);
}

TEST_CASE("calibration files: the ideal calibration of a rig survives save and load") {
  const Rig rig = Rig::load(test::source("config/rigs/minoru-sim.yaml"));
  StereoCalibration cal = rig.ideal_calibration();
  CHECK(cal.baseline() == doctest::Approx(0.06));
  // x_rᵀ F x_l = 0 for a point seen by both cameras (undistorted pixels).
  const Eigen::Vector3d X(0.05, -0.03, 0.8);
  const Eigen::Vector2d pl = cal.left.undistort_pixel(*cal.left.project(X)),
                        pr = cal.right.undistort_pixel(*cal.right.project(X));
  CHECK(std::abs(Eigen::Vector3d(pr.x(), pr.y(), 1).dot(cal.F * Eigen::Vector3d(pl.x(), pl.y(), 1))) < 1e-9);
  // Rectified: both P matrices share K, and P2's translation is −f·B.
  CHECK(cal.P2(0, 3) == doctest::Approx(-cal.P2(0, 0) * 0.06).epsilon(1e-9));
  cal.rms_left = 0.11;
  cal.rms_stereo = 0.2;
  cal.views = 17;
  test::TempDir tmp;
  cal.save(tmp / "cal.yaml");
  const std::string text = test::read_file(tmp / "cal.yaml");
  CHECK(text.rfind("%YAML:1.0", 0) == 0);
  CHECK(text.find("K1: !!opencv-matrix") != std::string::npos);
  const StereoCalibration back = StereoCalibration::load(tmp / "cal.yaml");
  CHECK(back.rig == "minoru-sim");
  CHECK((back.left.intr.K() - cal.left.intr.K()).norm() < 1e-9);
  CHECK(back.right.intr.dist.k1 == doctest::Approx(-0.05));
  CHECK((back.right.t - cal.right.t).norm() < 1e-12);
  CHECK((back.F - cal.F).norm() < 1e-9 * cal.F.norm());
  CHECK((back.Q - cal.Q).norm() < 1e-9 * cal.Q.norm());
  CHECK(back.rms_stereo == 0.2);
  CHECK(back.views == 17);
  CHECK((*back.right.project(X) - *cal.right.project(X)).norm() < 1e-9);

  test::write_file(tmp / "broken.yaml", "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n");
  CHECK_THROWS_WITH_AS(StereoCalibration::load(tmp / "broken.yaml"), doctest::Contains("missing 'K1'"),
                       std::invalid_argument);
  std::string bad = text;
  bad.replace(bad.find("rows: 3"), 7, "rows: 2");
  test::write_file(tmp / "bad-k.yaml", bad);
  CHECK_THROWS_AS(StereoCalibration::load(tmp / "bad-k.yaml"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(StereoCalibration::load(tmp / "none.yaml"), doctest::Contains("does not exist"),
                       std::invalid_argument);
}
