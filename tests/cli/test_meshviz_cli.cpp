// meshviz as a real process, headless (EGL, no display): snapshots judged by properties of
// their pixels, picking checked against the geometry library, bad input as one sentence + exit 2.
// Set FIRES_RENDER_TEST_OUT=DIR to keep the snapshots for a look.
#include <doctest/doctest.h>

#include <nlohmann/json.hpp>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>

#include "fires/geometry/curvature.hpp"
#include "fires/geometry/differential_operators.hpp"
#include "fires/geometry/laplacian.hpp"
#include "fires/geometry/mesh_io.hpp"
#include "fires/geometry/mesh_validation.hpp"
#include "fires/geometry/primitives.hpp"
#include "fires/render/color_map.hpp"
#include "fires/render/image.hpp"
#include "fires/render/view_json.hpp"
#include "bad_mesh_inputs.hpp"
#include "fires/test/process.hpp"

namespace fs = std::filesystem;
using Eigen::Matrix4d;
using Eigen::Vector2d;
using Eigen::Vector3d;
using fires::test::last_json_line;
using fires::test::TempDir;
using fires::test::ToolRun;
using nlohmann::json;

namespace {

ToolRun meshviz(std::vector<std::string> args) { return fires::test::run_tool("meshviz", std::move(args), 120); }

// Runs a snapshot and returns its JSON (with the image read back).
struct Snapshot {
  json info;
  fires::render::Image image;
};
Snapshot snapshot(const std::string& file, const std::string& png, std::vector<std::string> extra) {
  std::vector<std::string> args = {file, "--snapshot", png, "--json"};
  args.insert(args.end(), extra.begin(), extra.end());
  const ToolRun r = meshviz(args);
  INFO(r.output);
  REQUIRE(r.code == 0);
  Snapshot s{last_json_line(r.output), fires::render::read_png(png)};
  if (const char* dir = std::getenv("FIRES_RENDER_TEST_OUT"))
    fs::copy_file(png, fs::path(dir) / fs::path(png).filename(), fs::copy_options::overwrite_existing);
  return s;
}

// Pixel coordinates (top-left origin) of a world point under the snapshot's reported camera.
Vector2d project(const json& info, const Vector3d& p) {
  return fires::render::view_params_from_json(info["camera"]).project(p).head<2>();
}

const std::array<int, 3> kBackground = {31, 33, 38};  // RenderOptions::background in 8 bits
bool background(const fires::render::Image& im, int x, int y) {
  if (x < 0 || y < 0 || x >= im.width || y >= im.height) return true;
  const auto c = im.rgb(x, y);
  return std::abs(c[0] - kBackground[0]) <= 1 && std::abs(c[1] - kBackground[1]) <= 1 &&
         std::abs(c[2] - kBackground[2]) <= 1;
}
bool in_legend(const json& info, int x, int y) {
  if (info["legend"].is_null()) return false;
  const auto& l = info["legend"];
  // the bar, its labels to the left and the title above
  return x >= l["x"].get<double>() - 90 && y >= l["y"].get<double>() - 40 &&
         y <= l["y"].get<double>() + l["h"].get<double>() + 10;
}

double segment_distance(const Vector2d& p, const Vector2d& a, const Vector2d& b) {
  const Vector2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

// The colour the legend bar shows for value v: read from the snapshot's own bar.
std::array<int, 3> legend_colour(const Snapshot& s, double v) {
  const auto& l = s.info["legend"];
  const double lo = s.info["range"]["lo"], hi = s.info["range"]["hi"];
  const double h = l["h"];
  const double t = std::clamp((v - lo) / (hi - lo), 0.0, 1.0);
  const int row = std::clamp(static_cast<int>(std::floor((1 - t) * h)), 0, static_cast<int>(h) - 1);
  return s.image.rgb(static_cast<int>(l["x"].get<double>() + l["w"].get<double>() / 2),
                     static_cast<int>(l["y"].get<double>()) + row);
}

int channel_distance(const std::array<int, 3>& a, const std::array<int, 3>& b) {
  return std::max({std::abs(a[0] - b[0]), std::abs(a[1] - b[1]), std::abs(a[2] - b[2])});
}

// The mesh pixels: not background, not the legend.
std::vector<std::array<int, 3>> surface_pixels(const Snapshot& s) {
  std::vector<std::array<int, 3>> out;
  for (int y = 0; y < s.image.height; ++y)
    for (int x = 0; x < s.image.width; ++x)
      if (!background(s.image, x, y) && !in_legend(s.info, x, y)) out.push_back(s.image.rgb(x, y));
  return out;
}

std::string sphere_file(const TempDir& dir) {
  const std::string shared = fires::test::shared_dir();
  if (!shared.empty()) return shared + "/meshes/sphere.obj";
  MESSAGE("../shared/meshes not found: an icosphere stands in for sphere.obj");
  const std::string path = dir / "sphere.off";
  fires::geometry::write_mesh(fires::geometry::make_icosphere(3, 0.7), path);
  return path;
}

}  // namespace

TEST_CASE("meshviz: --help, and bad usage is one sentence with exit 2") {
  const ToolRun help = meshviz({"--help"});
  CHECK(help.code == 0);
  CHECK(help.output.find("--snapshot") != std::string::npos);
  TempDir dir;
  fires::geometry::write_mesh(fires::geometry::make_icosphere(1), dir / "s.off");
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{dir / "s.off", "--mode", "bogus", "--snapshot", dir / "a.png"},
        {dir / "s.off", "--view", "front", "--snapshot", dir / "a.png"},
        {dir / "s.off", "--range", "3,1", "--snapshot", dir / "a.png"},
        {dir / "s.off", "--size", "0x10", "--snapshot", dir / "a.png"},
        {dir / "s.off", "--pick", "5000,2"},
        {dir / "s.off", "--snapshot", dir / "a.jpg"},
        {dir / "s.off", "--snapshot", dir / "missing/a.png"},
        {"--pick", "1,1"}}) {
    const ToolRun r = meshviz(args);
    CAPTURE(args[1]);
    CAPTURE(r.output);
    CHECK(r.code == 2);
    CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
    CHECK(r.output.rfind("meshviz: ", 0) == 0);
  }
  CHECK_FALSE(fs::exists(dir / "a.png"));
}

