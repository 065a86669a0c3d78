// The Remeshing panel under a real OpenGL context (EGL) with Dear ImGui, frame by frame as the
// window runs it: its controls (each with a tooltip) in the Model tab; a uniform remesh to twice
// the input's edge length and an adaptive one to a vertex budget, in the worker thread with
// progress, each giving a valid mesh with the asked size; Undo restores the input exactly; Cancel
// during a long run stops the remesher at its next pass boundary and leaves the mesh as it was.
#include <doctest/doctest.h>

#include <chrono>
#include <thread>

#include "app_harness.hpp"
#include "fires/geometry/mesh_io.hpp"
#include "fires/geometry/mesh_measures.hpp"
#include "fires/geometry/mesh_validation.hpp"
#include "fires/geometry/noise.hpp"
#include "fires/geometry/primitives.hpp"
#include "fires/test/support.hpp"
#include "panel_remeshing.hpp"
#include "widgets.hpp"

using namespace fires;
using namespace fires::meshviz;
using fires::test::AppHarness;
using fires::test::TempDir;

namespace {

// Frames until no job is active, recording the largest fraction strictly inside (0, 1) and the
// stages the progress bar showed.
void run_recording(AppHarness& h, double* fraction_seen, std::vector<std::string>* stages) {
  const auto t0 = std::chrono::steady_clock::now();
  do {
    const double f = h.app->jobs().fraction();
    if (f > 0 && f < 1) *fraction_seen = std::max(*fraction_seen, f);
    if (h.app->jobs().active() && (stages->empty() || stages->back() != h.app->jobs().stage()))
      stages->push_back(h.app->jobs().stage());
    h.frame();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  } while (h.app->jobs().active() &&
           std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 600);
  h.frame();
}

// Selects the Remeshing panel in the Model tab; returns it.
RemeshingPanel& open_remeshing(AppHarness& h) {
  const int index = h.panel_index("Remeshing");
  REQUIRE(index < static_cast<int>(h.app->panel_names().size()));
  h.app->set_current_panel(index);
  h.app->select_tab("Model");
  h.run_until_idle();  // the panel's Operator field
  auto* panel = dynamic_cast<RemeshingPanel*>(h.app->panel(h.app->current_panel()));
  REQUIRE(panel != nullptr);
  return *panel;
}

bool same_mesh(const geometry::TriMesh& a, const geometry::TriMesh& b) {
  if (a.n_vertices() != b.n_vertices() || a.n_faces() != b.n_faces()) return false;
  for (const auto v : a.vertices())
    if (a.point(v) != b.point(geometry::TriMesh::VertexHandle(v.idx()))) return false;
  for (const auto f : a.faces()) {
    auto ia = a.cfv_iter(f);
    auto ib = b.cfv_iter(geometry::TriMesh::FaceHandle(f.idx()));
    for (int k = 0; k < 3; ++k, ++ia, ++ib)
      if (ia->idx() != ib->idx()) return false;
  }
  return true;
}

// The geometry library's validation (manifold, no degenerate or duplicate face, finite points).
bool valid(const geometry::TriMesh& m) {
  geometry::PolygonSoup soup;
  for (const auto v : m.vertices()) soup.points.push_back(m.point(v));
  for (const auto f : m.faces()) {
    std::vector<int> face;
    for (const auto v : m.fv_range(f)) face.push_back(v.idx());
    soup.faces.push_back(face);
  }
  return geometry::validate(soup).ok();
}

}  // namespace

