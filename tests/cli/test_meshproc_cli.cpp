// meshproc as a real process: bad inputs give one clear sentence, exit 2 and no output file;
// --repair reports what it changed; the noise → smooth → compare pipeline and --json.
#include <doctest/doctest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>

#include "fires/geometry/mesh_io.hpp"
#include "fires/geometry/mesh_validation.hpp"
#include "fires/geometry/primitives.hpp"
#include "bad_mesh_inputs.hpp"
#include "fires/test/process.hpp"

namespace fs = std::filesystem;
using fires::test::count_entries;
using fires::test::last_json_line;
using fires::test::TempDir;
using fires::test::ToolRun;

namespace {

ToolRun meshproc(std::vector<std::string> args) { return fires::test::run_tool("meshproc", std::move(args), 120); }

}  // namespace

TEST_CASE("bad inputs: one sentence, exit 2, no output file") {
  TempDir in_dir, out_dir;
  const auto cases = fires::test::write_bad_mesh_inputs(in_dir);
  for (const auto& bad : cases) {
    const std::string& input = bad.path;
    CAPTURE(input);
    for (const std::vector<std::string>& cmd :
         {std::vector<std::string>{"smooth", input, out_dir / "out.ply", "--method", "nlsdf"},
          std::vector<std::string>{"noise", input, out_dir / "out.off", "--c1", "0.5", "--c2", "0.5"},
          std::vector<std::string>{"curvature", input, out_dir / "out.ply", "--kind", "mean"},
          std::vector<std::string>{"compare", input, in_dir / "full.ply"}}) {
      CAPTURE(cmd[0]);
      fires::test::check_refused(meshproc(cmd), bad);
      CHECK(count_entries(out_dir.path()) == 0);  // no output, no temp file
    }
  }
}

TEST_CASE("a scan is not a defect: bunny's unused vertices are dropped with a notice, no flag needed") {
  const std::string shared = fires::test::shared_dir();
  if (shared.empty()) {
    MESSAGE("skipped: ../shared/meshes not found");
    return;
  }
  TempDir out_dir;
  const ToolRun r = meshproc({"smooth", shared + "/meshes/bunny.obj", out_dir / "bunny-smooth.ply", "--method", "nlsdf",
                              "--iterations", "2", "--json"});
  CAPTURE(r.output);
  REQUIRE(r.code == 0);
  CHECK(r.output.find("dropped 1113 unused vertices") != std::string::npos);
  CHECK(r.output.find("fewer vertices") != std::string::npos);
  CHECK(last_json_line(r.output)["dropped_unused_vertices"] == 1113);
  const auto back = fires::geometry::load_trimesh(out_dir / "bunny-smooth.ply");
  CHECK(back.mesh.n_vertices() == 35947 - 1113);
  CHECK(back.dropped_unused_vertices == 0);
}

TEST_CASE("--repair reports what it changed and writes the result") {
  TempDir in_dir, out_dir;
  fires::test::write_bad_mesh_inputs(in_dir);
  {
    const ToolRun r =
        meshproc({"smooth", in_dir / "nan.obj", out_dir / "nan-fixed.off", "--method", "mcf", "--repair"});
    CHECK(r.code == 0);
    CHECK(r.output.find("repaired: removed 1 vertex with NaN") != std::string::npos);
    CHECK(fs::exists(out_dir / "nan-fixed.off"));
  }
  const std::string shared = fires::test::shared_dir();
  if (shared.empty()) {
    MESSAGE("bunny/cube_40k repair skipped: ../shared/meshes not found");
    return;
  }
  {
    const ToolRun r = meshproc({"repair", shared + "/meshes/bunny.obj", out_dir / "bunny.ply", "--binary", "--json"});
    CHECK(r.code == 0);
    CHECK(r.output.find("dropped 1113 unused vertices") != std::string::npos);
    CHECK(last_json_line(r.output)["dropped_unused_vertices"] == 1113);
    const auto j = last_json_line(r.output);
    CHECK(j["validation_after"]["unused_vertices"] == 0);
    CHECK(j["validation_after"]["boundary_edges"] == 223);
    const auto back = fires::geometry::load_trimesh(out_dir / "bunny.ply");
    CHECK(back.mesh.n_vertices() == 35947 - 1113);
  }
  {
    const ToolRun r = meshproc({"info", shared + "/meshes/cube_40k-nonmanifold.obj", "--repair", "--json"});
    CHECK(r.code == 0);
    const auto j = last_json_line(r.output);
    CHECK(j["validation"]["non_manifold_edges"] == 38400);
    CHECK(j["repair"].size() >= 1);
  }
}

