// BlobDetector: sub-pixel accuracy and the threshold bias the refinement removes, automatic
// threshold, rejection tests, max_blobs, saturation, borders, bad parameters.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include <opencv2/imgproc.hpp>

#include "fires/vision/blob_detector.hpp"
#include "fires/vision/spot_renderer.hpp"

using namespace fires::vision;

namespace {
SensorModel sensor(double read = 2.0, double gain = 10.0) {
  SensorModel s;
  s.read_noise_dn = read;
  s.electrons_per_dn = gain;
  return s;
}
}  // namespace

TEST_CASE("noise-free sweep across a pixel: the refined centroid has no threshold bias, the thresholded one has") {
  for (const double sigma : {1.2, 0.6}) {
    SpotRenderer r(64, 64, sensor(0, 0), 1);
    std::vector<std::uint8_t> img(64 * 64);
    BlobDetector refined(BlobDetectorParams{.threshold = 22});
    BlobDetector thresholded(BlobDetectorParams{.threshold = 22, .refine_iterations = 0});
    double worst_refined = 0, worst_thresholded = 0;
    for (int i = 0; i <= 20; ++i) {
      const Eigen::Vector2d c(31.0 + 0.05 * i, 30.3 + 0.035 * i);
      // minoru-sim's LED at 0.5 m (σ 1.2 px, 2000 DN) and at 1 m (σ 0.6 px, 500 DN).
      r.render({{c, sigma, sigma == 1.2 ? 2000.0 : 500.0}}, img.data(), 64, false);
      const auto a = refined.detect(img.data(), 64, 64, 64);
      const auto b = thresholded.detect(img.data(), 64, 64, 64);
      REQUIRE(a.blobs.size() == 1);
      REQUIRE(b.blobs.size() == 1);
      worst_refined = std::max(worst_refined, (a.blobs[0].centroid - c).norm());
      worst_thresholded = std::max(worst_thresholded, (b.blobs[0].centroid - c).norm());
    }
    std::printf("σ %.1f px, noise-free, 8-bit: worst centroid error refined %.4f px, thresholded-only %.4f px\n", sigma,
                worst_refined, worst_thresholded);
    CHECK(worst_refined < 0.01);
    CHECK(worst_thresholded > 3 * worst_refined);
  }
}

TEST_CASE("automatic threshold from the histogram: background + 6σ") {
  SpotRenderer r(640, 480, sensor(), 2);
  std::vector<std::uint8_t> img(640 * 480);
  r.render({{{100.4, 200.7}, 1.2, 2000}}, img.data(), 640);
  BlobDetector det;
  const auto d = det.detect(img.data(), 640, 480, 640);
  CHECK(d.background == doctest::Approx(10.0).epsilon(0.01));
  CHECK(d.noise == doctest::Approx(std::sqrt(4.0 + 1.0 / 12)).epsilon(0.05));
  CHECK(d.threshold == doctest::Approx(10 + 6 * d.noise).epsilon(0.001));
  REQUIRE(d.blobs.size() == 1);
  CHECK((d.blobs[0].centroid - Eigen::Vector2d(100.4, 200.7)).norm() < 0.1);
  CHECK(d.blobs[0].peak == doctest::Approx(2000 / (2 * M_PI * 1.44)).epsilon(0.15));
  CHECK(d.blobs[0].flux == doctest::Approx(2000).epsilon(0.05));
  CHECK(d.blobs[0].sigma == doctest::Approx(std::sqrt(1.44 + 1.0 / 12)).epsilon(0.15));
  // Pure noise: nothing.
  r.render({}, img.data(), 640);
  CHECK(det.detect(img.data(), 640, 480, 640).blobs.empty());
}

TEST_CASE("rejections: area, aspect ratio, compactness, peak; max_blobs keeps the brightest") {
  cv::Mat img(200, 300, CV_8U, cv::Scalar(10));
  cv::line(img, {20, 20}, {80, 30}, cv::Scalar(200), 2);            // a streak: aspect
  cv::circle(img, {150, 60}, 12, cv::Scalar(200), 1);               // a ring: compactness
  cv::rectangle(img, {200, 100}, {280, 190}, cv::Scalar(200), -1);  // a lamp's glare: area
  cv::circle(img, {50, 150}, 2, cv::Scalar(25), -1);                // faint: peak
  cv::circle(img, {100, 150}, 2, cv::Scalar(200), -1);              // the one real spot
  BlobDetector det(BlobDetectorParams{.threshold = 20, .max_area = 500, .min_peak = 40});
  const auto d = det.detect(img);
  REQUIRE(d.blobs.size() == 1);
  CHECK((d.blobs[0].centroid - Eigen::Vector2d(100, 150)).norm() < 0.05);
  CHECK(d.rejected == 4);
  CHECK(d.components == 5);

  SpotRenderer r(320, 240, sensor(), 3);
  std::vector<std::uint8_t> buf(320 * 240);
  std::vector<Spot> spots;
  for (int i = 0; i < 10; ++i) spots.push_back({{20.0 + 28 * i, 100.0 + 3 * i}, 1.0, 500.0 + 100 * i});
  r.render(spots, buf.data(), 320);
  BlobDetector four(BlobDetectorParams{.max_blobs = 4});
  const auto e = four.detect(buf.data(), 320, 240, 320);
  REQUIRE(e.blobs.size() == 4);
  CHECK(e.truncated == 6);
  for (int i = 0; i < 4; ++i)
    CHECK((e.blobs[static_cast<std::size_t>(i)].centroid - spots[static_cast<std::size_t>(9 - i)].centre).norm() < 0.1);
}

TEST_CASE("saturated spots keep an unbiased centroid; spots at the border do not break anything") {
  SpotRenderer r(200, 200, sensor(), 4);
  std::vector<std::uint8_t> img(200 * 200);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0, 1);
  double worst = 0;
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector2d c(100 + u(rng), 100 + u(rng));
    r.render({{c, 1.2, 30000}}, img.data(), 200);
    const auto d = BlobDetector{}.detect(img.data(), 200, 200, 200);
    REQUIRE(d.blobs.size() == 1);
    CHECK(d.blobs[0].saturated);
    worst = std::max(worst, (d.blobs[0].centroid - c).norm());
  }
  CHECK(worst < 0.05);
  r.render({{{0.2, 0.3}, 1.2, 2000}, {{199.4, 120}, 1.2, 2000}, {{-3, 50}, 1.2, 2000}}, img.data(), 200);
  const auto d = BlobDetector{}.detect(img.data(), 200, 200, 200);
  CHECK(d.blobs.size() >= 2);
  for (const auto& b : d.blobs) CHECK(b.centroid.allFinite());
  // Degenerate images.
  std::vector<std::uint8_t> white(64 * 64, 255), black(64 * 64, 0);
  CHECK(BlobDetector{}.detect(white.data(), 64, 64, 64).blobs.empty());
  CHECK(BlobDetector{}.detect(black.data(), 64, 64, 64).blobs.empty());
}

TEST_CASE("bad parameters are refused with the name of the parameter") {
  CHECK_THROWS_WITH_AS(BlobDetector(BlobDetectorParams{.threshold = -1}), doctest::Contains("threshold"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(BlobDetector(BlobDetectorParams{.min_area = 5, .max_area = 2}), doctest::Contains("min_area"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(BlobDetector(BlobDetectorParams{.max_blobs = 0}), doctest::Contains("max_blobs"),
                       std::invalid_argument);
  cv::Mat rgb(10, 10, CV_8UC3);
  CHECK_THROWS_AS(BlobDetector{}.detect(rgb), std::invalid_argument);
}
