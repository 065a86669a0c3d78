// The blob detector stage: Params{} are the node's defaults, a rendered frame gives its spots,
// incomplete frames are refused and counted, bad params fail with one sentence.
#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "fires/blob_detector/blob_detector.hpp"
#include "fires/vision/spot_renderer.hpp"

using namespace fires;

TEST_CASE("blob detector stage: defaults, spots of a frame, refused frames") {
  std::vector<std::string> names;
  blob_detector::Params defaults;
  defaults.visit([&](const char* n, auto&, const char* doc) {
    names.emplace_back(n);
    CHECK(std::string(doc).size() > 10);
  });
  CHECK(names.size() == 13);
  CHECK(defaults.detector.max_blobs == 16);

  vision::SpotRenderer r(160, 120, vision::SensorModel{}, 3);
  std::vector<std::uint8_t> img(160 * 120);
  r.render({{{40.3, 60.2}, 1.2, 2000}, {{120.7, 30.4}, 1.0, 1500}}, img.data(), 160);
  blob_detector::BlobDetector d(defaults);
  const auto det = d.process({img.data(), img.size(), 160, 120, 160, true});
  REQUIRE(det);
  REQUIRE(det->blobs.size() == 2);
  CHECK((det->blobs[0].centroid - Eigen::Vector2d(40.3, 60.2)).norm() < 0.1);
  CHECK(blob_detector::blob_flags(det->blobs[0]) == 0);

  CHECK_FALSE(d.process({img.data(), img.size() - 1, 160, 120, 160, true}));  // truncated
  CHECK_FALSE(d.process({img.data(), img.size(), 160, 120, 100, true}));      // stride below the width
  CHECK_FALSE(d.process({img.data(), img.size(), 160, 120, 160, false}));     // not 8-bit gray
  CHECK_FALSE(d.process({nullptr, 0, 160, 120, 160, true}));
  CHECK(d.refused() == 4);

  blob_detector::Params bad = defaults;
  bad.detector.max_area = 0;
  CHECK_THROWS_AS(blob_detector::BlobDetector{bad}, std::invalid_argument);
}
