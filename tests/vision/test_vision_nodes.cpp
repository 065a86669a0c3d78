// The vision nodes as real processes under the real launcher: the synthetic stereo pipeline
// (frames, ground truth, blob lists, shared epoch, desynchronisation, interference), the files
// source's timing, V4L2 errors (and a v4l2loopback stream when the machine has one), the
// emulated Wiimote node, and the shipped graphs.
#include <doctest/doctest.h>
#include <dirent.h>
#include <fcntl.h>
#include <linux/videodev2.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "fires/motion/motion.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/test/process.hpp"
#include "fires/vision/wiimote_device.hpp"

using namespace fires;
using namespace fires::launch;
using namespace fires::runtime;
using nlohmann::json;

namespace {

json run_graph(const std::string& graph, const std::vector<std::string>& sets, const test::TempDir& tmp,
               double timeout = 60) {
  const std::string out = tmp / "rec.json";
  std::vector<std::string> argv = {
      test::bin("fires"), "launch", graph, "--namespace", test::unique_namespace("vis"), "--set", "rec.out=" + out};
  for (const auto& s : sets) {
    argv.push_back("--set");
    argv.push_back(s);
  }
  test::Running launch(argv);
  const int code = launch.wait_exit(timeout);
  CAPTURE(launch.output());
  REQUIRE(code == 0);
  return json::parse(test::read_file(out));
}

double dist(const json& a, double x, double y) { return std::hypot(a[0].get<double>() - x, a[1].get<double>() - y); }

bool finite_pixel(const json& p) { return !p.is_null() && !p[0].is_null() && !p[1].is_null(); }

/// The control for the timing checks: a thread of this process paced on the same frame clock
/// for the whole run, doing about the work of one synthetic frame per tick (≈ 0.5 ms; bench-vision
/// renders ≈ 2200 stereo pairs/s), and skipping to the latest tick when it wakes a period or more
/// late — as the camera node's frame pump does. What the machine's other load does to it, it does
/// to the node: the node may skip what the control skipped (×3, plus 6, for the variance of a
/// few dozen events), and nothing more.
class PacedControl {
 public:
  explicit PacedControl(double fps) : period_ns_(static_cast<std::int64_t>(std::llround(1e9 / fps))) {
    thread_ = std::thread([this] { run(); });
  }
  ~PacedControl() { finish(); }
  PacedControl(const PacedControl&) = delete;
  PacedControl& operator=(const PacedControl&) = delete;
  void finish() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  /// Share of the control's ticks that were skipped, in [0, 1].
  double skipped_share() const {
    return ticks_ + skipped_ > 0 ? static_cast<double>(skipped_) / static_cast<double>(ticks_ + skipped_) : 0.0;
  }
  /// The node's allowance for a run of n frames.
  std::uint64_t allowed_skips(std::uint64_t n) const {
    return 6 + static_cast<std::uint64_t>(std::ceil(3 * skipped_share() * static_cast<double>(n)));
  }
  std::uint64_t skipped() const { return skipped_; }
  std::uint64_t ticks() const { return ticks_; }
  /// The latest wake-up of the control, ms after its deadline.
  double worst_late_ms() const { return static_cast<double>(worst_late_ns_) * 1e-6; }

 private:
  void run() {
    std::int64_t next = now_ns();
    while (!stop_) {
      next += period_ns_;
      for (std::int64_t t = now_ns(); t < next; t = now_ns())
        std::this_thread::sleep_for(std::chrono::nanoseconds(next - t));
      const std::int64_t late = now_ns() - next;
      worst_late_ns_ = std::max(worst_late_ns_, late);
      if (late >= period_ns_) {
        const std::int64_t missed = late / period_ns_;
        skipped_ += static_cast<std::uint64_t>(missed);
        next += missed * period_ns_;
      }
      ++ticks_;
      for (const std::int64_t until = now_ns() + 500'000; now_ns() < until;) {
      }
    }
  }
  std::int64_t period_ns_;
  std::atomic<bool> stop_{false};
  std::uint64_t ticks_ = 0, skipped_ = 0;  // read after finish()
  std::int64_t worst_late_ns_ = 0;
  std::thread thread_;
};

}  // namespace

