// The camera capture stage: Params{} are the node's defaults, the simulation is loaded and checked
// from them, the frame schedule emits the newest complete frame and counts skipped ones, the V4L2
// options parse the controls, and the frame / ground-truth / blob-list messages carry what they say.
#include <doctest/doctest.h>

#include <string>
#include <vector>

#include <map>
#include <optional>

#include "fires/camera_capture/camera_capture.hpp"
#include "fires/camera_capture/capture.hpp"
#include "fires/camera_capture/messages.hpp"

using namespace fires;
using namespace fires::camera_capture;

TEST_CASE("camera capture stage: params, simulation, schedule, options") {
  std::vector<std::string> names;
  Params defaults;
  defaults.visit([&](const char* n, auto&, const char* doc) {
    names.emplace_back(n);
    CHECK(std::string(doc).size() > 5);
  });
  CHECK(names.size() == 23);
  CHECK(names.front() == "source");
  CHECK_NOTHROW(defaults.validate());
  Params p = defaults;
  p.source = "webcam";
  CHECK_THROWS_WITH_AS(p.validate(), doctest::Contains("unknown source 'webcam'"), std::invalid_argument);

  const Simulation s = load_simulation(defaults, false);
  CHECK(s.rig.name == "minoru-sim");
  CHECK(s.camera == 0);
  CHECK_THROWS_WITH_AS(load_simulation(defaults, true), doctest::Contains("is not a wiimote rig"),
                       std::invalid_argument);
  p = defaults;
  p.rig = "wiimote-sim";
  CHECK_THROWS_WITH_AS(load_simulation(p, false), doctest::Contains("use source wiimote-sim"), std::invalid_argument);
  p = defaults;
  p.desync = 2;
  CHECK_THROWS_WITH_AS(load_simulation(p, false), doctest::Contains("desync"), std::invalid_argument);
  p = defaults;
  p.camera = "middle";
  CHECK_THROWS_WITH_AS(load_simulation(p, false), doctest::Contains("no camera 'middle'"), std::invalid_argument);
  p = defaults;
  p.seed = 7;
  p.fps = 60;
  const Simulation s7 = load_simulation(p, false);
  CHECK(s7.rig.fps == 60);
  CHECK(s7.rig.cameras[1].seed == 7001);

  // 30 fps, 4 ms exposure, from 1 s: frame k complete at 1 s + k/30 s + 4 ms.
  const vision::FrameClock clock{1'000'000'000, 30, 0.004, 0};
  FrameSchedule sched(clock, 3);
  CHECK(sched.next_due_ns() == 1'004'000'000);
  CHECK_FALSE(sched.due(1'003'000'000));  // woke early
  auto d = sched.due(1'004'000'000);
  REQUIRE(d);
  CHECK(d->first == 0);
  CHECK(d->second == 0);
  d = sched.due(1'004'000'000 + 100'000'000);  // 3 frames later: frames 1 and 2 skipped
  REQUIRE(d);
  CHECK(d->first == 3);
  CHECK(d->second == 2);
  CHECK_FALSE(sched.done());
  CHECK(sched.due(2'000'000'000));
  CHECK(sched.done());

  p = defaults;
  p.controls = {"auto_exposure=1", "gain=-3"};
  const auto o = v4l2_options(p);
  REQUIRE(o.controls.size() == 2);
  CHECK(o.controls[1] == std::pair<std::string, std::int64_t>{"gain", -3});
  CHECK(o.fps == 30);
  p.controls = {"gain=high"};
  CHECK_THROWS_WITH_AS(v4l2_options(p), doctest::Contains("the value must be an integer"), std::invalid_argument);
  p.controls = {"=3"};
  CHECK_THROWS_WITH_AS(v4l2_options(p), doctest::Contains("must be NAME=VALUE"), std::invalid_argument);
  p = defaults;
  p.buffers = 2;
  CHECK_THROWS_WITH_AS(v4l2_options(p), doctest::Contains("buffers must be in [4, 32]"), std::invalid_argument);
}

TEST_CASE("camera capture stage: frame, ground truth and blob list messages") {
  std::vector<std::uint8_t> px(6 * 4);
  for (std::size_t i = 0; i < px.size(); ++i) px[i] = static_cast<std::uint8_t>(i);
  flatbuffers::FlatBufferBuilder b;
  b.Finish(build_frame(b, "left", 7, px.data(), 5, 4, 6, 123, 0.004, 1.0, 2));  // 5 of 6 bytes per row
  const auto* f = flatbuffers::GetRoot<msgs::CameraFrame>(b.GetBufferPointer());
  CHECK(f->camera_id()->str() == "left");
  CHECK(f->frame_index() == 7);
  CHECK(f->stride() == 5);
  REQUIRE(f->data()->size() == 20);
  CHECK(f->data()->Get(5) == 6);  // second row starts at byte 6 of the source
  CHECK(f->dropped_before() == 2);

  const Simulation s = load_simulation(Params{}, false);
  const auto cam = make_camera(s, Params{}, 0);
  const auto fr = cam.frame(10);
  const msgs::GroundTruthT t = ground_truth(fr, s.rig, 0, "left");
  CHECK(t.frame_index == 10);
  CHECK(t.time_ns == fr.mid_ns);
  CHECK(t.leds.size() == 4);
  const auto want = s.rig.cameras[0].model.project(fr.state.tip);
  REQUIRE(want);
  CHECK(t.tip_left->x() == doctest::Approx(want->x()));

  const auto bl = blob_list("w", 3, 1024, 768, {{100, 200, 4}, {300, 400, 9}}, 1.5, 55);
  CHECK(bl.blobs.size() == 2);
  CHECK(bl.blobs[1].covariance().xx() == doctest::Approx(2.25));
  CHECK(bl.flags.size() == 2);
  CHECK(bl.exposure_start_ns == 55);
}

namespace {
/// A Host on a fake clock: timers run in time order, the clock jumping to each; outputs recorded.
struct FakeHost : Host {
  std::int64_t now = 5'000'000'000, epoch = 5'000'000'000;
  std::multimap<std::int64_t, std::function<void()>> timers;
  std::vector<std::uint64_t> frame_index;
  std::vector<std::uint32_t> dropped;
  std::vector<msgs::BlobListT> blob_lists;
  std::vector<msgs::GroundTruthT> truths;
  std::vector<std::string> infos, diagnostics;
  std::optional<int> stopped;

  std::int64_t now_ns() override { return now; }
  std::int64_t epoch_ns() override { return epoch; }
  void after(double s, std::function<void()> cb) override {
    timers.emplace(now + static_cast<std::int64_t>(s * 1e9), std::move(cb));
  }
  void watch(int, std::function<void()>) override { FAIL("no fd expected"); }
  void stop(int code) override { stopped = code; }
  void info(const std::string& t) override { infos.push_back(t); }
  void diagnostic(bool, const std::string& code, const std::string&, const std::string&) override {
    diagnostics.push_back(code);
  }
  void frame(const FrameView& f) override {
    CHECK(f.camera == "left");
    CHECK(f.data != nullptr);
    frame_index.push_back(f.index);
    dropped.push_back(f.dropped_before);
  }
  void blobs(const msgs::BlobListT& b) override { blob_lists.push_back(b); }
  void truth(const msgs::GroundTruthT& t) override { truths.push_back(t); }
  /// Runs timers until stopped; `late_ns` added to every wake-up (a node that falls behind).
  void run(std::int64_t late_ns = 0) {
    while (!stopped && !timers.empty()) {
      auto it = timers.begin();
      now = std::max(now, it->first + late_ns);
      auto cb = std::move(it->second);
      timers.erase(it);
      cb();
    }
  }
};
}  // namespace

TEST_CASE("camera capture stage: a simulated camera runs on the host's clock and stops after `frames`") {
  Params p;
  p.frames = 4;
  p.noise = false;
  FakeHost host;
  Capture capture(p, host);
  capture.start();
  host.run();
  REQUIRE(host.stopped);
  CHECK(*host.stopped == 0);
  CHECK(host.frame_index == std::vector<std::uint64_t>{0, 1, 2, 3});
  CHECK(host.dropped == std::vector<std::uint32_t>{0, 0, 0, 0});
  REQUIRE(host.truths.size() == 4);
  CHECK(host.truths[3].frame_index == 3);
  CHECK(host.truths[0].exposure_start_ns >= host.epoch);
  REQUIRE(host.infos.size() == 1);
  CHECK(host.infos[0].find("synthetic camera 'left' of rig 'minoru-sim'") == 0);

  // Woken 70 ms late at 30 fps: each wake-up emits the newest complete frame, counting the skipped.
  FakeHost late;
  Capture lagging(p, late);
  lagging.start();
  late.run(70'000'000);
  REQUIRE(late.frame_index.size() == 4);
  CHECK(late.frame_index[1] - late.frame_index[0] == late.dropped[1] + 1);
  CHECK(late.dropped[1] >= 1);

  p.source = "wiimote-sim";
  p.rig = "wiimote-sim";
  p.frames = 2;
  FakeHost wm;
  Capture wiimote(p, wm);
  wiimote.start();
  wm.run();
  CHECK(wm.frame_index.empty());
  REQUIRE(wm.blob_lists.size() == 2);
  CHECK(wm.blob_lists[0].width == 1024);
  CHECK(wm.blob_lists[1].frame_index == 1);
  CHECK(wm.truths.size() == 2);
}

TEST_CASE("camera capture stage: a source that cannot open throws std::invalid_argument naming the input") {
  Params p;
  p.source = "files";
  p.files = {"/nonexistent/fires-frames-*.png"};
  FakeHost host;
  CHECK_THROWS_AS(Capture(p, host), std::invalid_argument);
  p.source = "v4l2";
  p.device = "/nonexistent/video9";
  CHECK_THROWS_WITH_AS(Capture(p, host), doctest::Contains("/nonexistent/video9"), std::invalid_argument);
}
