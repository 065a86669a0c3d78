// meshviz's App frame by frame, as the window runs it, under a real OpenGL context (EGL) with
// Dear ImGui: opening good and bad files, the Smoothing and Simplification panels in the worker
// thread with progress, Cancel and undo, picking, Save As, Screenshot, tooltips on every control.
#include <doctest/doctest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <thread>

#include "app_harness.hpp"
#include "fires/geometry/mesh_io.hpp"
#include "fires/geometry/mesh_validation.hpp"
#include "fires/geometry/noise.hpp"
#include "fires/geometry/primitives.hpp"
#include "fires/test/support.hpp"
#include "widgets.hpp"

using namespace fires;
using namespace fires::meshviz;
namespace fs = std::filesystem;
using fires::test::TempDir;

namespace {

constexpr int kWidth = test::AppHarness::kWidth, kHeight = test::AppHarness::kHeight;

using Harness = test::AppHarness;

}  // namespace

TEST_CASE("bad files in the window: the validation report in the Log, no document, no crash") {
  Harness h;
  TempDir dir;
  test::write_file(dir / "nan.obj",
                   "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 0.5 1\nv 0.5 NaN 0.5\n"
                   "f 1 2 5\nf 2 3 5\nf 3 4 5\nf 4 1 5\nf 1 3 2\nf 1 4 3\nf 2 6 3\n");
  h.app->open(dir / "nan.obj");
  h.run_until_idle();
  CHECK_FALSE(h.app->has_document());
  const std::string log = h.app->log().text();
  CHECK(log.find("refused") != std::string::npos);
  CHECK(log.find("problem: 1 vertex with NaN") != std::string::npos);  // the validation report's own line
  CHECK(log.find("Euler characteristic") != std::string::npos);
  h.app->open(dir / "missing.off");
  h.run_until_idle();
  CHECK(h.app->log().text().find("missing.off") != std::string::npos);
  CHECK_FALSE(h.app->has_document());
  const std::string shared = test::shared_dir();
  if (shared.empty()) {
    MESSAGE("cube_40k-nonmanifold.obj skipped: ../shared/meshes not found");
    return;
  }
  h.app->open(shared + "/meshes/cube_40k-nonmanifold.obj");
  h.run_until_idle();
  CHECK_FALSE(h.app->has_document());
  CHECK(h.app->log().text().find("non-manifold edges") != std::string::npos);
}

TEST_CASE("File > Open and repair shows a repaired mesh and lists the changes in the Log") {
  Harness h;
  TempDir dir;
  // A tetrahedron plus a fin: three faces on the edge 1-2 (non-manifold), and an unused vertex.
  test::write_file(dir / "fin.obj",
                   "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 1 1 1\nv 5 5 5\n"
                   "f 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4 3\nf 1 2 5\n");
  h.app->open(dir / "fin.obj");
  h.run_until_idle();
  CHECK_FALSE(h.app->has_document());
  CHECK(h.app->log().text().find("non-manifold edge") != std::string::npos);
  h.app->open(dir / "fin.obj", true);
  h.run_until_idle();
  REQUIRE(h.app->has_document());
  CHECK(h.app->log().text().find("repaired:") != std::string::npos);
}

TEST_CASE("smoothing in the worker: progress, the result undone and redone; Cancel leaves the mesh alone") {
  Harness h;
  TempDir dir;
  geometry::TriMesh noisy = geometry::make_icosphere(4);  // 2562 vertices
  geometry::NoiseOptions noise;
  noise.c1 = 0.3;
  noise.c2 = 0.3;
  geometry::add_noise(noisy, noise);
  geometry::write_mesh(noisy, dir / "noisy.off");
  h.app->open(dir / "noisy.off");
  h.run_until_idle();
  REQUIRE(h.app->has_document());
  const auto original = h.app->document()->state();
  h.app->set_current_panel(h.panel_index("Smoothing"));
  h.run_until_idle();  // the Operator field of the panel
  const auto with_operator = h.app->document()->state();
  CHECK(with_operator->operator_name().find("L X") != std::string::npos);
  REQUIRE(h.app->panel(h.app->current_panel())->run(*h.app));
  CHECK_FALSE(h.app->panel(h.app->current_panel())->run(*h.app));  // one job at a time
  double seen = 0;
  h.run_until_idle(&seen);
  MESSAGE("largest progress seen while smoothing: " << seen);
  const auto smoothed = h.app->document()->state();
  REQUIRE(smoothed != with_operator);
  CHECK(h.app->log().text().find("done in") != std::string::npos);
  const auto& a = with_operator->mesh();
  const auto& b = smoothed->mesh();
  double moved = 0;
  for (auto v : a.vertices()) moved = std::max(moved, (a.point(v) - b.point(v)).norm());
  CHECK(moved > 1e-4);
  CHECK(smoothed->polygons() == with_operator->polygons());
  CHECK(h.app->undo());
  CHECK(h.app->document()->state() == with_operator);
  CHECK(h.app->redo());
  CHECK(h.app->document()->state() == smoothed);
  CHECK(h.app->undo());

  // Cancel right after the start: the job stops at its first progress report.
  REQUIRE(h.app->panel(h.app->current_panel())->run(*h.app));
  h.app->jobs().cancel();
  h.run_until_idle();
  CHECK(h.app->document()->state() == with_operator);
  CHECK(h.app->log().text().find("cancelled") != std::string::npos);
  (void)original;
}