TEST_CASE("bad usage: exit 2 with a sentence; --help exits 0") {
  TempDir dir;
  fires::geometry::write_mesh(fires::geometry::make_icosphere(2), dir / "s.off");
  const std::string in = dir / "s.off", out = dir / "o.off";
  for (const std::vector<std::string>& cmd :
       {std::vector<std::string>{"smooth", in, out}, std::vector<std::string>{"smooth", in, out, "--method", "magic"},
        std::vector<std::string>{"smooth", in, out, "--method", "mcf", "--tau", "-3"},
        std::vector<std::string>{"smooth", in, out, "--method", "mcf", "--laplacian", "hexagonal"},
        std::vector<std::string>{"smooth", in, dir / "o.xyz", "--method", "mcf"},
        std::vector<std::string>{"smooth", in, dir / "nofolder/o.off", "--method", "mcf"},
        std::vector<std::string>{"noise", in, out, "--c1", "2", "--c2", "0"},
        std::vector<std::string>{"curvature", in, dir / "c.off", "--kind", "mean"},
        std::vector<std::string>{"curvature", in, dir / "c.ply", "--kind", "wiggly"},
        std::vector<std::string>{"frobnicate"}, std::vector<std::string>{}}) {
    CAPTURE(cmd.size() ? cmd[0] : std::string("(none)"));
    const ToolRun r = meshproc(cmd);
    CHECK(r.code == 2);
    CHECK_FALSE(r.output.empty());
  }
  CHECK(count_entries(dir.path()) == 1);
  for (const char* sub : {"smooth", "noise", "compare", "curvature", "info", "repair"}) {
    const ToolRun r = meshproc({sub, "--help"});
    CHECK(r.code == 0);
    CHECK(r.output.find("Usage") != std::string::npos);
  }
  CHECK(meshproc({"--help"}).code == 0);
}

TEST_CASE("noise → smooth → compare, with the JSON fields scripts rely on") {
  TempDir dir;
  fires::geometry::write_mesh(fires::geometry::make_icosphere(4), dir / "clean.ply", {.binary = true});
  ToolRun r = meshproc({"noise", dir / "clean.ply", dir / "noisy.ply", "--c1", "0.4", "--c2", "0.4", "--seed", "3",
                        "--binary", "--json"});
  REQUIRE(r.code == 0);
  CHECK(last_json_line(r.output)["seed"] == 3);
  r = meshproc({"compare", dir / "clean.ply", dir / "noisy.ply", "--json"});
  REQUIRE(r.code == 0);
  const auto before = last_json_line(r.output);
  for (const char* key : {"volume_change_pct", "normal_error_deg_mean", "distance_mean", "distance_max"})
    CHECK(before.contains(key));
  for (const char* method : {"mcf", "mcf-explicit", "blf", "amcf", "tvf", "sdf", "nlsdf"}) {
    CAPTURE(method);
    const std::string out = dir / (std::string(method) + ".off");
    r = meshproc({"smooth", dir / "noisy.ply", out, "--method", method, "--json"});
    REQUIRE(r.code == 0);
    const auto s = last_json_line(r.output);
    CHECK(s["method"] == method);
    CHECK(s["tau"].get<double>() > 0);
    r = meshproc({"compare", dir / "clean.ply", out, "--json"});
    REQUIRE(r.code == 0);
    const auto after = last_json_line(r.output);
    CHECK(after["normal_error_deg_mean"].get<double>() < before["normal_error_deg_mean"].get<double>());
    if (std::string(method) == "sdf" || std::string(method) == "nlsdf")
      CHECK(std::abs(s["volume_change_pct"].get<double>()) <= 1e-3);
  }
  r = meshproc({"smooth", dir / "noisy.ply", dir / "u.off", "--method", "nlsdf", "--laplacian", "uniform",
                "--iterations", "5", "--tau", "0.1", "--sigma", "0.5", "--lambda", "1", "--solver", "ldlt"});
  CHECK(r.code == 0);
  CHECK(r.output.find("nlsdf: 5 iterations, tau 0.1") != std::string::npos);
}