TEST_CASE(
    "synthetic stereo pipeline: frames, ground truth and blobs agree on one epoch; the right camera lags 0.3 frame") {
  test::TempDir tmp;
  const std::string scene = test::source("tests/vision/graphs/pipeline-scene.yaml");
  PacedControl control(30);
  const json r = run_graph(test::source("tests/vision/graphs/sim-pipeline.yaml"),
                           {"cam_left.scene=" + scene, "cam_right.scene=" + scene}, tmp);
  const auto g0 = r["graph_start_ns"].get<std::int64_t>();
  REQUIRE(g0 > 0);
  control.finish();
  const double period_ns = 1e9 / 30;
  double sq = 0;
  int n_led = 0, n_interf = 0, interf_found = 0;
  for (const std::string side : {"", "_b"}) {
    const auto& frames = r["frames" + side];
    const auto& truth = r["truth" + side];
    const auto& blobs = r["blobs" + side];
    REQUIRE(frames.size() == 30);
    REQUIRE(truth.size() == 30);
    REQUIRE(blobs.size() == 30);
    const double offset = side.empty() ? 0.0 : 0.3;
    std::uint64_t skipped = 0, expected_index = 0;
    for (std::size_t k = 0; k < 30; ++k) {
      const auto& f = frames[k];
      const auto& t = truth[k];
      const auto& b = blobs[k];
      // A node woken a frame late skips to the latest complete frame and says how many it skipped.
      const auto idx = f["frame_index"].get<std::uint64_t>();
      CHECK(idx == expected_index + f["dropped_before"].get<std::uint64_t>());
      skipped += idx - expected_index;
      expected_index = idx + 1;
      CHECK(t["frame_index"] == idx);
      CHECK(f["width"] == 640);
      CHECK(f["height"] == 480);
      CHECK(f["aligned16"] == true);
      const auto start = f["exposure_start_ns"].get<std::int64_t>();
      // Frame clock on the common epoch, with the right camera's exposure offset.
      CHECK(std::abs(static_cast<double>(start - g0) - (static_cast<double>(idx) + offset) * period_ns) < 2.0);
      CHECK(f["env"]["source_ns"] == start);
      CHECK(t["exposure_start_ns"] == start);
      CHECK(t["env"]["source_ns"] == start);
      CHECK(b["env"]["source_ns"] == start);
      CHECK(b["exposure_start_ns"] == start);
      CHECK(b["frame_index"] == idx);
      // The motion clock starts at the graph start (time scale 1).
      CHECK(t["motion_time_s"].get<double>() ==
            doctest::Approx(static_cast<double>(t["time_ns"].get<std::int64_t>() - g0) * 1e-9).epsilon(1e-9));
      // Published after the exposure ended, never before.
      CHECK(f["env"]["publish_ns"].get<std::int64_t>() >= start + 4'000'000);
      const auto& px = side.empty() ? t["pixels_left"] : t["pixels_right"];
      std::vector<std::array<double, 2>> emitters;
      for (const auto& p : px)
        if (finite_pixel(p)) emitters.push_back({p[0].get<double>(), p[1].get<double>()});
      for (const auto& p : t["interference"]) emitters.push_back({p[0].get<double>(), p[1].get<double>()});
      auto isolated = [&](double x, double y, double d) {
        int close = 0;
        for (const auto& e : emitters) close += std::hypot(e[0] - x, e[1] - y) < d;
        return close == 1;  // itself only
      };
      auto nearest = [&](double x, double y) {
        double best = 1e9;
        for (const auto& bl : b["blobs"]) best = std::min(best, dist(bl, x, y));
        return best;
      };
      auto inside = [](double x, double y) { return x > 6 && y > 6 && x < 633 && y < 473; };
      for (const auto& p : px) {
        if (!finite_pixel(p)) continue;
        const double x = p[0], y = p[1];
        if (!inside(x, y) || !isolated(x, y, 8)) continue;
        const double e = nearest(x, y);
        CHECK(e < 0.25);
        sq += e * e;
        ++n_led;
      }
      for (const auto& p : t["interference"]) {
        const double x = p[0], y = p[1];
        if (!inside(x, y) || !isolated(x, y, 3)) continue;
        ++n_interf;
        interf_found += nearest(x, y) < 0.5;
      }
    }
    std::printf("30 Hz %s camera: %llu frame(s) skipped; paced control skipped %llu of %llu\n",
                side.empty() ? "left" : "right", static_cast<unsigned long long>(skipped),
                static_cast<unsigned long long>(control.skipped()),
                static_cast<unsigned long long>(control.skipped() + control.ticks()));
    CHECK(skipped <= control.allowed_skips(30 + skipped));
  }
  const double rms = std::sqrt(sq / std::max(1, n_led));
  std::printf("sim pipeline: %d isolated LED centroids, RMS %.4f px; %d/%d interference spots found as blobs\n", n_led,
              rms, interf_found, n_interf);
  CHECK(n_led > 150);
  CHECK(rms <= 0.05);
  CHECK(n_interf > 30);
  CHECK(interf_found == n_interf);
  // Both cameras rendered the same pen: frame k of the right camera is 0.3 frame later in motion
  // time (compared on a frame index both cameras published).
  bool compared = false;
  for (const auto& tl : r["truth"])
    for (const auto& tr : r["truth_b"])
      if (!compared && tl["frame_index"] == tr["frame_index"]) {
        CHECK(tr["motion_time_s"].get<double>() - tl["motion_time_s"].get<double>() ==
              doctest::Approx(0.3 / 30).epsilon(1e-6));
        compared = true;
      }
  CHECK(compared);
}