TEST_CASE("meshviz: a bad file in --snapshot or --pick is one sentence naming it, exit 2, no PNG") {
  TempDir in, out;
  const auto cases = fires::test::write_bad_mesh_inputs(in);
  const std::string shared = fires::test::shared_dir();
  for (const auto& bad : cases)
    for (const std::vector<std::string>& args : {std::vector<std::string>{bad.path, "--snapshot", out / "x.png"},
                                                 std::vector<std::string>{bad.path, "--pick", "10,10", "--json"}})
      fires::test::check_refused(meshviz(args), bad);
  CHECK(fs::is_empty(out.path()));
  // A scan's points that no face refers to are not a defect: bunny (1113 of them, open boundaries) is shown.
  if (!shared.empty()) {
    const ToolRun r = meshviz({shared + "/meshes/bunny.obj", "--snapshot", out / "bunny.png", "--size", "200x200"});
    CHECK(r.code == 0);
    CHECK(fs::exists(out / "bunny.png"));
  }
}

TEST_CASE(
    "mean-curvature snapshots: a sphere is one colour, with --range the legend's colour of H; bumpy-cube is not") {
  TempDir dir;
  const std::string sphere = sphere_file(dir);
  const fires::geometry::TriMesh mesh = fires::geometry::load_trimesh(sphere).mesh;
  // H = κ1 + κ2 = 2/R in the geometry library (the issue's "1/R" is the mean of κ1 and κ2:
  // docs/rendering.md); R from the vertices.
  double r = 0;
  Vector3d c = Vector3d::Zero();
  for (auto v : mesh.vertices()) c += fires::geometry::to_eigen(mesh.point(v));
  c /= static_cast<double>(mesh.n_vertices());
  for (auto v : mesh.vertices()) r += (fires::geometry::to_eigen(mesh.point(v)) - c).norm();
  r /= static_cast<double>(mesh.n_vertices());
  const double H = 2 / r;

  const Snapshot robust = snapshot(sphere, dir / "sphere-mean.png", {"--mode", "mean", "--size", "480x360"});
  CHECK(robust.info["range"]["constant"] == true);
  const auto pixels = surface_pixels(robust);
  REQUIRE(pixels.size() > 20000);
  const auto centre = legend_colour(robust, robust.info["range"]["median"].get<double>());
  int off = 0;
  for (const auto& p : pixels) off += channel_distance(p, centre) > 6;
  CHECK(off == 0);

  // Asymmetric range around H: the surface takes the colour the legend gives H.
  const std::string range = std::to_string(0.6 * H) + "," + std::to_string(2.0 * H);
  const Snapshot fixed =
      snapshot(sphere, dir / "sphere-range.png", {"--mode", "mean", "--size", "480x360", "--range", range});
  CHECK(fixed.info["range"]["fixed"] == true);
  const auto expected = legend_colour(fixed, H);
  const auto expected_map = fires::render::ColorMap::rainbow().at_8bit((H - 0.6 * H) / (1.4 * H));
  CHECK(channel_distance(expected, expected_map) <= 2);  // the bar is the map
  const auto fixed_pixels = surface_pixels(fixed);
  int near = 0;
  for (const auto& p : fixed_pixels) near += channel_distance(p, expected) <= 8;
  CHECK(near > 0.99 * static_cast<double>(fixed_pixels.size()));

  const std::string shared = fires::test::shared_dir();
  if (shared.empty()) {
    MESSAGE("bumpy-cube.obj skipped: ../shared/meshes not found");
    return;
  }
  const Snapshot bumpy =
      snapshot(shared + "/meshes/bumpy-cube.obj", dir / "bumpy-mean.png", {"--mode", "mean", "--size", "480x360"});
  CHECK(bumpy.info["range"]["constant"] == false);
  const auto bp = surface_pixels(bumpy);
  int blue = 0, red = 0, green = 0;
  std::set<int> distinct;
  for (const auto& p : bp) {
    distinct.insert(p[0] << 16 | p[1] << 8 | p[2]);
    blue += p[2] > 200 && p[0] < 60;
    red += p[0] > 200 && p[2] < 60 && p[1] < 120;
    green += p[1] > 200 && p[0] < 120 && p[2] < 120;
  }
  MESSAGE("bumpy-cube: " << distinct.size() << " distinct colours; blue " << blue << ", green " << green << ", red "
                         << red << " of " << bp.size());
  CHECK(distinct.size() > 200);
  CHECK(blue > 0.02 * static_cast<double>(bp.size()));
  CHECK(red > 0.02 * static_cast<double>(bp.size()));
}

