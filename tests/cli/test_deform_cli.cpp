// meshproc deform as a real process: every method on the generated figure cylinder with box
// selections and a rotated handle, vertex-id files, soft constraints, an empty F, and every bad
// selection refused with one sentence, exit 2 and no output file.
#include <doctest/doctest.h>

#include <nlohmann/json.hpp>

#include <filesystem>

#include "fires/geometry/deformation/figure_cases.hpp"
#include "fires/geometry/mesh_io.hpp"
#include "fires/geometry/mesh_validation.hpp"
#include "fires/test/process.hpp"

namespace fs = std::filesystem;
using fires::test::count_entries;
using fires::test::last_json_line;
using fires::test::TempDir;
using fires::test::ToolRun;

namespace {

ToolRun meshproc(std::vector<std::string> args) { return fires::test::run_tool("meshproc", std::move(args), 120); }

// The cylinder of the figure cases at half resolution: F = z <= 0.2, H = z >= 1.8, and the pivot
// of its quarter-circle bend (figure_cases.hpp).
struct Cylinder {
  std::string path, fixed = "box:-1,-1,-0.01,1,1,0.2", handle = "box:-1,-1,1.8,1,1,2.01", about;
};
Cylinder write_cylinder(const TempDir& dir) {
  Cylinder c;
  c.path = dir / "cylinder.off";
  fires::geometry::write_mesh(fires::geometry::cylinder_case(0.5).mesh, c.path);
  const double ell = 1.6, R = 2 * ell / M_PI;
  c.about = std::to_string(R * (1 - M_PI / 4)) + ",0," + std::to_string(0.2 + ell / 2);
  return c;
}

}  // namespace

TEST_CASE("deform: every method bends the cylinder; the JSON line has the issue's fields") {
  TempDir dir;
  const Cylinder c = write_cylinder(dir);
  for (const char* method : {"stretch", "bend", "combined", "total-alt", "total-gn", "laplacian"}) {
    CAPTURE(method);
    const std::string out = dir / (std::string(method) + ".ply");
    const ToolRun r = meshproc({"deform", c.path, out, "--fixed", c.fixed, "--handle", c.handle, "--rotate", "y,90",
                                "--about", c.about, "--method", method, "--json"});
    REQUIRE(r.code == 0);
    const auto j = last_json_line(r.output);
    for (const char* key : {"method", "seconds_setup", "seconds_solve", "iterations", "edge_length_change_rms_pct",
                            "normal_change_deg_mean", "max_handle_error"})
      CHECK(j.contains(key));
    CHECK(j["method"] == method);
    CHECK(j["max_handle_error"].get<double>() < 1e-9);
    CHECK(j["normal_change_deg_mean"].get<double>() > 10);  // the tube turned
    const bool linear =
        std::string(method) == "stretch" || std::string(method) == "bend" || std::string(method) == "combined";
    if (linear) {
      CHECK(j["iterations"] == 0);
      CHECK(j["edge_length_change_rms_pct"].get<double>() > 10);  // sheared
    } else {
      CHECK(j["converged"] == true);
      CHECK(j["iterations"].get<int>() > 0);
      CHECK(j["edge_length_change_rms_pct"].get<double>() < 4);
      if (std::string(method) != "total-alt") CHECK(j["residual_monotone"] == true);
    }
    const auto back = fires::geometry::load_trimesh(out);
    CHECK(back.mesh.n_vertices() == fires::geometry::cylinder_case(0.5).mesh.n_vertices());
  }
}

TEST_CASE("deform: vertex-id files, soft constraints, an empty F, the human summary") {
  TempDir dir;
  const Cylinder c = write_cylinder(dir);
  const auto mesh = fires::geometry::load_trimesh(c.path).mesh;
  std::string fixed_ids = "# bottom ring(s)\n", handle_ids;
  for (const auto v : mesh.vertices()) {
    const double z = mesh.point(v)[2];
    if (z <= 0.2 + 1e-9) fixed_ids += std::to_string(v.idx()) + (v.idx() % 2 ? "\n" : ", ");
    if (z >= 1.8 - 1e-9) handle_ids += std::to_string(v.idx()) + " ";
  }
  fires::test::write_file(dir / "fixed.txt", fixed_ids + "\n");
  fires::test::write_file(dir / "handle.txt", handle_ids + "  # top\n");
  ToolRun r =
      meshproc({"deform", c.path, dir / "lift.off", "--fixed", dir / "fixed.txt", "--handle", dir / "handle.txt",
                "--translate", "0.3,0,0", "--method", "bend", "--constraints", "soft", "--json"});
  REQUIRE(r.code == 0);
  auto j = last_json_line(r.output);
  CHECK(j["constraints"] == "soft");
  CHECK(j["soft_lambda"].get<double>() > 0);
  CHECK(j["max_handle_error"].get<double>() < 1e-3 * 0.3);
  CHECK(j["max_handle_error"].get<double>() > 0);
  CHECK(j["fixed"].get<std::size_t>() > 0);
  // no --fixed: the whole mesh follows the handle rigidly
  r = meshproc({"deform", c.path, dir / "rigid.off", "--handle", dir / "handle.txt", "--rotate", "1,1,0,30",
                "--translate", "0,0,1", "--json"});
  REQUIRE(r.code == 0);
  j = last_json_line(r.output);
  CHECK(j["fixed"] == 0);
  CHECK(j["edge_length_change_rms_pct"].get<double>() < 1e-9);
  CHECK(j["max_handle_error"].get<double>() < 1e-9);
  r = meshproc({"deform", c.path, dir / "human.off", "--fixed", c.fixed, "--handle", c.handle, "--translate", "0.1,0,0",
                "--method", "total-gn"});
  REQUIRE(r.code == 0);
  CHECK(r.output.find("total-gn: |F|") != std::string::npos);
  CHECK(r.output.find("written to") != std::string::npos);
}