TEST_CASE("the job runner: progress visible while the work runs, Cancel at the next report, errors reported") {
  JobRunner jobs;
  std::atomic<int> step{0};
  std::atomic<bool> go{false};
  bool installed = false;
  REQUIRE(jobs.start("work", [&](JobProgress& p) -> std::function<void()> {
    p.update(0.25, "first quarter");
    step = 1;
    while (!go) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    p.update(0.5, "half");  // throws JobCancelled: cancel() came meanwhile
    step = 2;
    return [&] { installed = true; };
  }));
  while (step < 1) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  CHECK(jobs.busy());
  CHECK(jobs.fraction() == 0.25);
  CHECK(jobs.stage() == "first quarter");
  CHECK_FALSE(jobs.poll());  // still running
  CHECK_FALSE(jobs.start("other", [](JobProgress&) { return std::function<void()>(); }));
  jobs.cancel();
  go = true;
  const auto f = jobs.wait();
  REQUIRE(f);
  CHECK(f->cancelled);
  CHECK_FALSE(f->ok);
  CHECK(step == 1);
  CHECK_FALSE(installed);
  REQUIRE(jobs.start("fails", [](JobProgress&) -> std::function<void()> { throw std::runtime_error("no luck"); }));
  const auto e = jobs.wait();
  REQUIRE(e);
  CHECK(e->error == "no luck");
  REQUIRE(jobs.start("ok", [&](JobProgress&) -> std::function<void()> { return [&] { installed = true; }; }));
  CHECK(jobs.wait()->ok);
  CHECK(installed);  // the install step ran on this (the UI) thread, in poll()
}

TEST_CASE("simplification in the worker, undone; picking fills the Selection Info; Save As and Screenshot") {
  const std::string shared = test::shared_dir();
  Harness h;
  TempDir dir;
  std::string file = dir / "sphere.off";
  geometry::write_mesh(geometry::make_icosphere(4), file);
  h.app->open(file);
  h.run_until_idle();
  REQUIRE(h.app->has_document());
  const auto before = h.app->document()->state();
  const std::size_t faces = before->statistics().faces;
  h.app->set_current_panel(h.panel_index("Simplification"));
  h.run_until_idle();
  REQUIRE(h.app->panel(h.app->current_panel())->run(*h.app));
  h.run_until_idle();
  const auto simplified = h.app->document()->state();
  CHECK(simplified->statistics().faces < 0.6 * static_cast<double>(faces));
  CHECK(simplified->statistics().faces > 0.4 * static_cast<double>(faces));
  CHECK(simplified->statistics().genus == 0);
  CHECK(h.app->undo());
  CHECK(h.app->document()->state()->statistics().faces == faces);

  // Pick the vertex at the centre of the view.
  const auto v = h.app->pick(kWidth / 2.0, kHeight / 2.0, kWidth, kHeight);
  REQUIRE(v);
  // The first pick of a state assembles its operators on a helper thread; frames go on.
  for (int i = 0; i < 2000 && h.app->selection_pending(); ++i) {
    h.frame();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  REQUIRE(h.app->selection());
  CHECK(h.app->selection()->vertex == *v);
  CHECK(h.app->selection()->mean_curvature == doctest::Approx(2).epsilon(1e-3));
  CHECK(h.app->selection()->laplacian_row.size() == h.app->selection()->vertices.size() + 1);
  CHECK_FALSE(h.app->pick(2, 2, kWidth, kHeight));  // background
  CHECK_FALSE(h.app->selection());

  // Save As (temp + rename in the geometry library) and Screenshot.
  CHECK(h.app->save_as(dir / "saved.ply"));
  CHECK(geometry::load_trimesh(dir / "saved.ply").mesh.n_faces() == faces);
  CHECK_FALSE(h.app->save_as(dir / "saved.xyz"));
  CHECK(h.app->screenshot(dir / "shot.png", 640, 400));
  const render::Image shot = render::read_png(dir / "shot.png");
  CHECK(shot.width == 640);
  const auto centre = shot.rgb(320, 200);
  CHECK(centre != std::array<int, 3>{31, 33, 38});  // the mesh, not the background
  CHECK_FALSE(h.app->screenshot(dir / "missing/shot.png", 64, 64));
}

TEST_CASE("every control drawn in every tab and panel has a tooltip; the frame draws panels over the view") {
  Harness h;
  TempDir dir;
  geometry::write_mesh(geometry::make_torus(1, 0.3, 40, 20), dir / "torus.off");
  h.app->open(dir / "torus.off");
  h.run_until_idle();
  REQUIRE(h.app->has_document());
  h.app->pick(kWidth / 2.0 + 150, kHeight / 2.0, kWidth, kHeight);
  h.app->finish_selection();
  for (const char* tab : {"Display", "Model", "Selection Info", "Log"}) {
    h.app->select_tab(tab);
    h.frame();
    h.frame();
    const auto& c = ui::counters();
    CAPTURE(tab);
    CHECK(c.controls > 3);
    CHECK(c.without_tooltip.empty());
  }
  for (int p = 0; p < static_cast<int>(h.app->panel_names().size()); ++p) {
    h.app->set_current_panel(p);
    h.app->select_tab("Model");
    h.run_until_idle();
    CAPTURE(h.app->panel_names()[p]);
    CHECK(ui::counters().without_tooltip.empty());
    CHECK(ui::counters().controls > 8);
  }
  // Every mode renders with the UI on top.
  for (render::RenderMode m : render::all_render_modes()) {
    h.app->options().mode = m;
    h.frame();
  }
  const render::Image im = h.target.read();
  CHECK(im.rgb(100, 200) != std::array<int, 3>{31, 33, 38});  // the left pane
  CHECK(h.app->panel_names().size() >= 2);
}
