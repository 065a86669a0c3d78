// The reconstructor as a real process under the real launcher: a source publishes a burst of
// sphere networks (revisions 1..N, radius growing 2 % per revision) faster than any rebuild; the
// node rebuilds the first, drops the ones that arrive while it works (counted in its reports),
// rebuilds the last at end of stream and exits 0, so the final surface is that of revision N —
// its radius range is that of the stage's own rebuild of revision N's network, and for V2 within
// 0.5 % of that sphere's radius — and no process is left behind.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "fires/geometry/reconstruction/example_networks.hpp"
#include "fires/reconstructor/reconstructor.hpp"
#include "fires/test/process.hpp"
#include "fires/test/support.hpp"

using namespace fires;
using nlohmann::json;

namespace {
struct Run {
  json doc;
  std::string output;
};

Run launch_burst(const std::vector<std::string>& sets, const test::TempDir& tmp) {
  const std::string out = tmp / "rec.json";
  std::vector<std::string> argv = {test::bin("fires"),
                                   "launch",
                                   test::source("tests/reconstructor/graphs/burst.yaml"),
                                   "--namespace",
                                   test::unique_namespace("recon"),
                                   "--set",
                                   "rec.out=" + out};
  for (const auto& s : sets) argv.insert(argv.end(), {"--set", s});
  test::Running launch(argv);
  const int code = launch.wait_exit(120);
  Run r;
  r.output = launch.output();
  CAPTURE(r.output);
  REQUIRE(code == 0);
  for (const auto& [id, pids] : test::launcher_pids(r.output))
    for (pid_t p : pids) CHECK_MESSAGE(!test::pid_alive(p), "node " << id << " (pid " << p << ") is still running");
  r.doc = json::parse(test::read_file(out));
  return r;
}

void check_burst(const Run& r, int count, double R0, double growth, const reconstructor::Params& params) {
  CAPTURE(r.output);
  const auto& surfaces = r.doc["surfaces"];
  const auto& reports = r.doc["reports"];
  REQUIRE(!surfaces.empty());
  REQUIRE(reports.size() == surfaces.size());  // every rebuild succeeded, one report each
  // The first network starts a rebuild at once; the rest arrive while it runs.
  CHECK(surfaces.size() < static_cast<std::size_t>(count));
  const auto& last = surfaces.back();
  CHECK(last["source_revision"] == count);
  CHECK(last["method"] == params.method);
  CHECK(last["revision"] == surfaces.size());
  // The final surface is the last network's, not an earlier one's (2–3 % apart): the radius range
  // of the stage's own rebuild of revision N (to rounding), and for V2 that sphere's radius.
  const double R = R0 * (1 + growth * (count - 1));
  reconstructor::Reconstructor stage(params);
  const auto expected = stage.rebuild(geometry::sphere_network(R), static_cast<std::uint64_t>(count));
  REQUIRE(expected.surface);
  double rmin = INFINITY, rmax = 0;
  for (const auto& p : expected.surface->mesh.points) {
    rmin = std::min(rmin, p.norm());
    rmax = std::max(rmax, p.norm());
  }
  CHECK(last["radius_min"].get<double>() == doctest::Approx(rmin).epsilon(1e-9));
  CHECK(last["radius_max"].get<double>() == doctest::Approx(rmax).epsilon(1e-9));
  CHECK(last["vertices"].get<std::size_t>() == expected.surface->mesh.points.size());
  if (params.method == "v2") {
    CHECK(rmin > R * (1 - 0.005));
    CHECK(rmax < R * (1 + 0.005));
  }
  std::uint64_t prev = 0;
  for (const auto& s : surfaces) {
    CHECK(s["source_revision"].get<std::uint64_t>() > prev);  // never an older network after a newer one
    prev = s["source_revision"].get<std::uint64_t>();
    CHECK(s["vertices"].get<int>() > 1000);
  }
  const auto& rep = reports.back();
  CHECK(rep["ok"] == true);
  CHECK(rep["source_revision"] == count);
  CHECK(rep["networks_received"] == count);
  CHECK(rep["networks_dropped"].get<int>() > 0);
  CHECK(rep["networks_dropped"].get<std::size_t>() == count - surfaces.size());
  CHECK(rep["rebuilds_failed"] == 0);
  CHECK(rep["latency_s"].get<double>() >= rep["seconds"].get<double>());
}
}  // namespace

TEST_CASE("reconstructor node: a burst of networks collapses to the newest; the last one is rebuilt at the end") {
  test::TempDir tmp;
  const auto r = launch_burst({"src.count=12"}, tmp);
  check_burst(r, 12, 0.05, 0.02, reconstructor::Params{});
}

TEST_CASE("reconstructor node: V1 with the hybrid subdivision, the same guarantees") {
  test::TempDir tmp;
  const auto r =
      launch_burst({"src.count=8", "recon.method=v1", "recon.subdivision=hybrid:1+2", "src.growth=0.03"}, tmp);
  reconstructor::Params v1;
  v1.method = "v1";
  v1.subdivision = "hybrid:1+2";
  check_burst(r, 8, 0.05, 0.03, v1);
}

TEST_CASE("reconstructor node: a bad parameter is one sentence and exit 2, before anything runs") {
  test::Running node({test::bin("fires-reconstructor"), "--graph",
                      test::source("tests/reconstructor/graphs/burst.yaml"), "--id", "recon", "--namespace",
                      test::unique_namespace("recon"), "--set", "method=v3"});
  CHECK(node.wait_exit(30) == 2);
  CHECK(node.output().find("v3") != std::string::npos);
}
