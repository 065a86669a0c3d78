// Camera model (OpenCV distortion, projection, undistortion, Jacobians, rays), stereo rigs, rig
// files, calibration files.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "fires/vision/rig.hpp"
#include "fires/vision/stereo_rig.hpp"
#include "fires/test/support.hpp"
#include "rigs.hpp"

using namespace fires;
using namespace fires::vision;

namespace {
CameraModel test_camera() {
  CameraModel c = CameraModel::from_hfov("cam", 640, 480, 60 * M_PI / 180, {-0.05, 0.01, 0.001, -0.0005, 0.002});
  c.cy = 241.3;
  return c;
}
Pose test_pose() {
  return {Eigen::AngleAxisd(0.1, Eigen::Vector3d(0.2, 1, 0.1).normalized()).toRotationMatrix(), {-0.06, 0.01, 0.02}};
}

using test_rigs::converging;
}  // namespace

TEST_CASE("projection equals cv::projectPoints with the same 5 distortion coefficients") {
  const CameraModel c = test_camera();
  const Pose pose = test_pose();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.3, 0.3), z(0.4, 1.5);
  std::vector<cv::Point3d> pts;
  for (int i = 0; i < 200; ++i) pts.emplace_back(u(rng), u(rng), z(rng));
  cv::Mat K, R, rvec, t, D = (cv::Mat_<double>(1, 5) << c.dist.k1, c.dist.k2, c.dist.p1, c.dist.p2, c.dist.k3);
  cv::eigen2cv(c.K(), K);
  cv::eigen2cv(pose.R, R);
  cv::Rodrigues(R, rvec);
  cv::eigen2cv(Eigen::Vector3d(pose.t), t);
  std::vector<cv::Point2d> ref;
  cv::projectPoints(pts, rvec, t, K, D, ref);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto p = c.project(pose.to_camera({pts[i].x, pts[i].y, pts[i].z}));
    REQUIRE(p);
    CHECK(p->x() == doctest::Approx(ref[i].x).epsilon(1e-9));
    CHECK(p->y() == doctest::Approx(ref[i].y).epsilon(1e-9));
  }
  CHECK_FALSE(c.project(pose.to_camera(pose.centre() - pose.R.transpose() * Eigen::Vector3d(0, 0, 1))));  // behind
  CHECK_FALSE(c.project({0, 0, std::nan("")}));
}

TEST_CASE("undistort inverts distort; rays go back through the pixel; the Jacobians match finite differences") {
  const CameraModel c = test_camera();
  const Pose pose = test_pose();
  for (double x = -0.55; x <= 0.55; x += 0.11)
    for (double y = -0.42; y <= 0.42; y += 0.07) {
      const Eigen::Vector2d xn(x, y);
      const auto back = c.undistort(c.normalised_to_pixel(xn));
      REQUIRE(back);
      CHECK((*back - xn).norm() < 1e-12);
    }
  const Eigen::Vector3d X(0.12, -0.08, 0.7);
  const Eigen::Vector2d px = *c.project(pose.to_camera(X));
  const Eigen::Vector3d d = pose.R.transpose() * *c.ray(px);
  const Eigen::Vector3d back = pose.centre() + d * (X - pose.centre()).norm();
  CHECK((back - X).norm() < 1e-9);
  const Eigen::Matrix<double, 2, 3> J = c.project_jacobian(pose.to_camera(X)) * pose.R;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d h = Eigen::Vector3d::Zero();
    h[k] = 1e-6;
    const Eigen::Vector2d num = (*c.project(pose.to_camera(X + h)) - *c.project(pose.to_camera(X - h))) / 2e-6;
    CHECK((J.col(k) - num).norm() < 1e-4 * num.norm() + 1e-6);
  }
  const Eigen::Vector4d Xh(X.x(), X.y(), X.z(), 1);
  const Eigen::Vector3d p = c.projection_matrix(pose) * Xh;
  CHECK((p.head<2>() / p.z() - *c.undistort_pixel(px)).norm() < 1e-9);

  const StereoRig g = converging();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector2d xn(u(rng), 0.75 * u(rng));
    const Eigen::Vector2d q = g.left.normalised_to_pixel(xn);
    const auto b = g.left.undistort(q);
    REQUIRE(b);
    CHECK((*b - xn).norm() < 1e-12);
    // ∂(ideal normalised)/∂(pixel) against central differences.
    const Eigen::Matrix2d Ju = g.left.undistort_jacobian(xn);
    for (int k = 0; k < 2; ++k) {
      Eigen::Vector2d dp = Eigen::Vector2d::Zero();
      dp(k) = 1e-4;
      const Eigen::Vector2d num = (*g.left.undistort(q + dp) - *g.left.undistort(q - dp)) / 2e-4;
      CHECK((num - Ju.col(k)).norm() < 1e-9);
    }
  }
}