TEST_CASE("the synthetic rig also runs at 120 Hz (latency benchmarks)") {
  test::TempDir tmp;
  PacedControl control(120);
  const json r = run_graph(test::source("tests/vision/graphs/sim-pipeline.yaml"),
                           {"cam_left.fps=120", "cam_right.fps=120", "cam_left.frames=60", "cam_right.frames=60"}, tmp);
  control.finish();
  const auto g0 = r["graph_start_ns"].get<std::int64_t>();
  for (const std::string side : {"", "_b"}) {
    const auto& frames = r["frames" + side];
    const auto& blobs = r["blobs" + side];
    REQUIRE(frames.size() == 60);
    REQUIRE(blobs.size() == 60);
    const double offset = side.empty() ? 0.0 : 0.3;
    std::uint64_t skipped = 0;
    double worst_latency_ms = 0;
    for (std::size_t k = 0; k < 60; ++k) {
      const auto& f = frames[k];
      const auto idx = f["frame_index"].get<std::uint64_t>();
      skipped += f["dropped_before"].get<std::uint64_t>();
      CHECK(std::abs(static_cast<double>(f["exposure_start_ns"].get<std::int64_t>() - g0) -
                     (static_cast<double>(idx) + offset) * 1e9 / 120) < 2.0);
      CHECK(blobs[k]["frame_index"] == idx);
      CHECK(blobs[k]["blobs"].size() >= 2);
      // Frame complete → blob list received.
      const double lat = static_cast<double>(blobs[k]["env"]["receive_ns"].get<std::int64_t>() -
                                             f["exposure_start_ns"].get<std::int64_t>()) *
                             1e-6 -
                         4.0;
      worst_latency_ms = std::max(worst_latency_ms, lat);
    }
    std::printf(
        "120 Hz %s camera: %llu frame(s) skipped of %llu, worst exposure-end → blob list %.1f ms; paced control "
        "skipped %llu of %llu\n",
        side.empty() ? "left" : "right", static_cast<unsigned long long>(skipped),
        static_cast<unsigned long long>(60 + skipped), worst_latency_ms,
        static_cast<unsigned long long>(control.skipped()),
        static_cast<unsigned long long>(control.skipped() + control.ticks()));
    // Keeping up is a performance property: a loaded machine (or the sanitizer build, 2–5×
    // slower) makes the renderer skip frames — it must say so, which is checked exactly below.
#ifdef FIRES_SANITIZE
    // Here the renderer itself runs several times slower than in Release: only the accounting
    // (below) is the claim.
    MESSAGE("sanitizer build: keeping up at 120 Hz not asserted, " << skipped << " skips reported");
#else
    CHECK(skipped <= control.allowed_skips(60 + skipped));
#endif
    CHECK(frames.back()["frame_index"].get<std::uint64_t>() == 59 + skipped);
  }
}

