// The `simplify` CLI of App. A as a process: the help text, the App. A example, edge counts
// on closed meshes, every bad input refused with one sentence and exit 2 (or handled as
// documented in tools/simplify/README.md), outputs checked with simplify-check.
#include <doctest/doctest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "fires/geometry/mesh_io.hpp"
#include "fires/geometry/primitives.hpp"
#include "fires/test/process.hpp"

namespace fs = std::filesystem;
using namespace fires::geometry;
using fires::test::bin;
using fires::test::Running;
using fires::test::TempDir;
using nlohmann::json;

namespace {

struct Run {
  int code;
  std::string out;
};

Run run(std::vector<std::string> args, double timeout = 60) {
  args.insert(args.begin(), bin("simplify"));
  Running p(args);
  const int code = p.wait_exit(timeout);
  return {code, p.output()};
}

json last_json(const std::string& out) {
  std::string last;
  std::istringstream ss(out);
  for (std::string l; std::getline(ss, l);)
    if (!l.empty() && l[0] == '{') last = l;
  REQUIRE_FALSE(last.empty());
  return json::parse(last);
}

std::size_t lines(const std::string& s) {
  std::size_t n = 0;
  std::istringstream ss(s);
  for (std::string l; std::getline(ss, l);)
    if (!l.empty()) ++n;
  return n;
}

json check(const std::string& original, const std::string& simplified) {
  Running p({bin("simplify-check"), "--original", original, "--simplified", simplified, "--json"});
  const int code = p.wait_exit(60);
  CAPTURE(p.output());
  REQUIRE(code == 0);
  return last_json(p.output());
}

std::string shared_mesh(const std::string& name) {
  const std::string d = fires::test::shared_dir();
  return d.empty() ? std::string() : d + "/meshes/" + name;
}

}  // namespace

TEST_CASE("--help prints the App. A interface and exits 0") {
  const Run r = run({"--help"});
  CHECK(r.code == 0);
  for (const char* opt : {"--in",
                          "--percentage",
                          "--iterations",
                          "--smoothing-iterations",
                          "--ple",
                          "--lambda",
                          "--exp-length",
                          "--exp-garland",
                          "--exp-curvature",
                          "--exp-valence",
                          "--exp-curvdiff",
                          "--no-adaptive",
                          "--out",
                          "--no-smoothing",
                          "--no-decimation",
                          "--no-sort",
                          "--keep-mc",
                          "--no-optimal",
                          "--dist",
                          "--help",
                          "(Default: 2)",
                          "(Default: 3)",
                          "(Default: 0.100)",
                          "(Default: 1.000)"})
    CHECK_MESSAGE(r.out.find(opt) != std::string::npos, opt);
}

TEST_CASE("the App. A example works and the outputs are clean") {
  TempDir dir;
  const std::string in = dir / "sphere.obj", out = dir / "simplified.obj";
  write_mesh(make_icosphere(4), in);
  const Run r = run({"--in", in, "--percentage", "80", "--iterations", "2", "--out", out, "--dist", "--json"});
  CAPTURE(r.out);
  REQUIRE(r.code == 0);
  const json j = last_json(r.out);
  CHECK(j["in"] == in);
  CHECK(j["edges_in"] == 7680);
  CHECK(j["faces_in"] == 5120);
  CHECK(std::abs(j["edges_out"].get<int>() - 1536) <= 1);
  CHECK(j["seconds"].get<double>() > 0);
  CHECK(j["hausdorff"]["max"].get<double>() > 0);
  CHECK(j["hausdorff"]["max"].get<double>() < 0.02);  // unit sphere, 80 % of the edges gone
  CHECK(j["hausdorff"]["rms"].get<double>() <= j["hausdorff"]["max"].get<double>());
  CHECK(r.out.find("hausdorff max=") != std::string::npos);
  const json c = check(in, out);
  CHECK(c["manifold"] == true);
  CHECK(c["flipped_faces"] == 0);
  CHECK(c["folds"] == 0);
  CHECK(c["faces_below_1deg"] == 0);
  CHECK(c["boundary_edges"] == 0);
  CHECK(c["genus"] == 0);
  // --dist agrees with the independent check.
  CHECK(c["hausdorff"]["max"].get<double>() == doctest::Approx(j["hausdorff"]["max"].get<double>()).epsilon(1e-6));
  CHECK(fs::exists(out));
}