TEST_CASE("smooth --weights: the guided rule by default, the thesis's eq. 2.30 by name, anything else refused") {
  TempDir dir;
  fires::geometry::write_mesh(fires::geometry::make_icosphere(4), dir / "clean.ply", {.binary = true});
  REQUIRE(meshproc({"noise", dir / "clean.ply", dir / "noisy.ply", "--c1", "0.4", "--c2", "0.4", "--seed", "3"}).code ==
          0);
  auto error_of = [&](const std::string& file) {
    const ToolRun c = meshproc({"compare", dir / "clean.ply", file, "--json"});
    REQUIRE(c.code == 0);
    return last_json_line(c.output)["normal_error_deg_mean"].get<double>();
  };
  const double noisy_error = error_of(dir / "noisy.ply");

  ToolRun r = meshproc({"smooth", dir / "noisy.ply", dir / "default.off", "--method", "nlsdf", "--json"});
  REQUIRE(r.code == 0);
  auto j = last_json_line(r.output);
  CHECK(j["weights"] == "guided");
  CHECK(j["laplacian"] == "uniform");
  CHECK(j["tau"].get<double>() == 0.15);
  CHECK(j["sigma"].get<double>() == doctest::Approx(2 * (1 - std::cos(12 * M_PI / 180))));
  CHECK(j["solver"] == "cg");
  CHECK(std::abs(j["volume_change_pct"].get<double>()) <= 1e-3);
  r = meshproc({"smooth", dir / "noisy.ply", dir / "guided.off", "--method", "nlsdf", "--weights", "guided"});
  REQUIRE(r.code == 0);
  CHECK(fires::test::read_file(dir / "guided.off") == fires::test::read_file(dir / "default.off"));

  r = meshproc({"smooth", dir / "noisy.ply", dir / "thesis.off", "--method", "nlsdf", "--weights", "thesis", "--json"});
  REQUIRE(r.code == 0);
  j = last_json_line(r.output);
  CHECK(j["weights"] == "thesis");
  CHECK(j["laplacian"] == "cotan");
  CHECK(j["sigma"].get<double>() == 0.6);
  CHECK(j["tau_auto"].get<bool>());  // eq. 1.45
  CHECK(j["tau"].get<double>() != 0.15);
  CHECK(std::abs(j["volume_change_pct"].get<double>()) <= 1e-3);
  CHECK(fires::test::read_file(dir / "thesis.off") != fires::test::read_file(dir / "default.off"));
  for (const char* file : {"default.off", "thesis.off"}) CHECK(error_of(dir / file) < 0.5 * noisy_error);

  r = meshproc({"smooth", dir / "noisy.ply", dir / "t2.off", "--method", "nlsdf", "--weights", "thesis", "--sigma",
                "0.3", "--update-weights", "--json"});
  REQUIRE(r.code == 0);
  CHECK(last_json_line(r.output)["sigma"].get<double>() == 0.3);

  const std::size_t files = count_entries(dir.path());
  r = meshproc({"smooth", dir / "noisy.ply", dir / "bad.off", "--method", "nlsdf", "--weights", "curvature"});
  CHECK(r.code == 2);
  CHECK(r.output.find("--weights") != std::string::npos);
  r = meshproc({"smooth", dir / "noisy.ply", dir / "bad.off", "--method", "nlsdf", "--update-weights"});
  CHECK(r.code == 2);
  CHECK(r.output.find("--weights thesis") != std::string::npos);
  CHECK(count_entries(dir.path()) == files);  // no output written
}

TEST_CASE("curvature maps are PLY files with vertex quality and colour") {
  TempDir dir;
  fires::geometry::write_mesh(fires::geometry::make_icosphere(3, 2.0), dir / "s.off");
  for (const char* kind : {"mean", "gauss", "area"}) {
    CAPTURE(kind);
    const std::string out = dir / (std::string(kind) + ".ply");
    const ToolRun r = meshproc({"curvature", dir / "s.off", out, "--kind", kind, "--json"});
    REQUIRE(r.code == 0);
    const auto j = last_json_line(r.output);
    if (std::string(kind) == "mean") {
      CHECK(j["min"].get<double>() == doctest::Approx(1.0).epsilon(0.01));  // H = 2/R
      CHECK(j["max"].get<double>() == doctest::Approx(1.0).epsilon(0.01));
    }
    const std::string bytes = fires::test::read_file(out);
    CHECK(bytes.find("property float quality") != std::string::npos);
    CHECK(bytes.find("property uchar red") != std::string::npos);
    CHECK(fires::geometry::load_trimesh(out).mesh.n_vertices() == 642);
  }
}
