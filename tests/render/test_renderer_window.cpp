// The renderer's window mode (headless: false) on a real X server: the test starts its own Xvfb
// (-displayfd picks a free display), launches tests/render/graphs/renderer-window.yaml (a scene
// source: a sphere surface, a square and a chord) and checks that
//  - the window "FIRES renderer" opens on that display (xwininfo);
//  - it shows the scene: final.png, which the node reads back from the window's framebuffer when it
//    stops, has the sphere's mean-curvature colour at its projected centre, the background far
//    from it, and red curve pixels at the square's projected corners;
//  - it closes cleanly on end-of-stream (the source ends its streams: the graph exits 0 by itself)
//    and on SIGINT (exit 0), and no process of the graph is left.
#include <doctest/doctest.h>
#include <signal.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "fires/render/camera.hpp"
#include "fires/render/image.hpp"
#include "fires/render/view_json.hpp"
#include "fires/test/process.hpp"
#include "fires/test/support.hpp"

using namespace fires;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

constexpr const char* kXvfb = "/usr/bin/Xvfb";
constexpr const char* kXwininfo = "/usr/bin/xwininfo";

// An Xvfb of the test's own; display() is ":N" once it accepts clients ("" if it failed).
struct XServer {
  test::Running server{{kXvfb, "-displayfd", "1", "-screen", "0", "1280x1024x24", "-nolisten", "tcp"}};
  std::string display;
  XServer() {
    const auto t0 = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(30)) {
      const std::string& out = server.output();  // Xvfb prints its display number on fd 1
      const auto nl = out.find('\n');
      if (nl != std::string::npos) {
        const std::string line = out.substr(0, nl);
        if (!line.empty() && line.find_first_not_of("0123456789") == std::string::npos) display = ":" + line;
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  ~XServer() {
    server.signal(SIGTERM);
    server.wait_exit(10);
  }
};

bool window_open(const std::string& display) {
  test::Running q({kXwininfo, "-root", "-tree", "-display", display});
  if (q.wait_exit(10) != 0) return false;
  return q.output().find("\"FIRES renderer\"") != std::string::npos;
}

bool wait_window(const std::string& display, double timeout_s) {
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < timeout_s) {
    if (window_open(display)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  return false;
}

// The window's final frame shows the scene: checks on final.png and final.json in `out`.
void check_final_frame(const std::string& out) {
  REQUIRE(fs::exists(fs::path(out) / "final.png"));
  const json shot = json::parse(std::ifstream(fs::path(out) / "final.json"));
  CAPTURE(shot.dump());
  CHECK(shot["window"] == true);
  CHECK(shot["surface_revision"] == 1);
  const render::Image im = render::read_png((fs::path(out) / "final.png").string());
  CHECK(im.width == shot["width"].get<int>());
  CHECK(im.height == shot["height"].get<int>());
  const render::ViewParams v = render::view_params_from_json(shot);
  const auto at = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d px = v.project(p);
    return im.rgb(static_cast<int>(px.x()), static_cast<int>(px.y()));
  };
  const auto background = im.rgb(im.width - 3, im.height - 3);  // bottom-right: nothing is drawn there
  const auto centre = at({0, 0, 0.8 - 0.1});                    // the sphere's point nearest the camera
  CAPTURE(background[0]);
  CAPTURE(centre[0]);
  CAPTURE(centre[1]);
  CAPTURE(centre[2]);
  int diff = 0;
  for (int c = 0; c < 3; ++c) diff += std::abs(int(centre[c]) - int(background[c]));
  CHECK(diff > 60);  // the surface is there
  // One colour over the sphere (mean curvature of a sphere is constant): points of its disc agree.
  for (const auto& p : {Eigen::Vector3d(0.03, 0.02, 0.8 - 0.09), Eigen::Vector3d(-0.04, -0.03, 0.8 - 0.085)}) {
    const auto c = at(p);
    int d = 0;
    for (int k = 0; k < 3; ++k) d += std::abs(int(c[k]) - int(centre[k]));
    CHECK(d < 90);  // the same hue, lit a little differently
  }
  // The square's corners, drawn on top in red.
  int red = 0;
  for (const auto& p : {Eigen::Vector3d(-0.1, -0.1, 0.8), Eigen::Vector3d(0.1, -0.1, 0.8),
                        Eigen::Vector3d(0.1, 0.1, 0.8), Eigen::Vector3d(-0.1, 0.1, 0.8)}) {
    const Eigen::Vector3d px = v.project(p);
    bool hit = false;
    for (int dy = -2; dy <= 2 && !hit; ++dy)
      for (int dx = -2; dx <= 2 && !hit; ++dx) {
        const auto c = im.rgb(static_cast<int>(px.x()) + dx, static_cast<int>(px.y()) + dy);
        hit = c[0] > 150 && c[1] < 100 && c[2] < 100;
      }
    red += hit;
  }
  CHECK(red >= 3);  // one corner may sit under the status lines
}

void check_no_leftovers(const std::string& output) {
  const auto pids = test::launcher_pids(output);
  CHECK(pids.count("renderer") == 1);
  CHECK(output.find("did not stop within") == std::string::npos);  // it stopped by itself, not killed
  for (const auto& [node, list] : pids)
    for (const pid_t pid : list) {
      CAPTURE(node);
      CHECK(!test::pid_alive(pid));
    }
}

}  // namespace

TEST_CASE("renderer window on Xvfb: opens, shows the scene, closes on end-of-stream and on SIGINT") {
  if (!fs::exists(kXvfb) || !fs::exists(kXwininfo)) {
    MESSAGE("Xvfb or xwininfo (x11-utils) not installed (tools/setup.sh installs both): window test skipped");
    return;
  }
  XServer x;
  REQUIRE_MESSAGE(!x.display.empty(), "Xvfb did not report a display: " << x.server.output());
  const std::map<std::string, std::string> env{{"DISPLAY", x.display}};

  SUBCASE("end of stream: the source ends after 8 s, the graph exits 0 by itself") {
    test::TempDir tmp;
    const std::string out = tmp / "renderer";
    test::Running launch(
        {test::bin("fires"), "launch", test::source("tests/render/graphs/renderer-window.yaml"), "--namespace",
         test::unique_namespace("rwin"), "--set", "source.linger_s=8", "--set", "renderer.out_dir=" + out},
        env);
    CHECK(wait_window(x.display, 30));
    const int code = launch.wait_exit(60);
    CAPTURE(launch.output());
    CHECK(code == 0);
    CHECK(!window_open(x.display));
    check_final_frame(out);
    check_no_leftovers(launch.output());
  }
  SUBCASE("SIGINT: the window closes, exit 0") {
    test::TempDir tmp;
    const std::string out = tmp / "renderer";
    test::Running launch({test::bin("fires"), "launch", test::source("tests/render/graphs/renderer-window.yaml"),
                          "--namespace", test::unique_namespace("rwin"), "--set", "renderer.out_dir=" + out},
                         env);
    REQUIRE(wait_window(x.display, 30));
    std::this_thread::sleep_for(std::chrono::seconds(1));  // a few frames with the scene
    CHECK(launch.running());
    launch.signal(SIGINT);
    const int code = launch.wait_exit(30);
    CAPTURE(launch.output());
    CHECK(code == 0);
    CHECK(!window_open(x.display));
    check_final_frame(out);
    check_no_leftovers(launch.output());
  }
}