TEST_CASE("edge count after --percentage P is within 1 % of the target on closed meshes") {
  TempDir dir;
  std::vector<std::string> meshes = {dir / "sphere.off", dir / "torus.off", dir / "cube.off"};
  write_mesh(make_icosphere(5), meshes[0]);
  write_mesh(make_torus(2.0, 0.6, 80, 40), meshes[1]);
  write_mesh(fires::geometry::make_cube_grid(20), meshes[2]);
  if (!shared_mesh("fandisk.off").empty())
    meshes.push_back(shared_mesh("fandisk.off"));
  else
    MESSAGE("shared meshes absent: fandisk skipped");
  for (const std::string& m : meshes) {
    for (const char* pct : {"50", "80", "95", "99"}) {
      for (const char* extra : {"", "--no-sort"}) {
        // The threshold mode shares the stop rule; two percentages suffice (keeps the ASan run short).
        if (*extra && std::string(pct) != "80" && std::string(pct) != "99") continue;
        CAPTURE(m);
        CAPTURE(pct);
        CAPTURE(extra);
        std::vector<std::string> args = {"--in", m, "--percentage", pct, "--json"};
        if (*extra) args.push_back(extra);
        const Run r = run(args);
        CAPTURE(r.out);
        REQUIRE(r.code == 0);
        const json j = last_json(r.out);
        const double target = j["edges_in"].get<double>() * (1 - std::stod(pct) / 100);
        CHECK(std::abs(j["edges_out"].get<double>() - target) <= 0.01 * target);
      }
    }
  }
}

TEST_CASE("bad usage is refused with one sentence and exit 2") {
  TempDir dir;
  const std::string in = dir / "s.off";
  write_mesh(make_icosphere(2), in);
  const std::vector<std::vector<std::string>> bad = {
      {"--in", in, "--percentage", "0"},
      {"--in", in, "--percentage", "100"},
      {"--in", in, "--percentage", "-5"},
      {"--in", in, "--percentage", "150"},
      {"--in", in, "--percentage", "abc"},
      {"--in", in, "--percentage", "nan"},
      {"--in", in},
      {"--percentage", "50"},
      {"--in", in, "--percentage", "50", "--bogus"},
      {"--in", in, "--percentage", "50", "--iterations", "0"},
      {"--in", in, "--percentage", "50", "--iterations", "two"},
      {"--in", in, "--percentage", "50", "--ple", "0"},
      {"--in", in, "--percentage", "50", "--out", dir / "x.txt"},
      {"--in", in, "--percentage"},
  };
  for (const auto& args : bad) {
    const Run r = run(args);
    CAPTURE(r.out);
    CHECK(r.code == 2);
    CHECK(lines(r.out) == 1);
    CHECK(r.out.rfind("simplify: ", 0) == 0);
  }
}