TEST_CASE("files source: an image sequence is replayed at its rate, and at its own timing from a timestamps file") {
  test::TempDir tmp;
  const int n = 10;
  for (int k = 0; k < n; ++k) {
    cv::Mat img(48, 64, CV_8UC1, cv::Scalar(10 + 20 * k));
    img.at<std::uint8_t>(0, 0) = static_cast<std::uint8_t>(k);
    char name[32];
    std::snprintf(name, sizeof name, "/f_%03d.png", k);
    REQUIRE(cv::imwrite(tmp.path() + name, img));
  }
  const std::string pattern = tmp.path() + "/f_*.png";
  SUBCASE("at a given fps") {
    PacedControl control(20);
    const json r =
        run_graph(test::source("tests/vision/graphs/files.yaml"), {"cam.files=[" + pattern + "]", "cam.fps=20"}, tmp);
    control.finish();
    // Paced in real time: published within 15 ms of the schedule, plus twice what the machine's
    // load made a paced thread of this process wake late in the same run.
    const double tolerance_ms = 15.0 + 2 * control.worst_late_ms();
    CAPTURE(control.worst_late_ms());
    const auto& f = r["frames"];
    REQUIRE(f.size() == n);
    const auto g0 = r["graph_start_ns"].get<std::int64_t>();
    const auto p0 = f[0]["env"]["publish_ns"].get<std::int64_t>();
    for (int k = 0; k < n; ++k) {
      CHECK(f[k]["frame_index"] == k);
      CHECK(f[k]["width"] == 64);
      CHECK(f[k]["height"] == 48);
      CHECK(f[k]["head"][0] == k);  // the k-th file, in order
      CHECK(f[k]["head"][1] == 10 + 20 * k);
      CHECK(f[k]["env"]["source_ns"].get<std::int64_t>() - g0 == 50'000'000LL * k);  // exact schedule
      const double lag_ms = static_cast<double>(f[k]["env"]["publish_ns"].get<std::int64_t>() - p0) * 1e-6 - 50.0 * k;
      CHECK(std::abs(lag_ms) < tolerance_ms);
    }
  }
  SUBCASE("at its own timing") {
    const double times[n] = {100.0, 100.03, 100.1, 100.25, 100.26, 100.4, 100.5, 100.52, 100.7, 100.75};
    std::string ts = "# seconds\n";
    for (double t : times) ts += std::to_string(t) + "\n";
    test::write_file(tmp / "times.txt", ts);
    const json r = run_graph(test::source("tests/vision/graphs/files.yaml"),
                             {"cam.files=[" + pattern + "]", "cam.fps=0", "cam.timestamps=" + tmp / "times.txt"}, tmp);
    const auto& f = r["frames"];
    REQUIRE(f.size() == n);
    const auto g0 = r["graph_start_ns"].get<std::int64_t>();
    for (int k = 0; k < n; ++k) {
      CHECK(f[k]["head"][0] == k);
      CHECK(std::abs(static_cast<double>(f[k]["env"]["source_ns"].get<std::int64_t>() - g0) -
                     (times[k] - times[0]) * 1e9) < 1e3);
    }
  }
  SUBCASE("bad inputs are one clear sentence and exit 2") {
    auto r = run_capture(
        {test::bin("fires-camera-capture"), "--graph", test::source("tests/vision/graphs/files.yaml"), "--id", "cam"},
        20);
    CHECK(r.exit_code() == 2);
    CHECK(r.err.find("no file matches '/nonexistent/*.png'") != std::string::npos);
    r = run_capture({test::bin("fires-camera-capture"), "--graph", test::source("tests/vision/graphs/files.yaml"),
                     "--id", "cam", "--set", "files=[" + pattern + "]", "--set", "fps=0"},
                    20);
    CHECK(r.exit_code() == 2);
    CHECK(r.err.find("needs fps > 0 or a timestamps file") != std::string::npos);
  }
}

TEST_CASE("v4l2: missing, non-device and non-V4L2 devices are clear errors (exit 2)") {
  const std::string g = test::source("tests/vision/graphs/v4l2.yaml");
  auto run = [&](const std::string& dev) {
    return run_capture({test::bin("fires-camera-capture"), "--graph", g, "--id", "cam", "--set", "device=" + dev}, 20);
  };
  auto r = run("/dev/video-fires-missing");
  CHECK(r.exit_code() == 2);
  CHECK(r.err.find("camera device '/dev/video-fires-missing' does not exist") != std::string::npos);
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  test::TempDir tmp;
  test::write_file(tmp / "notadevice", "x");
  r = run(tmp / "notadevice");
  CHECK(r.exit_code() == 2);
  CHECK(r.err.find("is not a character device") != std::string::npos);
  r = run("/dev/null");
  CHECK(r.exit_code() == 2);
  CHECK(r.err.find("camera device '/dev/null' is not a V4L2 device") != std::string::npos);
  r = run_capture({test::bin("fires-camera-capture"), "--graph", g, "--id", "cam", "--set", "device=/dev/null", "--set",
                   "controls=[exposure]"},
                  20);
  CHECK(r.exit_code() == 2);
  CHECK(r.err.find("control 'exposure' must be NAME=VALUE") != std::string::npos);
}

