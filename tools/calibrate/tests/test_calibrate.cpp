// Must-show: calibration round trip on synthetic chessboard views of minoru-sim (focal within
// 0.5 %, principal point within 1 px, baseline within 0.5 mm, stereo RMS < 0.3 px); a view without
// the pattern is reported and skipped. Runs the real `calibrate` binary.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "fires/vision/stereo_calibration.hpp"
#include "fires/test/process.hpp"

using namespace fires;
using namespace fires::launch;
using namespace fires::vision;
using nlohmann::json;

namespace {
// The sanitizer build renders ≈ 10× slower: it checks the same code paths on 10 views (which meet
// the same bounds for seed 1); the Release build checks the 25-view calibration.
#ifdef FIRES_SANITIZE
constexpr int kViews = 10;
constexpr double kTimeoutS = 400;
#else
constexpr int kViews = 25;
constexpr double kTimeoutS = 120;
#endif

json last_json(const std::string& out) {
  std::string last;
  std::istringstream ss(out);
  for (std::string l; std::getline(ss, l);)
    if (!l.empty() && l[0] == '{') last = l;
  return json::parse(last);
}

void check_against_rig(const StereoRig& cal, const Rig& rig) {
  const auto ideal = rig.ideal_calibration();
  for (const auto& [est, tru] : {std::pair{&cal.left, &ideal.left}, std::pair{&cal.right, &ideal.right}}) {
    CHECK(std::abs(est->fx / tru->fx - 1) < 0.005);
    CHECK(std::abs(est->fy / tru->fy - 1) < 0.005);
    CHECK(std::abs(est->cx - tru->cx) < 1.0);
    CHECK(std::abs(est->cy - tru->cy) < 1.0);
    CHECK(est->dist.k1 == doctest::Approx(-0.05).epsilon(0.2));
  }
  CHECK(std::abs(cal.baseline() - ideal.baseline()) < 0.0005);
  CHECK(cal.rms_stereo < 0.3);
  std::printf(
      "calibration vs minoru-sim: fx %.3f/%.3f (true %.3f), cx %.3f cy %.3f (true %.1f %.1f), k1 %.4f, baseline %.3f "
      "mm "
      "(true 60), T (%.3f, %.3f, %.3f) mm, RMS left %.3f right %.3f stereo %.3f px\n",
      cal.left.fx, cal.right.fx, ideal.left.fx, cal.left.cx, cal.left.cy, ideal.left.cx, ideal.left.cy,
      cal.left.dist.k1, cal.baseline() * 1000, cal.T.x() * 1000, cal.T.y() * 1000, cal.T.z() * 1000, cal.rms_left,
      cal.rms_right, cal.rms_stereo);
}
}  // namespace