TEST_CASE("bad inputs: missing, empty, non-manifold, polygons, boundary-heavy") {
  TempDir dir;
  SUBCASE("missing and empty files") {
    for (const std::string& f : {dir / "none.obj", dir / "empty.obj"}) {
      if (f.find("empty") != std::string::npos) fires::test::write_file(f, "");
      const Run r = run({"--in", f, "--percentage", "50", "--out", dir / "o.off"});
      CAPTURE(r.out);
      CHECK(r.code == 2);
      CHECK(lines(r.out) == 1);
      CHECK(r.out.find(f) != std::string::npos);
      CHECK_FALSE(fs::exists(dir / "o.off"));
    }
  }
  SUBCASE("a non-manifold edge (three triangles on one edge)") {
    const std::string f = dir / "fin.off";
    fires::test::write_file(f, "OFF\n5 3 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n");
    const Run r = run({"--in", f, "--percentage", "50", "--out", dir / "o.off"});
    CAPTURE(r.out);
    CHECK(r.code == 2);
    CHECK(r.out.find("non-manifold") != std::string::npos);
    CHECK_FALSE(fs::exists(dir / "o.off"));
  }
  SUBCASE("polygons are triangulated with a notice") {
    // A quad-meshed cube written as an OFF of quads.
    const TriMesh grid = fires::geometry::make_cube_grid(6);
    std::ostringstream off;
    off << "OFF\n" << grid.n_vertices() << " " << grid.n_faces() / 2 << " 0\n";
    for (auto v : grid.vertices())
      off << grid.point(v)[0] << " " << grid.point(v)[1] << " " << grid.point(v)[2] << "\n";
    for (std::size_t f = 0; f < grid.n_faces(); f += 2) {  // faces come in (q00 q10 q11), (q00 q11 q01) pairs
      std::vector<int> a, b;
      for (auto v : grid.fv_range(TriMesh::FaceHandle(static_cast<int>(f)))) a.push_back(v.idx());
      for (auto v : grid.fv_range(TriMesh::FaceHandle(static_cast<int>(f + 1)))) b.push_back(v.idx());
      // Rotate both to start at the shared corner q00 (the corner in both with the other shared one next).
      std::vector<int> quad;
      for (int i = 0; i < 3; ++i)
        if (std::find(b.begin(), b.end(), a[i]) == b.end()) {
          quad = {a[(i + 1) % 3], a[i], a[(i + 2) % 3]};  // the diagonal's ends around the unshared corner
        }
      const int fourth =
          *std::find_if(b.begin(), b.end(), [&](int x) { return std::find(a.begin(), a.end(), x) == a.end(); });
      off << "4 " << quad[0] << " " << quad[1] << " " << quad[2] << " " << fourth << "\n";
    }
    const std::string f = dir / "quads.off";
    fires::test::write_file(f, off.str());
    const Run r = run({"--in", f, "--percentage", "50", "--out", dir / "o.off", "--json"});
    CAPTURE(r.out);
    REQUIRE(r.code == 0);
    CHECK(r.out.find("triangulated 216 polygon faces") != std::string::npos);
    const json j = last_json(r.out);
    CHECK(j["faces_in"] == 432);
    CHECK(check(f, dir / "o.off")["manifold"] == true);
  }
  SUBCASE("an unwritable output leaves nothing behind") {
    const std::string in = dir / "s.off";
    write_mesh(make_icosphere(2), in);
    const Run r = run({"--in", in, "--percentage", "50", "--out", dir / "no/such/dir/o.off"});
    CAPTURE(r.out);
    CHECK(r.code == 2);
    CHECK_FALSE(fs::exists(dir / "no"));
  }
}

TEST_CASE("the shared bad meshes: non-manifold cube, polygon cylinder, bunny with boundaries") {
  if (fires::test::shared_dir().empty()) {
    MESSAGE("shared meshes absent (../shared/meshes): test skipped");
    return;
  }
  TempDir dir;
  {
    const Run r = run({"--in", shared_mesh("cube_40k-nonmanifold.obj"), "--percentage", "50", "--out", dir / "o.off"});
    CAPTURE(r.out);
    CHECK(r.code == 2);
    CHECK(lines(r.out) == 1);
    CHECK(r.out.find("non-manifold") != std::string::npos);
    CHECK_FALSE(fs::exists(dir / "o.off"));
  }
  {
    const Run r = run({"--in", shared_mesh("cylinder.obj"), "--percentage", "50", "--out", dir / "c.off", "--json"});
    CAPTURE(r.out);
    REQUIRE(r.code == 0);
    CHECK(r.out.find("triangulated") != std::string::npos);
    const json c = check(shared_mesh("cylinder.obj"), dir / "c.off");
    CHECK(c["manifold"] == true);
    CHECK(c["flipped_faces"] == 0);
  }
  {
    // bunny.obj has 1113 unused vertices: they hold no face, so they are dropped with a notice.
    const Run r = run({"--in", shared_mesh("bunny.obj"), "--percentage", "90", "--out", dir / "b.off", "--json"});
    CAPTURE(r.out);
    REQUIRE(r.code == 0);
    CHECK(r.out.find("dropped 1113 unused vertices") != std::string::npos);
    CHECK(r.out.find("boundary edges") != std::string::npos);
    const json j = last_json(r.out);
    const double target = j["edges_in"].get<double>() * 0.1;
    CHECK(std::abs(j["edges_out"].get<double>() - target) <= 0.01 * target);
    const json c = check(shared_mesh("bunny.obj"), dir / "b.off");
    CHECK(c["manifold"] == true);
    CHECK(c["flipped_faces"] == 0);
    CHECK(c["boundary_edges"].get<int>() > 0);  // the holes stay open
  }
}