TEST_CASE("Remeshing panel: uniform and adaptive runs give the asked size, valid; Undo restores the input exactly") {
  AppHarness h;
  TempDir dir;
  geometry::TriMesh noisy = geometry::make_icosphere(4);  // 2562 vertices
  geometry::add_noise(noisy, {0.1, 0.1, 7});
  geometry::write_mesh(noisy, dir / "sphere.off");
  h.app->open(dir / "sphere.off");
  h.run_until_idle(nullptr, 600);
  REQUIRE(h.app->has_document());
  RemeshingPanel& panel = open_remeshing(h);
  // Its controls are drawn in the Model tab, each with a tooltip.
  h.frame();
  CHECK(ui::counters().controls > 12);
  CHECK(ui::counters().without_tooltip.empty());

  const auto input = h.app->document()->state();
  const geometry::TriMesh& in = input->mesh();
  const geometry::TriMesh loaded = in;  // a copy: what Undo must give back
  const double in_edge = geometry::edge_lengths(in).mean;

  // Uniform at twice the input's mean edge length: about a quarter of the vertices.
  panel.settings.options.method = geometry::RemeshMethod::Uniform;
  panel.settings.size = RemeshingPanel::Size::EdgeLength;
  panel.settings.edge_length = 2 * in_edge;
  REQUIRE(panel.run(*h.app));
  CHECK_FALSE(panel.run(*h.app));  // one job at a time
  double seen = 0;
  std::vector<std::string> stages;
  run_recording(h, &seen, &stages);
  const auto uniform = h.app->document()->state();
  REQUIRE(uniform != input);
  const geometry::TriMesh& out = uniform->mesh();
  const double out_edge = geometry::edge_lengths(out).mean;
  MESSAGE("uniform: " << in.n_vertices() << " -> " << out.n_vertices() << " vertices, mean edge " << in_edge << " -> "
                      << out_edge << " m; largest progress seen " << seen);
  CHECK(out_edge == doctest::Approx(2 * in_edge).epsilon(0.15));
  CHECK(static_cast<double>(out.n_vertices()) == doctest::Approx(in.n_vertices() / 4.0).epsilon(0.3));
  CHECK(valid(out));
  CHECK(uniform->statistics().genus == 0);
  CHECK(seen > 0);
  bool iteration_stage = false;
  for (const auto& s : stages) iteration_stage = iteration_stage || s.find("iteration") != std::string::npos;
  CHECK(iteration_stage);
  CHECK(h.app->log().text().find("remesh uniform: 2562 -> ") != std::string::npos);
  CHECK(h.app->log().text().find("done in") != std::string::npos);
  // The scene shows the new mesh.
  CHECK(h.app->scene().meshes().at("mesh").data->positions.size() == out.n_vertices());

  // Undo: the input again, vertex for vertex and face for face; Redo: the result.
  CHECK(h.app->undo());
  CHECK(h.app->document()->state() == input);
  CHECK(same_mesh(h.app->state()->mesh(), loaded));
  CHECK(h.app->redo());
  CHECK(h.app->document()->state() == uniform);
  CHECK(h.app->undo());

  // Adaptive to a vertex budget of 1500.
  panel.settings.options.method = geometry::RemeshMethod::Adaptive;
  panel.settings.size = RemeshingPanel::Size::Vertices;
  panel.settings.vertices = 1500;
  REQUIRE(panel.run(*h.app));
  h.run_until_idle(nullptr, 600);
  const auto adaptive = h.app->document()->state();
  REQUIRE(adaptive != input);
  MESSAGE("adaptive, 1500 asked: " << adaptive->mesh().n_vertices() << " vertices");
  CHECK(static_cast<double>(adaptive->mesh().n_vertices()) == doctest::Approx(1500).epsilon(0.3));
  CHECK(valid(adaptive->mesh()));
  CHECK(h.app->undo());
  CHECK(same_mesh(h.app->state()->mesh(), loaded));

  // AR alone (the size setting left at "vertices" does not apply): same connectivity, moved vertices.
  panel.settings.options.method = geometry::RemeshMethod::AR;
  REQUIRE(panel.run(*h.app));
  h.run_until_idle(nullptr, 600);
  const auto ar = h.app->document()->state();
  REQUIRE(ar != input);
  CHECK(ar->mesh().n_vertices() == in.n_vertices());
  CHECK(ar->mesh().n_faces() == in.n_faces());
  double moved = 0;
  for (const auto v : in.vertices()) moved = std::max(moved, (ar->mesh().point(v) - in.point(v)).norm());
  CHECK(moved > 1e-4);
  CHECK(valid(ar->mesh()));
  CHECK(h.app->undo());

  // A bad size is one sentence in the Log, no job.
  panel.settings.options.method = geometry::RemeshMethod::Adaptive;
  panel.settings.size = RemeshingPanel::Size::Error;
  panel.settings.error = -1;
  CHECK_FALSE(panel.run(*h.app));
  CHECK(h.app->log().text().find("Remeshing: the error bound must be positive.") != std::string::npos);
  CHECK_FALSE(h.app->jobs().active());
}

TEST_CASE("Remeshing panel: Cancel stops the remesher at its next pass boundary; the mesh stays as it was") {
  AppHarness h;
  TempDir dir;
  geometry::TriMesh noisy = geometry::make_icosphere(5);  // 10242 vertices
  geometry::add_noise(noisy, {0.1, 0.1, 5});
  geometry::write_mesh(noisy, dir / "big.off");
  h.app->open(dir / "big.off");
  h.run_until_idle(nullptr, 600);
  REQUIRE(h.app->has_document());
  RemeshingPanel& panel = open_remeshing(h);
  const auto input = h.app->document()->state();
  const geometry::TriMesh loaded = input->mesh();
  // A long run: uniform at half the edge length (four times the vertices), 40 iterations.
  panel.settings.options.method = geometry::RemeshMethod::Uniform;
  panel.settings.options.iterations = 40;
  panel.settings.size = RemeshingPanel::Size::EdgeLength;
  panel.settings.edge_length = 0.5 * geometry::edge_lengths(input->mesh()).mean;
  REQUIRE(panel.run(*h.app));
  // Wait for the first finished iteration (the progress stage), then press Cancel.
  const auto t0 = std::chrono::steady_clock::now();
  while (h.app->jobs().active() && h.app->jobs().stage().find("iteration") == std::string::npos &&
         std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 300) {
    h.frame();
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  REQUIRE(h.app->jobs().active());
  const std::string stage_at_cancel = h.app->jobs().stage();
  h.app->jobs().cancel();  // what the Model tab's Cancel button does
  h.run_until_idle(nullptr, 600);
  MESSAGE("cancelled at '" << stage_at_cancel << "'");
  CHECK(stage_at_cancel.find("iteration 40/40") == std::string::npos);
  const std::string log = h.app->log().text();
  CHECK(log.find("remesh uniform: cancelled at a pass boundary after iteration") != std::string::npos);
  CHECK(log.find("cancelled after") != std::string::npos);           // the App's report of the job
  CHECK(log.find("remesh uniform: 10242 ->") == std::string::npos);  // it never finished
  CHECK(h.app->document()->state() == input);
  CHECK_FALSE(h.app->document()->can_undo());
  CHECK(same_mesh(h.app->state()->mesh(), loaded));
  CHECK(valid(h.app->state()->mesh()));
  // The panel runs again after a cancel.
  panel.settings.options.iterations = 2;
  panel.settings.edge_length = 2 * geometry::edge_lengths(input->mesh()).mean;
  REQUIRE(panel.run(*h.app));
  h.run_until_idle(nullptr, 600);
  CHECK(h.app->document()->state() != input);
  CHECK(valid(h.app->state()->mesh()));
}
