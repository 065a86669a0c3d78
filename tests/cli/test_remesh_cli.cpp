// meshproc remesh and meshproc quality as real processes: bad inputs and bad usage give one
// clear sentence, exit 2 and no output file (as meshproc smooth); every method writes a valid
// mesh; --json carries every measure of the remeshing issue and `seconds`; progress on stderr.
#include <doctest/doctest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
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

ToolRun meshproc(std::vector<std::string> args, double timeout = 240) {
  return fires::test::run_tool("meshproc", std::move(args), timeout);
}

}  // namespace

TEST_CASE("remesh and quality: bad inputs give one sentence, exit 2, no output file") {
  TempDir in_dir, out_dir;
  const auto cases = fires::test::write_bad_mesh_inputs(in_dir);
  const std::string shared = fires::test::shared_dir();
  for (const auto& bad : cases) {
    const std::string& input = bad.path;
    CAPTURE(input);
    for (const std::vector<std::string>& cmd :
         {std::vector<std::string>{"remesh", input, out_dir / "out.ply"},
          std::vector<std::string>{"remesh", input, out_dir / "out.off", "--method", "lf", "--json"},
          std::vector<std::string>{"quality", input},
          std::vector<std::string>{"quality", in_dir / "full.ply", "--reference", input}}) {
      CAPTURE(cmd[0]);
      fires::test::check_refused(meshproc(cmd), bad);
      CHECK(count_entries(out_dir.path()) == 0);  // no output, no temp file
    }
  }
  // A scan is not a defect: bunny's unused vertices are dropped with a notice, no flag needed.
  if (!shared.empty()) {
    const ToolRun r = meshproc({"remesh", shared + "/meshes/bunny.obj", out_dir / "bunny.off", "--method", "lf",
                                "--iterations", "1", "--json"});
    CAPTURE(r.output);
    REQUIRE(r.code == 0);
    CHECK(r.output.find("dropped 1113 unused vertices") != std::string::npos);
    CHECK(last_json_line(r.output)["dropped_unused_vertices"] == 1113);
    CHECK(fires::geometry::load_trimesh(out_dir / "bunny.off").mesh.n_vertices() == 35947 - 1113);
    fs::remove(out_dir / "bunny.off");
  }
  // --repair fixes what it can and says so.
  const ToolRun r = meshproc({"remesh", in_dir / "nan.obj", out_dir / "fixed.off", "--repair", "--method", "uniform"});
  CHECK(r.code == 0);
  CHECK(r.output.find("repaired: removed 1 vertex with NaN") != std::string::npos);
  CHECK(fs::exists(out_dir / "fixed.off"));
}

TEST_CASE("remesh: bad usage exits 2 with a sentence and writes nothing; --help exits 0") {
  TempDir dir;
  fires::geometry::write_mesh(fires::geometry::make_icosphere(2), dir / "s.off");
  const std::string in = dir / "s.off", out = dir / "o.off";
  for (const std::vector<std::string>& cmd : {
           std::vector<std::string>{"remesh", in},
           std::vector<std::string>{"remesh", in, out, "--method", "magic"},
           std::vector<std::string>{"remesh", in, out, "--iterations", "0"},
           std::vector<std::string>{"remesh", in, out, "--edge-length", "-1"},
           std::vector<std::string>{"remesh", in, out, "--vertices", "2"},
           std::vector<std::string>{"remesh", in, out, "--error", "nan"},
           std::vector<std::string>{"remesh", in, out, "--edge-length", "0.1", "--vertices", "100"},
           std::vector<std::string>{"remesh", in, out, "--method", "ar", "--error", "0.01"},
           std::vector<std::string>{"remesh", in, out, "--feature-angle", "200"},
           std::vector<std::string>{"remesh", in, out, "--lambda1", "2"},
           std::vector<std::string>{"remesh", in, out, "--feature-tolerance", "-0.1"},
           std::vector<std::string>{"remesh", in, out, "--diffusivity", "linear"},
           std::vector<std::string>{"remesh", in, out, "--steps", "0"},
           std::vector<std::string>{"remesh", in, dir / "o.xyz"},
           std::vector<std::string>{"remesh", in, dir / "nofolder/o.off"},
           std::vector<std::string>{"quality"},
           std::vector<std::string>{"quality", in, "--feature-angle", "0"},
       }) {
    CAPTURE(cmd.size() > 2 ? cmd[2] : cmd.back());
    CAPTURE(cmd.back());
    const ToolRun r = meshproc(cmd);
    CHECK(r.code == 2);
    CHECK_FALSE(r.output.empty());
    CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
  }
  CHECK(count_entries(dir.path()) == 1);
  for (const char* sub : {"remesh", "quality"}) {
    const ToolRun r = meshproc({sub, "--help"});
    CHECK(r.code == 0);
    CHECK(r.output.find("Usage") != std::string::npos);
  }
}