TEST_CASE("fandisk at 80 %: at least as close as the better peer measured in issue 7") {
  const std::string fandisk = shared_mesh("fandisk.off");
  if (fandisk.empty()) {
    MESSAGE("shared meshes absent: test skipped");
    return;
  }
  TempDir dir;
  const Run r = run({"--in", fandisk, "--percentage", "80", "--dist", "--json", "--out", dir / "f.off"});
  CAPTURE(r.out);
  REQUIRE(r.code == 0);
  const json j = last_json(r.out);
  // OpenMesh's decimater / MeshLab at the same face count (MeshLab Hausdorff filter).
  CHECK(j["hausdorff"]["max"].get<double>() <= 0.000892);
  CHECK(j["hausdorff"]["mean"].get<double>() <= 0.000054);
  CHECK(j["hausdorff"]["rms"].get<double>() <= 0.000118);
  const json c = check(fandisk, dir / "f.off");
  CHECK(c["manifold"] == true);
  CHECK(c["flipped_faces"] == 0);
  CHECK(c["faces_below_1deg"] == 0);
}

TEST_CASE("every App. A switch runs; --levels-out writes each level") {
  TempDir dir;
  const std::string in = dir / "torus.ply";
  write_mesh(make_torus(2.0, 0.7, 60, 30), in, {.binary = true});
  for (const std::vector<std::string>& extra : std::vector<std::vector<std::string>>{
           {"--no-sort"},
           {"--no-optimal"},
           {"--keep-mc", "--iterations", "3"},
           {"--no-adaptive", "--lambda", "0.5", "--ple", "1.5"},
           {"--no-smoothing"},
           {"--smoothing-iterations", "1", "--exp-length", "1", "--exp-garland", "1"},
           {"--exp-curvature", "0.5", "--exp-valence", "0.5", "--exp-curvdiff", "0.5"},
           {"--clustering", "move", "--exp-length", "1"},
           {"--clustering", "surface"}}) {
    std::vector<std::string> args = {"--in", in, "--percentage", "90", "--out", dir / "o.off", "--json"};
    args.insert(args.end(), extra.begin(), extra.end());
    const Run r = run(args);
    CAPTURE(r.out);
    REQUIRE(r.code == 0);
    const json j = last_json(r.out);
    CHECK(std::abs(j["edges_out"].get<int>() - 540) <= 1);
    const json c = check(in, dir / "o.off");
    CHECK(c["manifold"] == true);
    CHECK(c["genus"] == 1);
    CHECK(c["flipped_faces"] == 0);
    CHECK(c["faces_below_1deg"] == 0);
  }
  {
    const Run r = run({"--in", in, "--percentage", "90", "--no-decimation", "--out", dir / "smooth.off", "--json"});
    CAPTURE(r.out);
    REQUIRE(r.code == 0);
    CHECK(last_json(r.out)["edges_out"] == 5400);  // smoothing only
  }
  const Run r = run({"--in", in, "--percentage", "90", "--iterations", "3", "--levels-out", dir / "lvl", "--json"});
  CAPTURE(r.out);
  REQUIRE(r.code == 0);
  const json j = last_json(r.out);
  REQUIRE(j["levels_out"].size() == 3);
  std::size_t previous = 5400;
  for (int k = 0; k < 3; ++k) {
    const std::string f = j["levels_out"][k];
    CHECK(f == dir / ("lvl" + std::to_string(k + 1) + ".off"));
    const json c = check(in, f);
    CHECK(c["edges"].get<std::size_t>() < previous);
    previous = c["edges"].get<std::size_t>();
    CHECK(c["edges"] == j["levels"][k]["edges"]);
  }
  CHECK(previous == j["edges_out"].get<std::size_t>());
}