TEST_CASE("v4l2: streams through a v4l2loopback device when the machine has one") {
  // Find a loopback device (driver "v4l2 loopback").
  std::string dev;
  if (DIR* d = ::opendir("/dev")) {
    while (dirent* e = ::readdir(d)) {
      const std::string name = e->d_name;
      if (name.rfind("video", 0) != 0) continue;
      const int fd = ::open(("/dev/" + name).c_str(), O_RDWR | O_NONBLOCK);
      if (fd < 0) continue;
      v4l2_capability cap{};
      if (::ioctl(fd, VIDIOC_QUERYCAP, &cap) == 0 &&
          std::string(reinterpret_cast<char*>(cap.driver)) == "v4l2 loopback")
        dev = "/dev/" + name;
      ::close(fd);
      if (!dev.empty()) break;
    }
    ::closedir(d);
  }
  if (dev.empty()) {
    MESSAGE(
        "skipped: no v4l2loopback device (/dev/video* with driver 'v4l2 loopback'); `modprobe v4l2loopback` to run "
        "this test");
    return;
  }
  // Writer: 640×480 GREY frames at 30 Hz, pixel (0,0) = frame number.
  const int out = ::open(dev.c_str(), O_WRONLY);
  REQUIRE(out >= 0);
  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
  fmt.fmt.pix.width = 640;
  fmt.fmt.pix.height = 480;
  fmt.fmt.pix.pixelformat = V4L2_PIX_FMT_GREY;
  fmt.fmt.pix.bytesperline = 640;
  fmt.fmt.pix.sizeimage = 640 * 480;
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  REQUIRE(::ioctl(out, VIDIOC_S_FMT, &fmt) == 0);
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    std::vector<std::uint8_t> img(640 * 480, 40);
    for (std::uint8_t k = 0; !stop; ++k) {
      img[0] = k;
      (void)!::write(out, img.data(), img.size());
      std::this_thread::sleep_for(std::chrono::milliseconds(33));
    }
  });
  test::TempDir tmp;
  const json r =
      run_graph(test::source("tests/vision/graphs/v4l2.yaml"), {"cam.device=" + dev, "cam.pixel_format=GREY"}, tmp);
  stop = true;
  writer.join();
  ::close(out);
  const auto& f = r["frames"];
  REQUIRE(f.size() == 20);
  for (std::size_t k = 1; k < f.size(); ++k) {
    CHECK(f[k]["exposure_start_ns"].get<std::int64_t>() > f[k - 1]["exposure_start_ns"].get<std::int64_t>());
    CHECK(f[k]["width"] == 640);
  }
}

TEST_CASE("wiimote (real, libxwiimote): a missing Wiimote is one clear sentence, exit 2") {
  const std::string g = test::source("tests/vision/graphs/v4l2.yaml");
  auto r = run_capture({test::bin("fires-camera-capture"), "--graph", g, "--id", "cam", "--set", "source=wiimote",
                        "--set", "wiimote_device=/sys/bus/hid/devices/fires-no-such-wiimote"},
                       20);
  CHECK(r.exit_code() == 2);
  if (vision::wiimote_device_supported()) {
    CHECK(r.err.find("Wiimote '/sys/bus/hid/devices/fires-no-such-wiimote' does not exist") != std::string::npos);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    r = run_capture({test::bin("fires-camera-capture"), "--graph", g, "--id", "cam", "--set", "source=wiimote"}, 20);
    if (r.err.find("no Wiimote is connected") != std::string::npos) {
      CHECK(r.exit_code() == 2);
    } else {
      MESSAGE("a Wiimote is connected to this machine: " << r.err);
    }
  } else {
    CHECK(r.err.find("not built in") != std::string::npos);
  }
}

