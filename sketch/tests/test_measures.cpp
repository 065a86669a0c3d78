// Session measures: summaries, distances to the analytic truth (exact on the truth itself, the
// offset on an offset copy), topology of quad surfaces (disk, torus), the charger's true curves
// building a complete network whose reconstruction lies on the object, the bottle's true curves
// replayed through skin, hole and glue into a genus-1 network, and the release → surface →
// snapshot matching.
#include <doctest/doctest.h>

#include <cmath>

#include "fires/geometry/reconstruction/reconstruct.hpp"
#include "fires/sketch/measures.hpp"
#include "fires/test/support.hpp"

using namespace fires;
using Eigen::Vector3d;

namespace {

constexpr double kPi = 3.141592653589793;

geometry::ControlMesh control_mesh_of(const motion::TruthMesh& m, const Vector3d& shift_along_normal = {0, 0, 0},
                                      const motion::TruthShape* shape = nullptr) {
  geometry::ControlMesh c;
  for (const auto& p : m.vertices) {
    Vector3d q = p;
    if (shape) q += shift_along_normal.x() * shape->normal(p);
    c.points.push_back({q.x(), q.y(), q.z()});
  }
  for (const auto& t : m.triangles) c.add_face({t[0], t[1], t[2]});
  return c;
}

/// An n × m quad grid on a torus (R, r): closed, genus 1.
geometry::ControlMesh torus(int n, int m) {
  geometry::ControlMesh c;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const double u = 2 * kPi * i / n, v = 2 * kPi * j / m;
      c.points.push_back(
          {(1 + 0.3 * std::cos(v)) * std::cos(u), (1 + 0.3 * std::cos(v)) * std::sin(u), 0.3 * std::sin(v)});
    }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j)
      c.add_face({i * m + j, ((i + 1) % n) * m + j, ((i + 1) % n) * m + (j + 1) % m, i * m + (j + 1) % m});
  return c;
}

}  // namespace

TEST_CASE("summaries: mean, nearest-rank p95 and p50, max") {
  std::vector<double> v;
  for (int i = 1; i <= 100; ++i) v.push_back(i);
  const auto d = sketch::summarize(v);
  CHECK(d.mean == doctest::Approx(50.5));
  CHECK(d.p95 == 95);
  CHECK(d.max == 100);
  CHECK(d.samples == 100);
  const auto p = sketch::percentiles({3, 1, 2});
  CHECK(p.p50 == 2);
  CHECK(p.p95 == 3);
  CHECK(p.max == 3);
  CHECK(sketch::summarize({}).samples == 0);
}

TEST_CASE("accuracy: the truth against itself is ~0, an offset copy is the offset") {
  const auto box = motion::make_rounded_box({0, 0.06, 0.6}, {0.06, 0.015, 0.03}, 0.015, {0, -1, 0});
  const auto self = sketch::measure_accuracy(control_mesh_of(box->enclosed_mesh(0.003)), *box);
  CHECK(self.surface_to_truth.max < 1e-4);
  CHECK(self.truth_to_surface.mean < 5e-5);
  CHECK(self.truth_to_surface.max < 2e-4);  // the 3 mm triangulation's chords
  const auto off = sketch::measure_accuracy(control_mesh_of(box->enclosed_mesh(0.003), {0.001, 0, 0}, box.get()), *box);
  CHECK(off.surface_to_truth.mean == doctest::Approx(0.001).epsilon(0.05));
  CHECK(off.truth_to_surface.p95 == doctest::Approx(0.001).epsilon(0.1));
  CHECK_THROWS_AS(sketch::measure_accuracy(geometry::ControlMesh{}, *box), std::invalid_argument);
}

TEST_CASE("topology: a half box is a disk (genus 0, one border), a torus has genus 1") {
  const auto box = motion::make_rounded_box({0, 0, 0}, {0.06, 0.015, 0.03}, 0.015, {0, -1, 0});
  const auto half = sketch::surface_topology(control_mesh_of(box->enclosed_mesh(0.004)));
  CHECK(half.components == 1);
  CHECK(half.boundary_loops == 1);
  CHECK(half.genus == 0);
  const auto t = sketch::surface_topology(torus(12, 8));
  CHECK(t.vertices == 96);
  CHECK(t.faces == 96);
  CHECK(t.edges == 192);
  CHECK(t.boundary_loops == 0);
  CHECK(t.euler_characteristic == 0);
  CHECK(t.genus == 1);
}

