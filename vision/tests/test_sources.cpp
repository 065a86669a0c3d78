// Frame sources without a device: V4L2 pixel-format conversion, control names and open errors;
// the files source (glob order, rate and own timing, loop, size changes, video when OpenCV can
// write one here).
#include <doctest/doctest.h>
#include <linux/videodev2.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "fires/vision/file_source.hpp"
#include "fires/vision/v4l2_capture.hpp"
#include "fires/vision/wiimote_device.hpp"
#include "fires/test/support.hpp"

using namespace fires;
using namespace fires::vision;

TEST_CASE("v4l2 conversions: GREY with padding, YUYV luma, MJPEG; malformed frames are errors") {
  const int w = 6, h = 3, bpl = 8;
  std::vector<std::uint8_t> grey(bpl * h, 0xEE), yuyv(2 * w * h), out;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      grey[static_cast<std::size_t>(y * bpl + x)] = static_cast<std::uint8_t>(10 * y + x);
      yuyv[static_cast<std::size_t>(2 * (y * w + x))] = static_cast<std::uint8_t>(10 * y + x);
      yuyv[static_cast<std::size_t>(2 * (y * w + x) + 1)] = 128;  // chroma
    }
  std::string err;
  REQUIRE(convert_to_gray(V4L2_PIX_FMT_GREY, grey.data(), grey.size(), w, h, bpl, out, &err));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) CHECK(out[static_cast<std::size_t>(y * w + x)] == 10 * y + x);
  REQUIRE(convert_to_gray(V4L2_PIX_FMT_YUYV, yuyv.data(), yuyv.size(), w, h, 2 * w, out, &err));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) CHECK(out[static_cast<std::size_t>(y * w + x)] == 10 * y + x);
  CHECK_FALSE(convert_to_gray(V4L2_PIX_FMT_YUYV, yuyv.data(), 10, w, h, 2 * w, out, &err));
  CHECK(err.find("short frame") != std::string::npos);

  cv::Mat img(48, 64, CV_8U);
  cv::randu(img, 0, 40);
  cv::rectangle(img, {10, 10}, {30, 30}, cv::Scalar(220), -1);
  std::vector<std::uint8_t> jpg;
  REQUIRE(cv::imencode(".jpg", img, jpg, {cv::IMWRITE_JPEG_QUALITY, 95}));
  REQUIRE(convert_to_gray(V4L2_PIX_FMT_MJPEG, jpg.data(), jpg.size(), 64, 48, 0, out, &err));
  CHECK(std::abs(out[20 * 64 + 20] - 220) < 8);
  CHECK_FALSE(convert_to_gray(V4L2_PIX_FMT_MJPEG, jpg.data(), jpg.size(), 32, 48, 0, out, &err));
  CHECK(err.find("expected 32x48") != std::string::npos);
  CHECK_FALSE(convert_to_gray(V4L2_PIX_FMT_MJPEG, jpg.data(), 20, 64, 48, 0, out, &err));
  CHECK_FALSE(convert_to_gray(V4L2_PIX_FMT_RGB24, grey.data(), grey.size(), w, h, bpl, out, &err));
  CHECK(err.find("unsupported pixel format") != std::string::npos);

  CHECK(normalize_control_name("Exposure Time, Absolute") == "exposure_time_absolute");
  CHECK(normalize_control_name("Auto Exposure") == "auto_exposure");
  CHECK(normalize_control_name("White Balance Temperature (Auto) ") == "white_balance_temperature_auto");
  CHECK(fourcc_to_string(V4L2_PIX_FMT_YUYV) == "YUYV");
  CHECK(fourcc_to_string(V4L2_PIX_FMT_MJPEG) == "MJPG");
}

TEST_CASE("v4l2 open errors say which device and why") {
  auto kind_of = [](V4l2Options o) {
    try {
      V4l2Capture c(o);
    } catch (const V4l2Error& e) {
      return std::make_pair(e.kind, std::string(e.what()));
    }
    return std::make_pair(V4l2Error::Kind::Other, std::string("opened"));
  };
  auto [k, msg] = kind_of({.device = "/dev/video-fires-none"});
  CHECK(k == V4l2Error::Kind::Missing);
  CHECK(msg == "camera device '/dev/video-fires-none' does not exist");
  std::tie(k, msg) = kind_of({.device = "/dev/null"});
  CHECK(k == V4l2Error::Kind::NotCapture);
  std::tie(k, msg) = kind_of({.device = "/dev/null", .pixel_format = "RGB3"});
  CHECK(k == V4l2Error::Kind::Format);
  CHECK(msg.find("unknown pixel format 'RGB3'") != std::string::npos);
}