TEST_CASE("calibrate --synthetic minoru-sim recovers the rig; a pair without the board is reported and skipped") {
  const Rig rig = Rig::load(test::source("config/rigs/minoru-sim.yaml"));
  test::TempDir tmp;
  const std::string views = tmp / "views";
  auto r = run_capture({test::bin("calibrate"), "--synthetic", test::source("config/rigs/minoru-sim.yaml"), "--views",
                        std::to_string(kViews), "--seed", "1", "--save-views", views, "-o", tmp / "cal.yaml", "--json"},
                       kTimeoutS);
  CAPTURE(r.err);
  REQUIRE(r.exit_code() == 0);
  auto j = last_json(r.out);
  CHECK(j["ok"] == true);
  CHECK(j["views_used"] == kViews);
  CHECK(j["truth"]["focal_rel_error_max"].get<double>() < 0.005);
  CHECK(j["truth"]["principal_point_error_px_max"].get<double>() < 1.0);
  CHECK(std::abs(j["truth"]["baseline_error_mm"].get<double>()) < 0.5);
  const auto cal = StereoRig::load(tmp / "cal.yaml");
  CHECK(cal.name == "minoru-sim");
  CHECK(cal.views == kViews);
  check_against_rig(cal, rig);
  CHECK(test::read_file(tmp / "cal.yaml").rfind("%YAML:1.0", 0) == 0);

  // The saved views plus one pair that shows no board: reported by name, skipped, same result.
  cv::Mat blank(480, 640, CV_8U, cv::Scalar(70));
  cv::randn(blank, 70, 2);
  REQUIRE(cv::imwrite(views + "/left_99.png", blank));
  REQUIRE(cv::imwrite(views + "/right_99.png", blank));
  r = run_capture({test::bin("calibrate"), "--left", views + "/left_*.png", "--right", views + "/right_*.png", "-o",
                   tmp / "cal2.yaml", "--rig-name", "minoru-sim", "--json"},
                  kTimeoutS);
  CAPTURE(r.err);
  REQUIRE(r.exit_code() == 0);
  CHECK(r.err.find("left_99.png + right_99.png") != std::string::npos);
  CHECK(r.err.find("chessboard 9x6 not found in the left image") != std::string::npos);
  CHECK(r.err.find("skipped") != std::string::npos);
  j = last_json(r.out);
  CHECK(j["views_used"] == kViews);
  REQUIRE(j["views_rejected"].size() == 1);
  CHECK(j["views_rejected"][0]["name"] == "left_99.png + right_99.png");
  check_against_rig(StereoRig::load(tmp / "cal2.yaml"), rig);

  // The RMS gate: refuses to write unless forced (on the first 10 views, to keep the test short).
  r = run_capture({test::bin("calibrate"), "--left", views + "/left_0*.png", "--right", views + "/right_0*.png", "-o",
                   tmp / "cal3.yaml", "--max-rms", "0.001"},
                  kTimeoutS);
  CHECK(r.exit_code() == 2);
  CHECK(r.err.find("exceeds --max-rms 0.001 px; not writing") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(tmp / "cal3.yaml"));
  r = run_capture({test::bin("calibrate"), "--left", views + "/left_0*.png", "--right", views + "/right_0*.png", "-o",
                   tmp / "cal3.yaml", "--max-rms", "0.001", "--force"},
                  kTimeoutS);
  CHECK(r.exit_code() == 0);
  CHECK(std::filesystem::exists(tmp / "cal3.yaml"));
}

TEST_CASE("calibrate: bad usage and bad input are one sentence and exit 2") {
  test::TempDir tmp;
  auto run = [&](std::vector<std::string> args) {
    args.insert(args.begin(), test::bin("calibrate"));
    return run_capture(args, 30);
  };
  CHECK(run({"--help"}).exit_code() == 0);
  auto r = run({"-o", tmp / "c.yaml"});
  CHECK(r.exit_code() == 2);
  r = run({"--synthetic", "minoru-sim", "--board", "9y6", "-o", tmp / "c.yaml"});
  CHECK(r.exit_code() == 2);
  CHECK(r.err.find("board size '9y6' must be COLSxROWS") != std::string::npos);
  r = run({"--synthetic", "no-such-rig", "-o", tmp / "c.yaml"});
  CHECK(r.exit_code() == 2);
  CHECK(r.err.find("rig 'no-such-rig' not found") != std::string::npos);
  r = run({"--synthetic", "wiimote-sim", "-o", tmp / "c.yaml"});
  CHECK(r.exit_code() == 2);
  CHECK(r.err.find("wiimote rig") != std::string::npos);
  r = run({"--left", tmp / "none_*.png", "--right", tmp / "none_*.png", "-o", tmp / "c.yaml"});
  CHECK(r.exit_code() == 2);
  CHECK(r.err.find("no file matches --left") != std::string::npos);
  r = run({"--devices", "/dev/video-fires-missing,/dev/video-fires-missing2", "-o", tmp / "c.yaml"});
  CHECK(r.exit_code() == 2);
  CHECK(r.err.find("camera device '/dev/video-fires-missing' does not exist") != std::string::npos);
  r = run({"--synthetic", "minoru-sim", "-o", "/nonexistent-dir/c.yaml"});
  CHECK(r.exit_code() == 2);
  CHECK(r.err.find("output directory '/nonexistent-dir' does not exist") != std::string::npos);
}

TEST_CASE("circle grids render and calibrate too") {
  const Rig rig = Rig::load(test::source("config/rigs/minoru-sim.yaml"));
  const auto p = CalibrationPattern::parse("acircles", "4x11", 0.02);
  const auto views = render_synthetic_views(rig, p, 8, 5);
  const auto res = calibrate_stereo(views, p, {});
  CHECK(res.used.size() >= 6);
  CHECK(res.cal.rms_stereo < 0.5);
  CHECK(std::abs(res.cal.baseline() - 0.06) < 0.002);
}