TEST_CASE("wiimote-sim node: ≤ 4 integer blob reports per frame at 100 Hz on the 1024×768 grid, matching the truth") {
  test::TempDir tmp;
  PacedControl control(100);
  const json r = run_graph(test::source("tests/vision/graphs/wiimote.yaml"), {}, tmp);
  control.finish();
  const auto& blobs = r["blobs"];
  const auto& truth = r["truth"];
  REQUIRE(blobs.size() == 50);
  REQUIRE(truth.size() == 50);
  const auto g0 = r["graph_start_ns"].get<std::int64_t>();
  int reports = 0;
  std::uint64_t skipped = 0;
  for (std::size_t k = 0; k < blobs.size(); ++k) {
    const auto& b = blobs[k];
    const auto idx = b["frame_index"].get<std::uint64_t>();
    // A node woken late skips to the latest complete frame; the report keeps that frame's index.
    if (k > 0) {
      const auto prev = blobs[k - 1]["frame_index"].get<std::uint64_t>();
      REQUIRE(idx > prev);
      skipped += idx - prev - 1;
    } else {
      skipped += idx;
    }
    CHECK(truth[k]["frame_index"] == idx);
    CHECK(b["width"] == 1024);
    CHECK(b["height"] == 768);
    // The 100 Hz frame clock on the common epoch, exactly.
    CHECK(b["env"]["source_ns"].get<std::int64_t>() - g0 == static_cast<std::int64_t>(idx) * 10'000'000);
    CHECK(b["blobs"].size() <= 4);
    int visible = 0;
    for (const auto& p : truth[k]["pixels_left"]) visible += finite_pixel(p);
    CHECK(b["blobs"].size() == static_cast<std::size_t>(visible));
    for (const auto& bl : b["blobs"]) {
      const double x = bl[0], y = bl[1];
      CHECK(x == std::floor(x));
      CHECK(y == std::floor(y));
      double best = 1e9;
      for (const auto& p : truth[k]["pixels_left"])
        if (finite_pixel(p)) best = std::min(best, dist(p, x, y));
      CHECK(best < 8.0);
      ++reports;
    }
  }
  CHECK(reports >= 100);  // the circle motion keeps 3 LEDs in the 45° view
  std::printf("wiimote-sim: %llu of %llu frames skipped; paced control skipped %llu of %llu\n",
              static_cast<unsigned long long>(skipped), static_cast<unsigned long long>(50 + skipped),
              static_cast<unsigned long long>(control.skipped()),
              static_cast<unsigned long long>(control.skipped() + control.ticks()));
  CHECK(skipped <= control.allowed_skips(50 + skipped));
}

TEST_CASE("shipped graphs: config/sim-cameras.yaml, minoru.yaml and wiimote-sim.yaml validate; sim-cameras runs") {
  for (const char* g : {"config/sim-cameras.yaml", "config/minoru.yaml", "config/wiimote-sim.yaml"}) {
    const auto r = run_capture({test::bin("fires"), "validate", test::source(g)}, 30);
    CAPTURE(g);
    CAPTURE(r.err);
    CHECK(r.exit_code() == 0);
  }
  test::TempDir tmp;
  const auto ns = test::unique_namespace("simcam");
  const std::string link = tmp / "pen.tty";
  test::Running launch({test::bin("fires"), "launch", test::source("config/sim-cameras.yaml"), "--namespace", ns,
                        "--set", "pensim.link=" + link, "--set", "driver.device=" + link});
  REQUIRE(launch.wait_for_output("graph ready", 30));
  auto r = run_capture({test::bin("fires"), "tap", "blob_left/blobs", "--once", "--namespace", ns}, 20);
  CAPTURE(r.err);
  REQUIRE(r.exit_code() == 0);
  const auto blobs = json::parse(r.out)["data"];
  CHECK(blobs["width"] == 640);
  CHECK(blobs["blobs"].size() >= 2);
  // The camera's ground truth and the pen simulator's describe the same motion.
  r = run_capture({test::bin("fires"), "tap", "cam_left/truth", "--once", "--namespace", ns}, 20);
  REQUIRE(r.exit_code() == 0);
  const auto cam_truth = json::parse(r.out)["data"];
  r = run_capture({test::bin("fires"), "tap", "pensim/truth", "--once", "--namespace", ns}, 20);
  REQUIRE(r.exit_code() == 0);
  const auto pen_truth = json::parse(r.out)["data"];
  const auto epoch =
      cam_truth["time_ns"].get<std::int64_t>() - std::llround(cam_truth["motion_time_s"].get<double>() * 1e9);
  const auto motion = motion::PenMotion::from_spec("figure-eight");
  const auto s = motion.at(static_cast<double>(pen_truth["time_ns"].get<std::int64_t>() - epoch) * 1e-9);
  const Eigen::Vector3d pen_tip(pen_truth["tip"]["x"], pen_truth["tip"]["y"], pen_truth["tip"]["z"]);
  const double mm = (pen_tip - s.tip).norm() * 1000;
  std::printf("sim-cameras: pen simulator vs camera motion at the same instant: %.3f mm apart\n", mm);
  CHECK(mm < 5.0);
  launch.signal(SIGINT);
  CHECK(launch.wait_exit(10) == 0);
}
