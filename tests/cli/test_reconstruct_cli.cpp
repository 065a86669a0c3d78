// fires-reconstruct as a real process: a session file and a network OBJ in, a surface out with the
// --json summary; bad inputs give one sentence, exit 2 and no output file.
#include <doctest/doctest.h>

#include <nlohmann/json.hpp>

#include <filesystem>

#include "fires/geometry/iss/session.hpp"
#include "fires/geometry/mesh_io.hpp"
#include "fires/geometry/reconstruction/example_networks.hpp"
#include "fires/geometry/reconstruction/export.hpp"
#include "fires/test/process.hpp"
#include "fires/test/support.hpp"

namespace fs = std::filesystem;
using fires::test::count_entries;
using fires::test::last_json_line;
using fires::test::TempDir;
using fires::test::ToolRun;
using namespace fires::geometry;

namespace {

ToolRun reconstruct_cli(std::vector<std::string> args) {
  return fires::test::run_tool("fires-reconstruct", std::move(args), 240);
}

}  // namespace

TEST_CASE("a sphere session (metres) reconstructed by V2: surface file, summary, curves on the surface") {
  TempDir dir;
  const double R = 0.05;  // the session files are SI
  iss::IssSession(sphere_network(R, 17), iss::IssTolerances{}).save(dir / "sphere.json");
  const ToolRun r = reconstruct_cli({dir / "sphere.json", "--out", dir / "sphere.ply", "--control-mesh",
                                     dir / "cage.obj", "--curves", dir / "curves.obj", "--json"});
  REQUIRE_MESSAGE(r.code == 0, r.output);
  const auto j = last_json_line(r.output);
  CHECK(j["method"] == "v2");
  CHECK(j["subdivision"] == "cc-interp");
  CHECK(j["faces"] == 6144);
  CHECK(j["vertices"] == 6146);
  CHECK(j["manifold"] == true);
  CHECK(j["genus"] == 0);
  CHECK(j["boundary_loops"] == 0);
  CHECK(j["max_curve_distance"].get<double>() < 0.005 * R);
  CHECK(j["mean_curve_distance"].get<double>() <= j["max_curve_distance"].get<double>());
  CHECK(j["seconds"].get<double>() > 0);
  // The PLY carries the mean curvature as vertex quality: ~2/R on the sphere.
  const std::string ply = fires::test::read_file(dir / "sphere.ply");
  CHECK(ply.find("property float quality") != std::string::npos);
  const PolygonSoup soup = read_polygon_soup(dir / "sphere.ply");
  CHECK(soup.faces.size() == 6144u);
  CHECK(soup.faces[0].size() == 4u);  // quads kept
  // The control mesh OBJ reads back with the same faces.
  const ControlMesh cage = read_control_mesh_obj(dir / "cage.obj");
  CHECK(cage.num_faces() == 384);
  CHECK(fires::test::read_file(dir / "curves.obj").find("l ") != std::string::npos);
}

TEST_CASE("the network OBJ input form, V1 with NULISSmod, sharp curves as OpenSubdiv crease tags") {
  TempDir dir;
  fires::test::write_file(dir / "box.obj", network_obj(box_network(0.1, box_all_edges(), 9)));
  const ToolRun r = reconstruct_cli({dir / "box.obj", "--method", "v1", "--subdivision", "nulissmod", "--steps", "1",
                                     "--out", dir / "box.obj.out.obj", "--control-mesh", dir / "cage.obj", "--json"});
  REQUIRE_MESSAGE(r.code == 0, r.output);
  const auto j = last_json_line(r.output);
  CHECK(j["method"] == "v1");
  CHECK(j["subdivision"] == "nulissmod");
  CHECK(j["basic_refinement_steps"] == 3);  // 8 segments per curve: automatic S = 3
  CHECK(j["max_curve_distance"].get<double>() < 1e-12);
  const std::string cage = fires::test::read_file(dir / "cage.obj");
  CHECK(cage.find("t crease 2/1/0 ") != std::string::npos);
  const ControlMesh back = read_control_mesh_obj(dir / "cage.obj");
  CHECK(back.creases.size() == 12u * 8u);
  // Hybrid and plain Catmull-Clark run from the same input.
  for (const char* sub : {"hybrid:1+1", "cc", "nuliss"}) {
    const ToolRun h = reconstruct_cli(
        {dir / "box.obj", "--method", "v2", "--subdivision", sub, "--steps", "1", "--out", dir / "h.off", "--json"});
    CHECK_MESSAGE(h.code == 0, h.output);
    CHECK(last_json_line(h.output)["subdivision"] == sub);
  }
}

TEST_CASE("bad inputs: one sentence, exit 2, no output file") {
  TempDir in, out;
  fires::test::write_file(in / "garbage.json", "{ not json");
  fires::test::write_file(in / "wrong.json", "{\"format\": \"something-else\", \"version\": 1}");
  // A valid session whose network is a loop of three curves but has no face yet.
  PolylineMesh open;
  const Eigen::Vector3d p[3] = {{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}};
  VertexIndex v[3];
  for (int k = 0; k < 3; ++k) v[k] = open.add_vertex(p[k]);
  for (int k = 0; k < 3; ++k)
    open.add_edge(v[k], v[(k + 1) % 3], make_polyline({p[k], p[(k + 1) % 3]}), open.new_curve());
  iss::IssSession(open, iss::IssTolerances{}).save(in / "open.json");
  fires::test::write_file(in / "noface.obj", "v 0 0 0\nv 1 0 0\nl 1 2\n");
  fires::test::write_file(in / "badface.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n");
  fires::test::write_file(in / "net.txt", "hello");
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{in / "garbage.json", "--out", out / "s.obj"}, "garbage.json"},
      {{in / "wrong.json", "--out", out / "s.obj"}, "wrong.json"},
      {{in / "open.json", "--out", out / "s.obj"}, "no face"},
      {{in / "noface.obj", "--out", out / "s.obj"}, "no face"},
      {{in / "badface.obj", "--out", out / "s.obj"}, "does not exist"},
      {{in / "missing.json", "--out", out / "s.obj"}, "missing.json"},
      {{in / "net.txt", "--out", out / "s.obj"}, "unknown input kind"},
      {{in / "open.json", "--out", out / "s.stl"}, "unsupported surface format"},
      {{in / "open.json", "--out", out / "s.obj", "--subdivision", "loop"}, "unknown subdivision"},
      {{in / "open.json", "--out", out / "s.obj", "--method", "v3"}, "--method"},
      {{in / "open.json"}, "--out"},
  };
  for (const auto& [args, why] : cases) {
    CAPTURE(args[0]);
    CAPTURE(why);
    const ToolRun r = reconstruct_cli(args);
    CHECK(r.code == 2);
    CHECK(r.output.find(why) != std::string::npos);
    // One sentence: a single line of output.
    std::string s = r.output;
    while (!s.empty() && s.back() == '\n') s.pop_back();
    CHECK(s.find('\n') == std::string::npos);
    CHECK(count_entries(out.path()) == 0u);
  }
  const ToolRun help = reconstruct_cli({"--help"});
  CHECK(help.code == 0);
  CHECK(help.output.find("--subdivision") != std::string::npos);
}
