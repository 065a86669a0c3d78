// meshviz's window on a real X server: the test starts its own Xvfb (-displayfd picks a free
// display, so parallel tests never collide), runs `meshviz FILE`, and closes it with SIGTERM
// (handled like File > Quit). Without a display the window is one sentence and exit 1.
#include <doctest/doctest.h>

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "fires/geometry/mesh_io.hpp"
#include "fires/geometry/primitives.hpp"
#include "fires/test/process.hpp"

using fires::test::Running;
using fires::test::TempDir;

TEST_CASE("meshviz opens its window on Xvfb, draws, and closes cleanly on SIGTERM") {
  const char* xvfb = "/usr/bin/Xvfb";
  if (!std::filesystem::exists(xvfb)) {
    MESSAGE("Xvfb not installed (tools/setup.sh installs it): window test skipped");
    return;
  }
  TempDir dir;
  fires::geometry::write_mesh(fires::geometry::make_torus(1, 0.3, 32, 16), dir / "torus.off");
  Running server({xvfb, "-displayfd", "1", "-screen", "0", "1280x1024x24", "-nolisten", "tcp"});
  // Xvfb prints the display number it chose on fd 1 once it accepts clients.
  const auto t0 = std::chrono::steady_clock::now();
  std::string number;
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(30)) {
    const std::string& out = server.output();
    const auto nl = out.find('\n');
    if (nl != std::string::npos && nl > 0 && std::isdigit(static_cast<unsigned char>(out[nl - 1]))) {
      auto start = out.find_last_not_of("0123456789", nl - 1);
      number =
          out.substr(start == std::string::npos ? 0 : start + 1, nl - (start == std::string::npos ? 0 : start + 1));
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  REQUIRE_MESSAGE(!number.empty(), "Xvfb did not report a display: " << server.output());
  Running viewer({fires::test::bin("meshviz"), dir / "torus.off", "--mode", "mean"}, {{"DISPLAY", ":" + number}});
  REQUIRE_MESSAGE(viewer.wait_for_output("window open", 60), viewer.output());
  std::this_thread::sleep_for(std::chrono::seconds(2));  // load the mesh and draw frames
  CHECK(viewer.running());
  viewer.signal(SIGTERM);
  CHECK(viewer.wait_exit(20) == 0);
  CHECK(viewer.output().find("internal error") == std::string::npos);
  server.signal(SIGTERM);
  server.wait_exit(10);
}

TEST_CASE("without a display the window is one sentence and exit 1, pointing at the headless options") {
  TempDir dir;
  fires::geometry::write_mesh(fires::geometry::make_icosphere(1), dir / "s.off");
  Running viewer({fires::test::bin("meshviz"), dir / "s.off"}, {{"DISPLAY", ""}, {"WAYLAND_DISPLAY", ""}});
  CHECK(viewer.wait_exit(30) == 1);
  const std::string out = viewer.output();
  CHECK(std::count(out.begin(), out.end(), '\n') == 1);
  CHECK(out.find("--snapshot") != std::string::npos);
}