TEST_CASE("wireframe snapshot of a quad cube: edge pixels where its 12 projected edges are, and only there") {
  TempDir dir;
  fires::test::write_file(dir / "cube.obj",
                          "v -1 -1 -1\nv 1 -1 -1\nv -1 1 -1\nv 1 1 -1\nv -1 -1 1\nv 1 -1 1\nv -1 1 1\nv 1 1 1\n"
                          "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n");
  const Snapshot s = snapshot(dir / "cube.obj", dir / "cube-wire.png", {"--mode", "wireframe", "--size", "400x400"});
  const int corners[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3},
                              {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  std::vector<std::pair<Vector2d, Vector2d>> edges;
  auto corner = [](int i) { return Vector3d(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1); };
  for (const auto& e : corners) edges.emplace_back(project(s.info, corner(e[0])), project(s.info, corner(e[1])));
  int lit = 0, stray = 0;
  for (int y = 0; y < s.image.height; ++y)
    for (int x = 0; x < s.image.width; ++x) {
      if (background(s.image, x, y)) continue;
      ++lit;
      double d = 1e9;
      for (const auto& [a, b] : edges) d = std::min(d, segment_distance({x + 0.5, y + 0.5}, a, b));
      stray += d > 1.0;
    }
  CHECK(lit > 1000);
  CHECK(stray == 0);
  for (const auto& [a, b] : edges)
    for (double t = 0.05; t <= 0.95; t += 0.05) {
      const Vector2d p = a + t * (b - a);
      bool found = false;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          found |= !background(s.image, static_cast<int>(p.x()) + dx, static_cast<int>(p.y()) + dy);
      CHECK_MESSAGE(found, "no edge pixel within 1 px of (" << p.x() << ", " << p.y() << ")");
    }
}

TEST_CASE("flat vs smooth snapshots of a coarse sphere: jumps on the projected facet edges (±1 px), none when smooth") {
  TempDir dir;
  const fires::geometry::TriMesh ico = fires::geometry::make_icosphere(1);
  fires::geometry::write_mesh(ico, dir / "ico.off");
  const Snapshot flat = snapshot(dir / "ico.off", dir / "ico-flat.png", {"--mode", "flat", "--size", "400x400"});
  const Snapshot smooth = snapshot(dir / "ico.off", dir / "ico-smooth.png", {"--mode", "smooth", "--size", "400x400"});
  std::vector<std::pair<Vector2d, Vector2d>> edges;
  for (auto e : ico.edges()) {
    const auto h = ico.halfedge_handle(e, 0);
    edges.emplace_back(project(flat.info, fires::geometry::to_eigen(ico.point(ico.from_vertex_handle(h)))),
                       project(flat.info, fires::geometry::to_eigen(ico.point(ico.to_vertex_handle(h)))));
  }
  auto grey = [](const fires::render::Image& im, int x, int y) {
    const auto c = im.rgb(x, y);
    return (c[0] + c[1] + c[2]) / 3;
  };
  auto interior = [&](int x, int y) {
    for (int dy = -2; dy <= 2; ++dy)
      for (int dx = -2; dx <= 2; ++dx)
        if (background(flat.image, x + dx, y + dy)) return false;
    return true;
  };
  const int threshold = 16;  // grey levels between neighbours (smooth shading changes ≤ ~12 per pixel)
  int jumps = 0, off_edge = 0, smooth_jumps = 0;
  for (int y = 0; y < 400; ++y)
    for (int x = 0; x < 400; ++x) {
      if (!interior(x, y)) continue;
      for (const auto& [qx, qy] : {std::pair{x + 1, y}, std::pair{x, y + 1}}) {
        if (!interior(qx, qy)) continue;
        if (std::abs(grey(flat.image, x, y) - grey(flat.image, qx, qy)) > threshold) {
          ++jumps;
          const Vector2d mid(0.5 * (x + qx) + 0.5, 0.5 * (y + qy) + 0.5);
          double d = 1e9;
          for (const auto& [a, b] : edges) d = std::min(d, segment_distance(mid, a, b));
          off_edge += d > 1.5;
        }
        smooth_jumps += std::abs(grey(smooth.image, x, y) - grey(smooth.image, qx, qy)) > threshold;
      }
    }
  MESSAGE("flat: " << jumps << " jumps, " << off_edge << " off the projected edges; smooth: " << smooth_jumps);
  CHECK(jumps > 500);
  CHECK(off_edge == 0);
  CHECK(smooth_jumps == 0);
}

TEST_CASE("top and side presets put the bounding box where the documented camera puts it") {
  TempDir dir;
  // A 2 × 1 × 0.5 box with a small cube off its +X/+Z corner (tells mirror images apart).
  std::string obj;
  auto box = [&](Vector3d lo, Vector3d hi, int base) {
    for (int i = 0; i < 8; ++i)
      obj += "v " + std::to_string(i & 1 ? hi.x() : lo.x()) + " " + std::to_string(i & 2 ? hi.y() : lo.y()) + " " +
             std::to_string(i & 4 ? hi.z() : lo.z()) + "\n";
    const int f[6][4] = {{1, 3, 4, 2}, {5, 6, 8, 7}, {1, 2, 6, 5}, {3, 7, 8, 4}, {1, 5, 7, 3}, {2, 4, 8, 6}};
    for (const auto& q : f)
      obj += "f " + std::to_string(q[0] + base) + " " + std::to_string(q[1] + base) + " " +
             std::to_string(q[2] + base) + " " + std::to_string(q[3] + base) + "\n";
  };
  box({0, 0, 0}, {2, 1, 0.5}, 0);
  box({2.2, 0, 0.7}, {2.4, 0.2, 0.9}, 8);
  fires::test::write_file(dir / "boxes.obj", obj);
  std::vector<Vector3d> points;
  for (int i = 0; i < 8; ++i) points.emplace_back(i & 1 ? 2 : 0, i & 2 ? 1 : 0, i & 4 ? 0.5 : 0);
  std::vector<Vector3d> marker;
  for (int i = 0; i < 8; ++i) marker.emplace_back(i & 1 ? 2.4 : 2.2, i & 2 ? 0.2 : 0, i & 4 ? 0.9 : 0.7);
  // The documented framing: centre of the box, radius to the farthest vertex, fov_y 45°.
  Vector3d lo(0, 0, 0), hi(2.4, 1, 0.9);
  const Vector3d centre = 0.5 * (lo + hi);
  double radius = 0;
  for (const auto& p : points) radius = std::max(radius, (p - centre).norm());
  for (const auto& p : marker) radius = std::max(radius, (p - centre).norm());
  const double W = 600, Hpx = 400, fov_y = M_PI / 4, aspect = W / Hpx;
  const double fov_x = 2 * std::atan(aspect * std::tan(fov_y / 2));
  const double distance = radius / std::sin(std::min(fov_x, fov_y) / 2);
  struct Preset {
    const char* name;
    Vector3d eye_dir, right, up;
  };
  for (const Preset& p :
       {Preset{"top", {0, 1, 0}, {1, 0, 0}, {0, 0, -1}}, Preset{"side", {1, 0, 0}, {0, 0, -1}, {0, 1, 0}}}) {
    CAPTURE(p.name);
    const Snapshot s = snapshot(dir / "boxes.obj", dir / (std::string("boxes-") + p.name + ".png"),
                                {"--view", p.name, "--size", "600x400", "--mode", "normals"});
    const Vector3d eye = centre + distance * p.eye_dir;
    Matrix4d view = Matrix4d::Identity();
    view.block<1, 3>(0, 0) = p.right.transpose();
    view.block<1, 3>(1, 0) = p.up.transpose();
    view.block<1, 3>(2, 0) = p.eye_dir.transpose();
    view.block<3, 1>(0, 3) = -view.block<3, 3>(0, 0) * eye;
    // 1e-6: the viewer frames the single-precision display copy of the vertices.
    CHECK((fires::render::view_params_from_json(s.info["camera"]).view - view).cwiseAbs().maxCoeff() < 1e-6);
    // Pixel box of the big box and of the marker, against their projections.
    auto projected_box = [&](const std::vector<Vector3d>& pts) {
      Eigen::AlignedBox2d b;
      for (const auto& q : pts) b.extend(project(s.info, q));
      return b;
    };
    const Eigen::AlignedBox2d big = projected_box(points), small = projected_box(marker);
    Eigen::AlignedBox2d seen_big, seen_small;
    for (int y = 0; y < s.image.height; ++y)
      for (int x = 0; x < s.image.width; ++x) {
        if (background(s.image, x, y)) continue;
        const Vector2d c(x + 0.5, y + 0.5);
        (small.exteriorDistance(c) < 3 && big.exteriorDistance(c) > 3 ? seen_small : seen_big).extend(c);
      }
    CAPTURE(big.min().transpose());
    CAPTURE(big.max().transpose());
    CAPTURE(seen_big.min().transpose());
    CAPTURE(seen_big.max().transpose());
    CHECK((seen_big.min() - big.min()).cwiseAbs().maxCoeff() < 1.5);
    CHECK((seen_big.max() - big.max()).cwiseAbs().maxCoeff() < 1.5);
    REQUIRE_FALSE(seen_small.isEmpty());
    CHECK((seen_small.center() - small.center()).norm() < 2);
    // Orientation a user sees: top — the marker (+X, +Z) at the right and the bottom; side —
    // the marker (−X of nothing, +Z) at the left, the box's top (+Y) at the top.
    if (std::string(p.name) == "top") {
      CHECK(seen_small.center().x() > seen_big.center().x());
      CHECK(seen_small.center().y() > seen_big.center().y());
    } else {
      CHECK(seen_small.center().x() < seen_big.center().x());
      CHECK(seen_small.center().y() > seen_big.center().y());
    }
  }
}

TEST_CASE("meshviz --pick at the projected pixel of a vertex returns it, the library's curvatures and Laplacian row") {
  TempDir dir;
  std::vector<std::string> files;
  fires::geometry::write_mesh(fires::geometry::make_torus(1.0, 0.4, 48, 24), dir / "torus.off");
  files.push_back(dir / "torus.off");
  const std::string shared = fires::test::shared_dir();
  if (!shared.empty())
    files.push_back(shared + "/meshes/bumpy-cube.obj");
  else
    MESSAGE("bumpy-cube.obj skipped: ../shared/meshes not found");
  for (const std::string& file : files) {
    CAPTURE(file);
    const fires::geometry::TriMesh mesh = fires::geometry::load_trimesh(file).mesh;
    const Eigen::VectorXd H = fires::geometry::mean_curvature(mesh);
    const Eigen::VectorXd K = fires::geometry::gaussian_curvature(mesh);
    const Eigen::SparseMatrix<double, Eigen::RowMajor> L = fires::geometry::laplacian(mesh).matrix();
    const fires::geometry::VertexGradient W = fires::geometry::vertex_gradient(mesh);
    const Eigen::SparseMatrix<double, Eigen::RowMajor> Wx = W.Wx;
    // The view the picks use: from a snapshot of the same size (the same camera).
    const Snapshot s = snapshot(file, dir / "pick-view.png", {"--size", "800x600"});
    const Vector3d eye = fires::render::view_params_from_json(s.info["camera"]).eye;
    const fires::geometry::Coordinates normals = fires::geometry::vertex_normals(mesh);
    int checked = 0, occluded = 0;
    for (std::size_t i = 0; i < mesh.n_vertices() && checked < 4; i += 97) {
      const Vector3d p = fires::geometry::to_eigen(mesh.point(mesh.vertex_handle(static_cast<int>(i))));
      if (normals.row(static_cast<Eigen::Index>(i)).dot((eye - p).normalized()) < 0.6) continue;
      const Vector2d px = project(s.info, p);
      char at[64];
      std::snprintf(at, sizeof at, "%.6f,%.6f", px.x(), px.y());
      const ToolRun r = meshviz({file, "--pick", at, "--size", "800x600", "--json"});
      REQUIRE(r.code == 0);
      const json pick = last_json_line(r.output)["pick"];
      REQUIRE(pick["hit"] == true);
      const int v = pick["vertex"];
      if (v != static_cast<int>(i)) {
        // Another part of the surface in front (the torus' far side seen through the hole cannot be).
        CHECK(pick["distance"].get<double>() < (eye - p).norm() - 1e-6);
        ++occluded;
        continue;
      }
      ++checked;
      CHECK(pick["mean_curvature"].get<double>() == H[v]);
      CHECK(pick["gaussian_curvature"].get<double>() == K[v]);
      // The Laplacian row printed is the row the library assembles, entry by entry.
      std::vector<std::pair<int, double>> expected;
      for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(L, v); it; ++it)
        expected.emplace_back(static_cast<int>(it.col()), it.value());
      const json& entries = pick["laplacian_row"]["entries"];
      REQUIRE(entries.size() == expected.size());
      for (std::size_t k = 0; k < expected.size(); ++k) {
        CHECK(entries[k][0].get<int>() == expected[k].first);
        CHECK(entries[k][1].get<double>() == expected[k].second);
      }
      std::size_t gx = 0;
      for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(Wx, v); it; ++it, ++gx) {
        REQUIRE(gx < pick["gradient_rows"]["x"].size());
        CHECK(pick["gradient_rows"]["x"][gx][1].get<double>() == it.value());
      }
      CHECK(gx == pick["gradient_rows"]["x"].size());
      std::vector<int> ring;
      for (auto n : mesh.vv_range(mesh.vertex_handle(v))) ring.push_back(n.idx());
      std::sort(ring.begin(), ring.end());
      CHECK(pick["neighbours"]["vertices"].get<std::vector<int>>() == ring);
      CHECK(pick["operator"]["norm"].get<double>() == doctest::Approx(std::abs(H[v])).epsilon(1e-9));
    }
    MESSAGE(file << ": " << checked << " vertices picked back, " << occluded << " hidden");
    CHECK(checked >= 4);
  }
  // Human output and a miss.
  const ToolRun text = meshviz({dir / "torus.off", "--pick", "400,300", "--size", "800x600"});
  CHECK(text.code == 0);
  const ToolRun miss = meshviz({dir / "torus.off", "--pick", "1,1", "--size", "800x600", "--json"});
  CHECK(miss.code == 0);
  CHECK(last_json_line(miss.output)["pick"]["hit"] == false);
}