TEST_CASE("deform: bad selections and arguments are one sentence, exit 2, no output") {
  TempDir in_dir, out_dir;
  const Cylinder c = write_cylinder(in_dir);
  fires::test::write_file(in_dir / "empty.txt", "# nothing here\n");
  fires::test::write_file(in_dir / "words.txt", "1 2 three\n");
  fires::test::write_file(in_dir / "range.txt", "1 2 999999\n");
  const std::string out = out_dir / "out.off";
  const std::vector<std::string> base = {"deform", c.path, out};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> v = base;
    v.insert(v.end(), extra.begin(), extra.end());
    return v;
  };
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {with({"--fixed", c.fixed, "--handle", in_dir / "empty.txt", "--translate", "0,0,1"}), "holds no vertex id"},
      {with({"--fixed", c.fixed, "--handle", "sphere:5,5,5,0.1", "--translate", "0,0,1"}), "matches no vertex"},
      {with({"--fixed", "box:9,9,9,10,10,10", "--handle", c.handle, "--translate", "0,0,1"}), "matches no vertex"},
      {with({"--fixed", c.fixed, "--handle", "box:-1,-1,0,1,1,2.1", "--translate", "0,0,1"}), "overlap"},
      {with({"--fixed", c.fixed, "--handle", "sphere:0,0,1", "--translate", "0,0,1"}), "4 comma-separated numbers"},
      {with({"--fixed", c.fixed, "--handle", "sphere:0,0,2,-1", "--translate", "0,0,1"}), "must not be negative"},
      {with({"--fixed", c.fixed, "--handle", in_dir / "words.txt", "--translate", "0,0,1"}), "is not a vertex id"},
      {with({"--fixed", c.fixed, "--handle", in_dir / "range.txt", "--translate", "0,0,1"}), "out of range"},
      {with({"--fixed", c.fixed, "--handle", in_dir / "missing.txt", "--translate", "0,0,1"}), "cannot read"},
      {with({"--fixed", c.fixed, "--handle", c.handle}), "--translate"},
      {with({"--fixed", c.fixed, "--handle", c.handle, "--translate", "0,1"}), "3 comma-separated numbers"},
      {with({"--fixed", c.fixed, "--handle", c.handle, "--rotate", "w,90"}), "--rotate"},
      {with({"--fixed", c.fixed, "--handle", c.handle, "--rotate", "0,0,0,90"}), "axis"},
      {with({"--fixed", c.fixed, "--handle", c.handle, "--translate", "0,0,1", "--about", "0,0,0"}), "--about"},
      {with({"--fixed", c.fixed, "--handle", c.handle, "--translate", "0,0,1", "--method", "arap"}),
       "unknown deformation method"},
      {with({"--fixed", c.fixed, "--handle", c.handle, "--translate", "0,0,1", "--method", "laplacian", "--constraints",
             "soft"}),
       "linear methods"},
      {with({"--fixed", c.fixed, "--handle", c.handle, "--translate", "0,0,1", "--iterations", "0"}), "--iterations"},
      {{"deform", in_dir / "nothere.off", out, "--handle", c.handle, "--translate", "0,0,1"}, "nothere.off"},
      {{"deform", c.path, out_dir / "o.xyz", "--handle", c.handle, "--translate", "0,0,1"}, "unsupported output"},
  };
  for (const auto& [cmd, why] : cases) {
    CAPTURE(cmd[3 < cmd.size() ? 4 : 0]);
    CAPTURE(why);
    const ToolRun r = meshproc(cmd);
    CHECK(r.code == 2);
    CHECK(r.output.find(why) != std::string::npos);
    CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
    CHECK(count_entries(out_dir.path()) == 0);
  }
  const ToolRun help = meshproc({"deform", "--help"});
  CHECK(help.code == 0);
  CHECK(help.output.find("--handle") != std::string::npos);
}