TEST_CASE("remesh: every method writes a valid mesh and --json carries every measure") {
  TempDir dir;
  fires::geometry::write_mesh(fires::geometry::make_torus(1.0, 0.4, 90, 36), dir / "torus.ply", {.binary = true});
  for (const char* method : {"adaptive", "uniform", "ar", "lf"}) {
    CAPTURE(method);
    const std::string out = dir / (std::string(method) + ".off");
    const ToolRun r = meshproc({"remesh", dir / "torus.ply", out, "--method", method, "--json"});
    REQUIRE(r.code == 0);
    const auto j = last_json_line(r.output);
    CHECK(j["method"] == method);
    for (const char* key : {"vertices",
                            "faces",
                            "area_variance",
                            "delta_h_pct",
                            "delta_var_e_pct",
                            "delta_var_a_pct",
                            "delta_var_h_pct",
                            "mean_distance",
                            "mean_distance_diagonal",
                            "mean_distance_edge",
                            "min_angle_deg",
                            "max_angle_deg",
                            "angles_below_30_pct",
                            "valence6_pct",
                            "hausdorff_in_out_diagonal",
                            "hausdorff_out_in_diagonal",
                            "seconds",
                            "iterations",
                            "stop",
                            "history"})
      CHECK(j.contains(key));
    CHECK(j["seconds"].get<double>() > 0);
    CHECK(j["min_angle_deg"].get<double>() > 0);
    CHECK(j["hausdorff_out_in_diagonal"].get<double>() < 0.01);
    const auto back = fires::geometry::load_trimesh(out);
    CHECK(back.result.ok());
    CHECK(back.mesh.n_vertices() == j["vertices"].get<std::size_t>());
    const bool fixed = std::string(method) == "ar" || std::string(method) == "lf";
    if (fixed) CHECK(j["vertices"] == j["input_vertices"]);
  }
  // The size options reach the remesher.
  ToolRun r = meshproc({"remesh", dir / "torus.ply", dir / "v.off", "--vertices", "1500", "--json"});
  REQUIRE(r.code == 0);
  CHECK(last_json_line(r.output)["predicted_vertices"].get<double>() == doctest::Approx(1500).epsilon(0.02));
  r = meshproc({"remesh", dir / "torus.ply", dir / "u.off", "--method", "uniform", "--edge-length", "0.15", "--json"});
  REQUIRE(r.code == 0);
  CHECK(last_json_line(r.output)["max_edge_length"].get<double>() == doctest::Approx(0.15));
  // Without --json: one human line.
  r = meshproc({"remesh", dir / "torus.ply", dir / "h.off", "--iterations", "2"});
  REQUIRE(r.code == 0);
  CHECK(r.output.find("adaptive: 3240 -> ") != std::string::npos);
  CHECK(r.output.find("2 iterations (iteration cap)") != std::string::npos);
  // quality against the input.
  r = meshproc({"quality", dir / "adaptive.off", "--reference", dir / "torus.ply", "--json"});
  REQUIRE(r.code == 0);
  const auto q = last_json_line(r.output);
  CHECK(q["valence6_pct"].get<double>() > 50);
  CHECK(q.contains("hausdorff_in_out_diagonal"));
  CHECK(q.contains("delta_h_pct"));
}

TEST_CASE("remesh: progress on stderr when the run takes longer than a second") {
  TempDir dir;
  fires::geometry::write_mesh(fires::geometry::make_icosphere(6, 1.0), dir / "big.ply", {.binary = true});
  const ToolRun r = meshproc({"remesh", dir / "big.ply", dir / "out.ply", "--vertices", "3000", "--json"});
  REQUIRE(r.code == 0);
  const double seconds = last_json_line(r.output)["seconds"].get<double>();
  if (seconds < 1.5) {
    MESSAGE("the run took " << seconds << " s: too fast to require progress lines");
    return;
  }
  CHECK(r.output.find("meshproc: remesh adaptive: ") != std::string::npos);
}
