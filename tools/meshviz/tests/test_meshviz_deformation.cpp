// The Deformation panel driven like a user under a real OpenGL context (EGL) with Dear ImGui:
// keys choose the tool, the mouse paints F and H on a plane and drags the handle; the surface
// shown follows (the scene's mesh), F stays bit for bit, H moves with the pointer, the pixels
// move with it, Apply makes it the current mesh and Undo restores the plane. A drag without a
// handle is a clear error in the Log.
#include <doctest/doctest.h>

#include "app_harness.hpp"
#include "fires/geometry/coordinates.hpp"
#include "fires/geometry/mesh_io.hpp"
#include "fires/geometry/primitives.hpp"
#include "fires/test/support.hpp"

using namespace fires;
using namespace fires::meshviz;
using fires::test::TempDir;

namespace {

using Harness = test::AppHarness;

bool greenish(const std::array<int, 3>& c) { return c[1] > c[0] + 40 && c[1] > c[2] + 40; }

}  // namespace

TEST_CASE("Deformation panel: paint F and H with the mouse, drag the handle, the surface follows live") {
  Harness h;
  TempDir dir;
  geometry::write_mesh(geometry::make_grid(41, 41, 2.0, 2.0), dir / "plane.obj");
  h.app->open(dir / "plane.obj");
  h.run_until_idle();
  REQUIRE(h.app->has_document());
  const auto& names = h.app->panel_names();
  const auto it = std::find(names.begin(), names.end(), "Deformation");
  REQUIRE(it != names.end());
  h.app->set_current_panel(static_cast<int>(it - names.begin()));
  h.app->select_tab("Model");
  h.frame();
  h.frame();
  const geometry::Coordinates rest = geometry::vertex_positions(h.app->state()->mesh());

  // A drag before any handle is painted: one sentence in the Log, nothing moves.
  h.press_key('4');
  const Eigen::Vector2d centre = h.pixel({1, 1, 0});
  h.stroke(centre, centre + Eigen::Vector2d(0, -60), 5);
  CHECK(h.app->log().text().find("Deformation:") != std::string::npos);
  CHECK(h.app->log().text().find("handle") != std::string::npos);
  CHECK_FALSE(h.app->has_preview());

  // F: a stroke along the edge y = 2, just inside it (brush radius 5 % of the diagonal); H: a click at the centre.
  h.press_key('2');
  h.stroke(h.pixel({0.3, 1.9, 0}), h.pixel({1.7, 1.9, 0}), 12);
  h.press_key('3');
  h.stroke(centre, centre, 1);
  REQUIRE(h.app->has_preview());
  std::vector<int> fixed, handle;
  for (std::size_t v = 0; v < h.shown().vertex_colors.size(); ++v) {
    const render::Color& c = h.shown().vertex_colors[v];
    if (c.r > 0.8f && c.g < 0.3f) fixed.push_back(static_cast<int>(v));
    if (c.g > 0.7f && c.r < 0.3f) handle.push_back(static_cast<int>(v));
  }
  MESSAGE("painted |F| = " << fixed.size() << ", |H| = " << handle.size());
  REQUIRE(fixed.size() > 40);
  REQUIRE(handle.size() > 10);
  for (const int v : fixed) CHECK(rest(v, 1) > 1.75);
  for (const int v : handle) CHECK((rest.row(v) - Eigen::RowVector3d(1, 1, 0)).norm() < 0.15 + 1e-9);
  h.frame();
  const std::array<int, 3> before = h.target.read().rgb(static_cast<int>(centre.x()), static_cast<int>(centre.y()));
  CHECK(greenish(before));

  // Drag the handle 150 px up in 10 frames: every frame shows the deformed surface.
  h.press_key('4');
  const Eigen::Vector2d target = centre + Eigen::Vector2d(0, -150);
  h.mouse = centre;
  h.frame();
  h.button = true;
  h.frame();
  float last_y = h.shown().positions[static_cast<std::size_t>(handle[0])].y();
  int moving_frames = 0;
  for (int i = 1; i <= 10; ++i) {
    h.mouse = centre + (target - centre) * (i / 10.0);
    h.frame();
    const float y = h.shown().positions[static_cast<std::size_t>(handle[0])].y();
    const float z = h.shown().positions[static_cast<std::size_t>(handle[0])].z();
    if (std::abs(y - last_y) + std::abs(z) > 1e-4f) ++moving_frames;
    last_y = y;
  }
  h.button = false;
  h.frame();
  CHECK(moving_frames == 10);
  const render::MeshData& shown = h.shown();
  // F stays where it was; H moves rigidly by one translation t; the pointer stays on the handle.
  for (const int v : fixed)
    CHECK((shown.positions[static_cast<std::size_t>(v)].cast<double>() - rest.row(v).transpose()).norm() < 1e-6);
  const Eigen::Vector3d t =
      shown.positions[static_cast<std::size_t>(handle[0])].cast<double>() - rest.row(handle[0]).transpose();
  for (const int v : handle)
    CHECK((shown.positions[static_cast<std::size_t>(v)].cast<double>() - rest.row(v).transpose() - t).norm() < 1e-5);
  MESSAGE("handle translation " << t.transpose() << " m");
  CHECK(t.norm() > 0.2);
  const Eigen::Vector2d landed = h.pixel(Eigen::Vector3d(1, 1, 0) + t);
  CHECK((landed - target).norm() < 1.0);
  // The pixels followed: green under the pointer's new position, not at the old one.
  h.frame();
  const render::Image im = h.target.read();
  CHECK(greenish(im.rgb(static_cast<int>(target.x()), static_cast<int>(target.y()))));
  CHECK_FALSE(greenish(im.rgb(static_cast<int>(centre.x()), static_cast<int>(centre.y()))));
  // Between F and H the free vertices follow part of the way.
  int between = 0;
  for (Eigen::Index v = 0; v < rest.rows(); ++v) {
    if (std::abs(rest(v, 0) - 1) > 0.06 || rest(v, 1) < 1.25 || rest(v, 1) > 1.7) continue;
    const double moved = (shown.positions[static_cast<std::size_t>(v)].cast<double>() - rest.row(v).transpose()).norm();
    CHECK(moved > 0.02 * t.norm());
    CHECK(moved < t.norm());
    ++between;
  }
  CHECK(between > 10);

  // Apply: the deformed surface becomes the current mesh; Undo restores the plane.
  REQUIRE(h.app->panel(h.app->current_panel())->run(*h.app));
  h.run_until_idle();
  const geometry::Coordinates applied = geometry::vertex_positions(h.app->state()->mesh());
  CHECK((applied.row(handle[0]) - rest.row(handle[0])).transpose().isApprox(t, 1e-5));
  CHECK((applied.row(fixed[0]) - rest.row(fixed[0])).norm() < 1e-6);
  CHECK(h.app->undo());
  h.frame();
  CHECK((geometry::vertex_positions(h.app->state()->mesh()) - rest).norm() == 0);
}