TEST_CASE("undistort fails (std::nullopt) beyond the fold of a strong distortion, not with a wrong ray") {
  CameraModel c = CameraModel::from_hfov("fisheye-ish", 640, 480, 100 * M_PI / 180, {-0.4});
  // x_d = x(1 − 0.4 r²) peaks at r = 1/√1.2 (x_d ≈ 0.608): farther out no ideal point maps there.
  CHECK(c.undistort(c.distorted_to_pixel({0.55, 0})));
  CHECK_FALSE(c.undistort(c.distorted_to_pixel({0.7, 0})));
  CHECK_FALSE(c.ray(c.distorted_to_pixel({0.7, 0})));
  CHECK_FALSE(c.undistort({std::nan(""), 3}));
}

TEST_CASE("stereo rig: essential and fundamental matrices hold for projected points; validate rejects bad rigs") {
  const StereoRig g = converging();
  const Eigen::Vector3d X(0.05, -0.03, 0.9);
  const Eigen::Vector2d ml = *g.left.undistort(*g.project_left(X)), mr = *g.right.undistort(*g.project_right(X));
  CHECK(std::abs(Eigen::Vector3d(mr.x(), mr.y(), 1).dot(g.essential() * Eigen::Vector3d(ml.x(), ml.y(), 1))) < 1e-12);
  const Eigen::Vector2d pl = *g.left.undistort_pixel(*g.project_left(X)),
                        pr = *g.right.undistort_pixel(*g.project_right(X));
  CHECK(std::abs(Eigen::Vector3d(pr.x(), pr.y(), 1).dot(g.fundamental() * Eigen::Vector3d(pl.x(), pl.y(), 1))) <
        1e-9 * g.fundamental().norm() * 1e6);
  CHECK((g.right_center() - g.right_pose().centre()).norm() < 1e-15);
  CHECK_NOTHROW(g.validate());
  StereoRig bad = g;
  bad.T.setZero();
  CHECK_THROWS_WITH_AS(bad.validate(), doctest::Contains("baseline"), std::invalid_argument);
  bad = g;
  bad.R(0, 0) = 2;
  CHECK_THROWS_WITH_AS(bad.validate(), doctest::Contains("not a rotation"), std::invalid_argument);
  bad = g;
  bad.left.fx = -1;
  CHECK_THROWS_WITH_AS(bad.validate(), doctest::Contains("camera 'left': focal lengths"), std::invalid_argument);
  Eigen::Matrix3d K = g.left.K();
  K(1, 0) = 0.5;
  CHECK_THROWS_WITH_AS(CameraModel::from_K("x", K, {}, 10, 10), doctest::Contains("[fx s cx; 0 fy cy; 0 0 1]"),
                       std::invalid_argument);
}