TEST_CASE("files source: sorted globs, rate or own timing, loop, size changes") {
  test::TempDir tmp;
  for (int k = 0; k < 5; ++k) {
    cv::Mat img(20, 30, CV_8UC1, cv::Scalar(k * 40));
    REQUIRE(cv::imwrite(tmp / ("img_" + std::to_string(k) + ".png"), img));
  }
  {
    FileSource src({.inputs = {tmp / "img_*.png"}, .fps = 25});
    CHECK(src.size() == 5);
    CHECK(src.width() == 30);
    for (int k = 0; k < 5; ++k) {
      const auto f = src.next();
      REQUIRE(f);
      CHECK(f->index == static_cast<std::uint64_t>(k));
      CHECK(f->t == doctest::Approx(0.04 * k));
      CHECK(f->gray.at<std::uint8_t>(3, 3) == 40 * k);
    }
    CHECK_FALSE(src.next());
  }
  {
    test::write_file(tmp / "t.txt", "10.0\n10.5 # half a second later\n\n10.55\n11\n12\n");
    FileSource src({.inputs = {tmp / "img_*.png"}, .fps = 0, .timestamps = tmp / "t.txt", .loop = true});
    std::vector<double> t;
    for (int k = 0; k < 7; ++k) t.push_back(src.next()->t);
    CHECK(t[1] == doctest::Approx(0.5));
    CHECK(t[2] == doctest::Approx(0.55));
    CHECK(t[4] == doctest::Approx(2.0));
    CHECK(t[5] == doctest::Approx(2.5));  // looped: after the last frame + one mean period
    CHECK(t[6] == doctest::Approx(3.0));
  }
  test::write_file(tmp / "bad.txt", "1\n0.5\n");
  CHECK_THROWS_WITH_AS(FileSource({.inputs = {tmp / "img_*.png"}, .timestamps = tmp / "bad.txt"}),
                       doctest::Contains("bad.txt:2: times must be"), std::invalid_argument);
  test::write_file(tmp / "short.txt", "1\n2\n");
  CHECK_THROWS_WITH_AS(FileSource({.inputs = {tmp / "img_*.png"}, .timestamps = tmp / "short.txt"}),
                       doctest::Contains("has 2 times for 5 images"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(FileSource({.inputs = {tmp / "nothing_*.png"}, .fps = 10}), doctest::Contains("no file matches"),
                       std::invalid_argument);
  test::write_file(tmp / "text.png", "not an image");
  CHECK_THROWS_AS(FileSource({.inputs = {tmp / "text.png"}, .fps = 10}), std::invalid_argument);
  REQUIRE(cv::imwrite(tmp / "img_9.png", cv::Mat(10, 10, CV_8UC1, cv::Scalar(0))));
  FileSource src({.inputs = {tmp / "img_*.png"}, .fps = 10});
  for (int k = 0; k < 5; ++k) src.next();
  CHECK_THROWS_WITH_AS(src.next(), doctest::Contains("is 10x10, the sequence is 30x20"), std::runtime_error);
}

TEST_CASE("files source: a video at its own frame rate") {
  test::TempDir tmp;
  const std::string path = tmp / "clip.avi";
  {
    cv::VideoWriter vw(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, cv::Size(64, 48), false);
    if (!vw.isOpened()) {
      MESSAGE("skipped: this OpenCV cannot write an MJPG AVI (no video backend)");
      return;
    }
    for (int k = 0; k < 6; ++k) vw.write(cv::Mat(48, 64, CV_8UC1, cv::Scalar(30 * k)));
  }
  FileSource src({.inputs = {path}, .fps = 0});
  CHECK(src.is_video());
  int n = 0;
  while (auto f = src.next()) {
    CHECK(f->t == doctest::Approx(0.1 * n).epsilon(0.01));
    CHECK(std::abs(f->gray.at<std::uint8_t>(20, 20) - 30 * n) < 6);
    ++n;
  }
  CHECK(n == 6);
}

TEST_CASE("real Wiimote reports: empty (1023, 1023) and off-grid slots are left out, slots keep their index") {
  const auto r = wiimote_valid_slots({{{{1023, 1023}}, {{512, 384}}, {{1023, 700}}, {{0, 768}}}});
  REQUIRE(r.size() == 2);
  CHECK(r[0].slot == 1);
  CHECK(r[0].x == 512);
  CHECK(r[0].y == 384);
  CHECK(r[1].slot == 2);  // x = 1023 alone is a real source on the right edge
  CHECK(r[1].x == 1023);
  CHECK(r[1].y == 700);
  CHECK(wiimote_valid_slots({{{{-1, 5}}, {{5, -1}}, {{1024, 5}}, {{1023, 1023}}}}).empty());
  const auto all = wiimote_valid_slots({{{{0, 0}}, {{1, 1}}, {{1022, 767}}, {{3, 4}}}});
  CHECK(all.size() == 4);
}

TEST_CASE("real Wiimote event time: CLOCK_REALTIME stamp carried over to CLOCK_MONOTONIC by the clocks' offset") {
  const std::int64_t real_now = 1'700'000'000'000'000'000, mono_now = 5'000'000'000;
  CHECK(realtime_event_to_monotonic(real_now - 3'000'000, real_now, mono_now) == mono_now - 3'000'000);
  CHECK(realtime_event_to_monotonic(real_now, real_now, mono_now) == mono_now);
  // Wall clock stepped between the stamp and now: the dispatch time, not a wild value.
  CHECK(realtime_event_to_monotonic(real_now + 1'000, real_now, mono_now) == mono_now);
  CHECK(realtime_event_to_monotonic(real_now - 2'000'000'000, real_now, mono_now) == mono_now);
}