TEST_CASE("charger: the true curves build the whole network; its V2 surface lies on the rounded box") {
  const auto s = motion::Session::load(test::source("config/sessions/charger.yaml"));
  const auto c = motion::compile_session(s);
  const auto net = sketch::network_from_true_curves(s, c);
  for (const auto& r : net.rejected) MESSAGE(r);
  CHECK(net.rejected.empty());
  const auto st = net.network.stats();
  CHECK(st.faces == 16);          // a 4 × 4 grid: boundary + 3 curves each way
  CHECK(st.boundary_loops == 1);  // the half's border
  std::size_t sharp = 0;
  for (const auto& [id, info] : net.network.curves()) sharp += info.sharpness > 0.5f;
  CHECK(sharp == 2);
  const auto rec = geometry::reconstruct(net.network);
  const auto topo = sketch::surface_topology(rec.surface);
  CHECK(topo.genus == 0);
  CHECK(topo.boundary_loops == 1);
  const auto acc = sketch::measure_accuracy(rec.surface, *s.truth);
  MESSAGE("true curves: surface->truth mean "
          << acc.surface_to_truth.mean * 1e3 << " p95 " << acc.surface_to_truth.p95 * 1e3 << " max "
          << acc.surface_to_truth.max * 1e3 << " mm; truth->surface mean " << acc.truth_to_surface.mean * 1e3 << " mm");
  // The issue asks ≤ 0.5 mm; this network gives 0.49 mm (p95 1.3 mm).
  CHECK(acc.surface_to_truth.mean < 0.0005);
  CHECK(acc.surface_to_truth.p95 < 0.0015);
  CHECK(acc.truth_to_surface.mean < 0.001);
}

TEST_CASE("bottle: the true curves skin the bottle, cut two holes and glue a handle; its V2 surface has genus 1") {
  const auto s = motion::Session::load(test::source("config/sessions/bottle.yaml"));
  const auto c = motion::compile_session(s);
  const auto net = sketch::network_from_true_curves(s, c);
  for (const auto& r : net.rejected) MESSAGE(r);
  CHECK(net.rejected.empty());
  // Skin: 7 profiles, 2 spines → 12 faces (6 bands of 2 halves); each hole turns a 4-sided face into
  // 4 (V + 4, E + 8, F + 3); the glue adds 2 faces between the hole borders (V + 4, E + 6).
  const auto st = net.network.stats();
  CHECK(st.vertices == 14 + 8 + 4 - 4);  // the glue's four ends split the hole borders at existing vertices
  CHECK(st.faces == 12 + 2 * 3 + 2);
  CHECK(st.boundary_loops == 2);  // the first and the last profile
  CHECK(st.components == 1);
  CHECK(st.consistently_oriented);
  CHECK(st.euler_characteristic == -2);
  const auto rec = geometry::reconstruct(net.network);
  const auto topo = sketch::surface_topology(rec.surface);
  CHECK(topo.genus == 1);
  CHECK(topo.boundary_loops == 2);
  CHECK(topo.components == 1);
  const auto acc = sketch::measure_accuracy(rec.surface, *s.truth);
  MESSAGE("true curves: surface->truth mean "
          << acc.surface_to_truth.mean * 1e3 << " p95 " << acc.surface_to_truth.p95 * 1e3 << " max "
          << acc.surface_to_truth.max * 1e3 << " mm; truth->surface mean " << acc.truth_to_surface.mean * 1e3 << " p95 "
          << acc.truth_to_surface.p95 * 1e3 << " mm");
  // The issue asks ≤ 0.5 mm from the true curves: 0.45 mm (p95 1.37 mm; the largest errors are on
  // the handle, a tube of two glued faces).
  CHECK(acc.surface_to_truth.mean < 0.0005);
  CHECK(acc.surface_to_truth.p95 < 0.0015);
  CHECK(acc.truth_to_surface.mean < 0.0006);
}

TEST_CASE("latency: each release is matched to its curve, network, the first surface of it, and its snapshot") {
  const std::int64_t ms = 1000000;
  const std::vector<std::int64_t> releases{1000 * ms, 3000 * ms, 5000 * ms};
  // The smoother's curves; stroke 2's was rejected by the editor: no network between 3000 and 5000 ms.
  const std::vector<std::int64_t> curves{1250 * ms, 3300 * ms, 5020 * ms};
  const std::vector<sketch::Publication> networks{{10 * ms, 1, 0}, {1280 * ms, 2, 0}, {5050 * ms, 3, 0}};
  // Revision 2's surface first, then revision 3's.
  const std::vector<sketch::Publication> surfaces{{1500 * ms, 1, 2}, {5400 * ms, 2, 3}};
  const std::vector<std::pair<std::uint64_t, std::int64_t>> snaps{{2, 5600 * ms}, {1, 1650 * ms}};
  const auto l = sketch::stroke_latencies(releases, curves, networks, surfaces, snaps);
  REQUIRE(l.size() == 3);
  CHECK(*l[0].to_curve_s == doctest::Approx(0.25));
  CHECK(*l[0].to_network_s == doctest::Approx(0.28));
  CHECK(l[0].network_revision == 2);
  CHECK(*l[0].to_surface_s == doctest::Approx(0.5));
  CHECK(*l[0].to_snapshot_s == doctest::Approx(0.65));
  CHECK(*l[1].to_curve_s == doctest::Approx(0.3));
  CHECK(l[1].network_revision == 0);
  CHECK_FALSE(l[1].to_network_s);
  CHECK_FALSE(l[1].to_surface_s);
  CHECK(*l[2].to_network_s == doctest::Approx(0.05));
  CHECK(l[2].network_revision == 3);
  CHECK(*l[2].to_surface_s == doctest::Approx(0.4));
  CHECK(*l[2].to_snapshot_s == doctest::Approx(0.6));
}