TEST_CASE("config/rigs/minoru-sim.yaml is the rig of docs/architecture.md §7") {
  const Rig rig = Rig::load(test::source("config/rigs/minoru-sim.yaml"));
  CHECK(rig.name == "minoru-sim");
  CHECK(rig.kind == "images");
  REQUIRE(rig.cameras.size() == 2);
  const auto& l = rig.cameras[0].model;
  CHECK(l.width == 640);
  CHECK(l.height == 480);
  CHECK(2 * std::atan(320.0 / l.fx) * 180 / M_PI == doctest::Approx(60));
  CHECK(l.dist.k1 == -0.05);
  CHECK((rig.cameras[1].pose.centre() - Eigen::Vector3d(0.06, 0, 0)).norm() < 1e-12);
  CHECK(rig.cameras[1].exposure_offset_frames <= 0.5);
  CHECK(rig.sensor.background_dn == 10);
  CHECK(rig.sensor.read_noise_dn == 2);
  CHECK(rig.spot.sigma_at(0.5) == doctest::Approx(1.2));
  CHECK(rig.spot.sigma_at(1.0) == doctest::Approx(0.6));
  const Rig w = Rig::load(test::source("config/rigs/wiimote-sim.yaml"));
  CHECK(w.is_wiimote());
  CHECK(w.fps == 100);
  CHECK(w.cameras[0].model.width == 1024);
  CHECK(w.cameras[0].model.width / w.wiimote.sensor_width == 8);
  CHECK(w.cameras[1].pose.centre().x() == doctest::Approx(0.2));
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
  StereoRig cal = rig.ideal_calibration();
  CHECK(cal.baseline() == doctest::Approx(0.06));
  // x_rᵀ F x_l = 0 for a point seen by both cameras (undistorted pixels).
  const Eigen::Vector3d X(0.05, -0.03, 0.8);
  const Eigen::Vector2d pl = *cal.left.undistort_pixel(*cal.project_left(X)),
                        pr = *cal.right.undistort_pixel(*cal.project_right(X));
  const Eigen::Matrix3d F = cal.fundamental();
  CHECK(std::abs(Eigen::Vector3d(pr.x(), pr.y(), 1).dot(F * Eigen::Vector3d(pl.x(), pl.y(), 1))) <
        1e-9 * F.norm() * 1e4);
  // Rectified: both P matrices share K, and P2's translation is −f·B.
  const Rectification& rect = cal.rectification;
  CHECK(rect.P2(0, 3) == doctest::Approx(-rect.P2(0, 0) * 0.06).epsilon(1e-9));
  cal.rms_left = 0.11;
  cal.rms_stereo = 0.2;
  cal.views = 17;
  test::TempDir tmp;
  cal.save(tmp / "cal.yaml");
  const std::string text = test::read_file(tmp / "cal.yaml");
  CHECK(text.rfind("%YAML:1.0", 0) == 0);
  CHECK(text.find("K1: !!opencv-matrix") != std::string::npos);
  const StereoRig back = StereoRig::load(tmp / "cal.yaml");
  CHECK(back.name == "minoru-sim");
  CHECK((back.left.K() - cal.left.K()).norm() < 1e-9);
  CHECK(back.right.dist.k1 == doctest::Approx(-0.05));
  CHECK((back.T - cal.T).norm() < 1e-12);
  CHECK((back.R - cal.R).norm() < 1e-12);
  CHECK((back.fundamental() - cal.fundamental()).norm() < 1e-9 * cal.fundamental().norm());
  CHECK((back.rectification.Q - rect.Q).norm() < 1e-9 * rect.Q.norm());
  CHECK(back.rms_stereo == 0.2);
  CHECK(back.views == 17);
  CHECK((*back.project_right(X) - *cal.project_right(X)).norm() < 1e-9);
  // The file's E and F are the rig's (F up to its scale).
  cv::FileStorage fs(tmp / "cal.yaml", cv::FileStorage::READ);
  cv::Mat Ef, Ff;
  fs["E"] >> Ef;
  fs["F"] >> Ff;
  Eigen::Matrix3d E, Fe;
  cv::cv2eigen(Ef, E);
  cv::cv2eigen(Ff, Fe);
  CHECK((E - cal.essential()).norm() < 1e-12);
  CHECK((Fe.normalized() - cal.fundamental().normalized()).norm() < 1e-9);

  test::write_file(tmp / "broken.yaml", "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n");
  CHECK_THROWS_WITH_AS(StereoRig::load(tmp / "broken.yaml"), doctest::Contains("missing 'K1'"), std::invalid_argument);
  std::string bad = text;
  bad.replace(bad.find("rows: 3"), 7, "rows: 2");
  test::write_file(tmp / "bad-k.yaml", bad);
  CHECK_THROWS_AS(StereoRig::load(tmp / "bad-k.yaml"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(StereoRig::load(tmp / "none.yaml"), doctest::Contains("does not exist"), std::invalid_argument);
  // load_stereo_rig: a calibration file, else the rig's ideal calibration.
  CHECK((load_stereo_rig(tmp / "cal.yaml", "wiimote-sim").T - cal.T).norm() < 1e-12);
  CHECK(load_stereo_rig("", "wiimote-sim").baseline() == doctest::Approx(0.2));
  CHECK_THROWS_WITH_AS(load_stereo_rig("", ""), doctest::Contains("no calibration file and no rig"),
                       std::invalid_argument);
}
