// The renderer under a real OpenGL context (EGL, Mesa llvmpipe, no display): images judged by
// properties of their pixels. Set FIRES_RENDER_TEST_OUT=DIR to keep the PNGs for a look.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <imgui.h>

#include "fires/geometry/mesh_io.hpp"
#include "fires/geometry/mesh_validation.hpp"
#include "fires/geometry/primitives.hpp"
#include "fires/render/context.hpp"
#include "fires/render/gl.hpp"
#include "fires/render/mesh_fields.hpp"
#include "fires/render/overlay.hpp"
#include "fires/render/renderer.hpp"
#include "fires/test/support.hpp"

using namespace fires::render;
namespace fs = std::filesystem;

namespace {

HeadlessContext& context() {
  static HeadlessContext c;
  return c;
}

void keep(const Image& image, const std::string& name) {
  if (const char* dir = std::getenv("FIRES_RENDER_TEST_OUT")) write_png(image, std::string(dir) + "/" + name);
}

struct Shot {
  Image image;
  ViewParams view;
};

Shot shoot(const Scene& scene, const RenderOptions& options, Camera camera, int w, int h) {
  context().make_current();
  static Renderer renderer;
  Framebuffer target(w, h);
  target.bind();
  const ViewParams view = camera.view(w, h);
  renderer.render(scene, view, options);
  return {target.read(), view};
}

int grey(const Image& im, int x, int y) {
  const auto c = im.rgb(x, y);
  return (c[0] + c[1] + c[2]) / 3;
}

bool is_background(const Image& im, int x, int y, const Color& bg) {
  const auto c = im.rgb(x, y);
  return std::abs(c[0] - std::lround(bg.r * 255)) <= 1 && std::abs(c[1] - std::lround(bg.g * 255)) <= 1 &&
         std::abs(c[2] - std::lround(bg.b * 255)) <= 1;
}

double segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

std::shared_ptr<MeshData> quad_cube() {
  auto m = std::make_shared<MeshData>();
  for (int i = 0; i < 8; ++i) m->positions.emplace_back(i & 1 ? 1.f : -1.f, i & 2 ? 1.f : -1.f, i & 4 ? 1.f : -1.f);
  // outward quads
  m->add_face({0, 2, 3, 1});
  m->add_face({4, 5, 7, 6});
  m->add_face({0, 1, 5, 4});
  m->add_face({2, 6, 7, 3});
  m->add_face({0, 4, 6, 2});
  m->add_face({1, 3, 7, 5});
  return m;
}

Camera three_quarter_camera(const Sphere& b) {
  Camera c;
  c.yaw = 0.6;
  c.pitch = 0.45;
  c.fit(b);
  return c;
}

}  // namespace

TEST_CASE("a headless OpenGL 3.3 core context exists without any display") {
  const char* display = std::getenv("DISPLAY");
  CAPTURE(display ? display : "(none)");
  context().make_current();
  const std::string gl = gl_description();
  MESSAGE("headless context: EGL " << context().platform() << ", " << gl);
  CHECK(gl.find("Core") != std::string::npos);
}

TEST_CASE("framebuffer rows come back top first and the background fills an empty scene") {
  Scene scene;
  auto tri = std::make_shared<MeshData>();
  // A triangle in the upper half of the view only.
  tri->positions = {{-1, 0.2f, 0}, {1, 0.2f, 0}, {0, 1, 0}};
  tri->add_face({0, 1, 2});
  scene.set_mesh("t", tri);
  Camera c;
  c.yaw = c.pitch = 0;
  c.target = Eigen::Vector3d::Zero();
  c.distance = 3;
  c.scene_radius = 1.5;
  RenderOptions o;
  const Shot s = shoot(scene, o, c, 64, 64);
  CHECK(is_background(s.image, 32, 60, o.background));        // bottom: empty
  CHECK_FALSE(is_background(s.image, 32, 20, o.background));  // top: the triangle
}

TEST_CASE("wireframe: edge pixels lie on the projected edges of a quad cube, and every edge is drawn") {
  Scene scene;
  auto cube = quad_cube();
  scene.set_mesh("cube", cube);
  RenderOptions o;
  o.mode = RenderMode::Wireframe;
  const Shot s = shoot(scene, o, three_quarter_camera(cube->bounding_sphere()), 320, 320);
  keep(s.image, "wireframe-cube.png");
  const std::vector<std::uint32_t> edges = cube->edges();
  REQUIRE(edges.size() == 24);  // 12 edges, no diagonals of the quads
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> projected;
  for (std::size_t e = 0; e < edges.size(); e += 2)
    projected.emplace_back(s.view.project(cube->positions[edges[e]].cast<double>()).head<2>(),
                           s.view.project(cube->positions[edges[e + 1]].cast<double>()).head<2>());
  int lit = 0, stray = 0;
  for (int y = 0; y < s.image.height; ++y)
    for (int x = 0; x < s.image.width; ++x) {
      if (is_background(s.image, x, y, o.background)) continue;
      ++lit;
      double d = 1e9;
      for (const auto& [a, b] : projected) d = std::min(d, segment_distance({x + 0.5, y + 0.5}, a, b));
      if (d > 1.0) ++stray;
    }
  CHECK(lit > 500);
  CHECK(stray == 0);
  // Along every edge (away from its ends), a lit pixel within 1 px of each sample.
  for (const auto& [a, b] : projected) {
    for (double t = 0.1; t <= 0.9; t += 0.05) {
      const Eigen::Vector2d p = a + t * (b - a);
      bool found = false;
      for (int dy = -1; dy <= 1 && !found; ++dy)
        for (int dx = -1; dx <= 1 && !found; ++dx) {
          const int x = static_cast<int>(std::floor(p.x())) + dx, y = static_cast<int>(std::floor(p.y())) + dy;
          found = !is_background(s.image, x, y, o.background);
        }
      CHECK_MESSAGE(found, "no edge pixel near (" << p.x() << ", " << p.y() << ")");
    }
  }
}

TEST_CASE("flat vs smooth on a coarse sphere: intensity jumps only on projected facet edges, none when smooth") {
  Scene scene;
  const auto sphere = std::make_shared<MeshData>(mesh_data(fires::geometry::make_icosphere(1)));
  scene.set_mesh("sphere", sphere);
  const Camera camera = three_quarter_camera(sphere->bounding_sphere());
  RenderOptions o;
  o.mode = RenderMode::Flat;
  const Shot flat = shoot(scene, o, camera, 400, 400);
  o.mode = RenderMode::Smooth;
  const Shot smooth = shoot(scene, o, camera, 400, 400);
  keep(flat.image, "flat-icosphere.png");
  keep(smooth.image, "smooth-icosphere.png");
  // Projected front-facing edges.
  const auto edges = sphere->edges();
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> projected;
  for (std::size_t e = 0; e < edges.size(); e += 2)
    projected.emplace_back(flat.view.project(sphere->positions[edges[e]].cast<double>()).head<2>(),
                           flat.view.project(sphere->positions[edges[e + 1]].cast<double>()).head<2>());
  // A pixel is interior when no pixel within 2 px is background (the silhouette is not a jump).
  auto interior = [&](const Image& im, int x, int y) {
    for (int dy = -2; dy <= 2; ++dy)
      for (int dx = -2; dx <= 2; ++dx)
        if (is_background(im, x + dx, y + dy, o.background)) return false;
    return true;
  };
  // A jump: neighbouring pixels more than 16 grey levels apart. Smooth shading changes by at most
  // ~12 levels per pixel (near the silhouette); facets of the 80-face sphere differ by 20-90.
  const int threshold = 16;
  int flat_jumps = 0, off_edge = 0, smooth_jumps = 0, interior_pixels = 0;
  for (int y = 3; y < 397; ++y)
    for (int x = 3; x < 396; ++x) {
      if (!interior(flat.image, x, y)) continue;
      ++interior_pixels;
      for (const auto& [qx, qy] : {std::pair{x + 1, y}, std::pair{x, y + 1}}) {
        if (!interior(flat.image, qx, qy)) continue;
        if (std::abs(grey(flat.image, x, y) - grey(flat.image, qx, qy)) > threshold) {
          ++flat_jumps;
          double d = 1e9;
          const Eigen::Vector2d mid(0.5 * (x + qx) + 0.5, 0.5 * (y + qy) + 0.5);
          for (const auto& [a, b] : projected) d = std::min(d, segment_distance(mid, a, b));
          if (d > 1.5) ++off_edge;  // ±1 px around the edge, measured between the two pixel centres
        }
        if (std::abs(grey(smooth.image, x, y) - grey(smooth.image, qx, qy)) > threshold) ++smooth_jumps;
      }
    }
  MESSAGE("interior pixels " << interior_pixels << ", flat jumps " << flat_jumps << " (" << off_edge
                             << " off an edge), smooth jumps " << smooth_jumps);
  CHECK(interior_pixels > 50000);
  CHECK(flat_jumps > 500);
  CHECK(off_edge == 0);
  CHECK(smooth_jumps == 0);
}

TEST_CASE("false colours: a constant field is one colour; a fixed range gives the map's colour of the value") {
  Scene scene;
  const fires::geometry::TriMesh ico = fires::geometry::make_icosphere(3, 0.5);
  auto sphere = std::make_shared<MeshData>(mesh_data(ico));
  add_app_a_fields(*sphere, ico);
  scene.set_mesh("sphere", sphere);
  Camera camera;
  camera.fit(sphere->bounding_sphere());
  RenderOptions o;
  o.mode = RenderMode::MeanCurvature;
  context().make_current();
  Renderer renderer;
  const auto range = renderer.scalar_range(scene, "sphere", o);
  REQUIRE(range);
  CHECK(range->constant);  // H = 2/R = 4 up to discretisation
  const Shot robust = shoot(scene, o, camera, 200, 200);
  keep(robust.image, "mean-icosphere.png");
  const auto centre = ColorMap::rainbow().at_8bit(0.5);
  int drawn = 0, off = 0;
  for (int y = 0; y < 200; ++y)
    for (int x = 0; x < 200; ++x) {
      if (is_background(robust.image, x, y, o.background)) continue;
      ++drawn;
      const auto c = robust.image.rgb(x, y);
      if (std::abs(c[0] - centre[0]) > 4 || std::abs(c[1] - centre[1]) > 4 || std::abs(c[2] - centre[2]) > 4) ++off;
    }
  CHECK(drawn > 10000);
  CHECK(off == 0);
  // Fixed range [3, 8]: H = 4 sits at t = 0.2 (between blue and cyan).
  o.fixed_range = fixed_range(3, 8);
  const Shot fixed = shoot(scene, o, camera, 200, 200);
  const auto expected = ColorMap::rainbow().at_8bit(o.fixed_range->fraction(4.0));
  const auto c = fixed.image.rgb(100, 100);
  CAPTURE(c[0]);
  CAPTURE(c[1]);
  CAPTURE(c[2]);
  CHECK(std::abs(c[0] - expected[0]) <= 2);
  CHECK(std::abs(c[1] - expected[1]) <= 2);
  CHECK(std::abs(c[2] - expected[2]) <= 2);
}

// Colours of a field drawn in `mode` over the mesh's pixels: how many pixels are drawn, and how many
// are further than 4 levels from the map's centre colour.
std::pair<int, int> off_centre_pixels(const Shot& shot, const Color& background) {
  const auto centre = ColorMap::rainbow().at_8bit(0.5);
  int drawn = 0, off = 0;
  for (int y = 0; y < shot.image.height; ++y)
    for (int x = 0; x < shot.image.width; ++x) {
      if (is_background(shot.image, x, y, background)) continue;
      ++drawn;
      const auto c = shot.image.rgb(x, y);
      if (std::abs(c[0] - centre[0]) > 4 || std::abs(c[1] - centre[1]) > 4 || std::abs(c[2] - centre[2]) > 4) ++off;
    }
  return {drawn, off};
}

TEST_CASE("curvature colour rule: boundary vertices leave the range; a flat square and a sphere cap are one colour") {
  namespace g = fires::geometry;
  RenderOptions o;
  o.mode = RenderMode::MeanCurvature;
  context().make_current();
  Renderer renderer;
  const auto draw = [&](const g::TriMesh& mesh, const std::string& png) {
    auto data = std::make_shared<MeshData>(mesh_data(mesh));
    add_app_a_fields(*data, mesh);
    Scene scene;
    scene.set_mesh(png, data);  // shoot()'s renderer keeps meshes by name: one name per mesh
    Camera camera;
    camera.fit(data->bounding_sphere());
    const auto range = renderer.scalar_range(scene, png, o);
    const Shot shot = shoot(scene, o, camera, 240, 240);
    keep(shot.image, png);
    return std::tuple{data, *range, shot};
  };
  SUBCASE("a flat 1 m square: H is rounding noise inside and large on the boundary") {
    const auto [data, range, shot] = draw(g::make_grid(16, 16, 1.0, 1.0), "mean-flat-square.png");
    const auto& h = data->fields.at(ScalarField::MeanCurvature);
    float largest = 0;
    for (const float x : h) largest = std::max(largest, std::abs(x));
    CHECK(largest > 10);  // the boundary's, at 16 × 16 vertices
    CHECK(std::count(data->boundary.begin(), data->boundary.end(), 1) == 4 * 15);
    CAPTURE(range.lo);
    CAPTURE(range.hi);
    CHECK(range.constant);
    CHECK(std::abs(range.lo) < 1e-5);  // ≈ 0: ε = 1e-6 / R around a median of ~0
    CHECK(std::abs(range.hi) < 1e-5);
    const auto [drawn, off] = off_centre_pixels(shot, o.background);
    CHECK(drawn > 15000);
    CHECK(off == 0);
  }
  SUBCASE("an open cap of a sphere (R = 0.5): H = 4 inside, one colour; its boundary would not be") {
    const g::TriMesh ico = g::make_icosphere(3, 0.5);
    g::PolygonSoup soup;
    std::vector<int> index(ico.n_vertices(), -1);
    for (const auto f : ico.faces()) {
      std::vector<int> face;
      bool keep_face = true;
      for (const auto v : ico.fv_range(f)) keep_face = keep_face && ico.point(v)[2] > 0.1;
      if (!keep_face) continue;
      for (const auto v : ico.fv_range(f)) {
        if (index[v.idx()] < 0) {
          index[v.idx()] = static_cast<int>(soup.points.size());
          soup.points.push_back(ico.point(v));
        }
        face.push_back(index[v.idx()]);
      }
      soup.faces.push_back(face);
    }
    const auto [data, range, shot] = draw(g::build_trimesh(soup, "cap"), "mean-sphere-cap.png");
    CHECK(std::count(data->boundary.begin(), data->boundary.end(), 1) > 10);
    CAPTURE(range.median);
    CHECK(range.constant);
    CHECK(range.median == doctest::Approx(4.0).epsilon(0.05));
    const auto [drawn, off] = off_centre_pixels(shot, o.background);
    CHECK(drawn > 10000);
    CHECK(off == 0);
    // Over every vertex, as before this rule, the boundary's values would spread the range.
    const ScalarRange all = robust_range(data->fields.at(ScalarField::MeanCurvature));
    CHECK(!all.constant);
  }
  SUBCASE("bumpy-cube (closed, no boundary flags) is not one colour") {
    const std::string shared = fires::test::shared_dir();
    if (shared.empty() || !fs::exists(shared + "/meshes/bumpy-cube.obj")) {
      MESSAGE("bumpy-cube.obj skipped: ../shared/meshes not found");
      return;
    }
    const g::TriMesh bumpy = g::build_trimesh(g::read_polygon_soup(shared + "/meshes/bumpy-cube.obj"), "bumpy-cube");
    const auto [data, range, shot] = draw(bumpy, "mean-bumpy-cube.png");
    CHECK(data->boundary.empty());
    CHECK(!range.constant);
    const auto [drawn, off] = off_centre_pixels(shot, o.background);
    CHECK(drawn > 10000);
    CHECK(off > drawn / 4);
  }
}

TEST_CASE("normals mode shows (n + 1)/2; polylines, points, pen and frames land where they should") {
  Scene scene;
  auto plane = std::make_shared<MeshData>();
  plane->positions = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  plane->add_face({0, 1, 2, 3});
  scene.set_mesh("plane", plane);
  Camera camera;
  camera.yaw = camera.pitch = 0;
  camera.fit(plane->bounding_sphere());
  RenderOptions o;
  o.mode = RenderMode::Normals;
  Shot s = shoot(scene, o, camera, 100, 100);
  const auto c = s.image.rgb(50, 50);
  CHECK(std::abs(c[0] - 128) <= 1);
  CHECK(std::abs(c[1] - 128) <= 1);
  CHECK(c[2] == 255);

  // A red polyline across, a yellow point, over nothing else.
  scene.remove("plane");
  auto lines = std::make_shared<PolylineSet>();
  lines->lines.push_back({7, {{-1, 0, 0}, {1, 0, 0}}, {1, 0, 0, 1}, false});
  scene.set_polylines("curves", lines);
  auto pts = std::make_shared<PointSet>();
  pts->positions = {{0, 0.5f, 0}};
  pts->color = {1, 1, 0, 1};
  pts->size_px = 7;
  scene.set_points("points", pts);
  // A 4×2 grey frame in the top-left quarter, one marker.
  auto frame = std::make_shared<FrameImage>();
  frame->width = 4;
  frame->height = 2;
  frame->channels = 1;
  frame->pixels = {200, 200, 200, 200, 200, 200, 200, 200};
  frame->x = 0;
  frame->y = 0;
  frame->w = 0.25f;
  frame->h = 0.25f;
  scene.set_frame("left", frame);
  Camera c2;
  c2.yaw = c2.pitch = 0;
  c2.fit(plane->bounding_sphere());
  s = shoot(scene, o, c2, 200, 200);
  keep(s.image, "lines-points-frame.png");
  const Eigen::Vector3d on_line = s.view.project({0.3, 0, 0});
  auto red = s.image.rgb(static_cast<int>(on_line.x()), static_cast<int>(on_line.y()));
  CHECK(red[0] == 255);
  CHECK(red[1] == 0);
  const Eigen::Vector3d dot = s.view.project({0, 0.5, 0});
  auto yellow = s.image.rgb(static_cast<int>(dot.x()), static_cast<int>(dot.y()));
  CHECK(yellow[0] == 255);
  CHECK(yellow[1] == 255);
  CHECK(yellow[2] == 0);
  auto f = s.image.rgb(25, 25);
  CHECK(f[0] == 200);
  CHECK(f[2] == 200);
}

TEST_CASE("a polyline set on top is drawn over nearer lines and behind a surface; others are hidden there") {
  Scene scene;
  auto plane = std::make_shared<MeshData>();
  plane->positions = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  plane->add_face({0, 1, 2, 3});
  scene.set_mesh("plane", plane);
  // Both lines lie behind the plane (the front camera looks along −z); a green one in front at y = 0.
  auto behind = std::make_shared<PolylineSet>();
  behind->lines.push_back({1, {{-1, 0.5f, -0.2f}, {1, 0.5f, -0.2f}}, {1, 0, 0, 1}, false});
  auto hidden = std::make_shared<PolylineSet>();
  hidden->lines.push_back({2, {{-1, -0.5f, -0.2f}, {1, -0.5f, -0.2f}}, {0, 0, 1, 1}, false});
  auto front = std::make_shared<PolylineSet>();
  front->lines.push_back({3, {{-1, 0, 0.3f}, {1, 0, 0.3f}}, {0, 1, 0, 1}, false});
  behind->on_top = true;
  auto crossing = std::make_shared<PolylineSet>(*behind);
  crossing->lines[0].points = {{0, -1, -0.3f}, {0, 1, -0.3f}};  // crosses the green line, behind it
  scene.set_polylines("a-top", behind);
  scene.set_polylines("b-top", crossing);
  scene.set_polylines("hidden", hidden);
  scene.set_polylines("z-front", front);
  Camera camera;
  camera.yaw = camera.pitch = 0;
  camera.fit(plane->bounding_sphere());
  Shot s = shoot(scene, RenderOptions{}, camera, 200, 200);
  keep(s.image, "on-top.png");
  const auto at = [&](double x, double y, double z) {
    const Eigen::Vector3d p = s.view.project({x, y, z});
    return s.image.rgb(static_cast<int>(p.x()), static_cast<int>(p.y()));
  };
  CHECK(at(0.3, 0.5, -0.2) == std::array<int, 3>{255, 0, 0});   // on top: seen through the plane
  CHECK(at(0.3, -0.5, -0.2) != std::array<int, 3>{0, 0, 255});  // not on top: hidden by the plane
  CHECK(at(0, 0, -0.3) == std::array<int, 3>{255, 0, 0});       // on top of the nearer green line too
  CHECK(at(0.5, 0, 0.3) == std::array<int, 3>{0, 255, 0});
}

TEST_CASE("the legend bar's rows have the colour map's colours of their values") {
  context().make_current();
  Framebuffer target(300, 200);
  target.bind();
  glClearColor(0, 0, 0, 1);
  glClear(GL_COLOR_BUFFER_BIT);
  ImGuiOverlay overlay;
  const LegendLayout layout = legend_layout(300, 200);
  const ScalarRange range = fixed_range(-2, 6);
  ImDrawList* list = overlay.begin(300, 200);
  draw_legend(list, layout, ColorMap::rainbow(), range, "H");
  overlay.end();
  const Image im = target.read();
  keep(im, "legend.png");
  for (int row = 0; row < static_cast<int>(layout.h); row += 7) {
    const double v = legend_value_at_row(layout, range, row);
    const auto expected = ColorMap::rainbow().at_8bit(range.fraction(v));
    const auto c = im.rgb(static_cast<int>(layout.x + layout.w / 2), static_cast<int>(layout.y) + row);
    CAPTURE(row);
    CHECK(std::abs(c[0] - expected[0]) <= 1);
    CHECK(std::abs(c[1] - expected[1]) <= 1);
    CHECK(std::abs(c[2] - expected[2]) <= 1);
  }
}

TEST_CASE("status lines are drawn in their box at the top-left, nothing elsewhere") {
  context().make_current();
  Framebuffer target(320, 200);
  target.bind();
  glClearColor(0, 0, 0, 1);
  glClear(GL_COLOR_BUFFER_BIT);
  ImGuiOverlay overlay;
  const LegendLayout box = draw_status(overlay.begin(320, 200), {"tool: Hole", "diagnostic: curve 12 too short"});
  overlay.end();
  const Image im = target.read();
  keep(im, "status.png");
  int text = 0, outside = 0;
  for (int y = 0; y < 200; ++y)
    for (int x = 0; x < 320; ++x) {
      const bool lit = im.rgb(x, y)[0] > 128;
      const bool inside = x >= box.x && x < box.x + box.w && y >= box.y && y < box.y + box.h;
      text += lit && inside;
      outside += lit && !inside;
    }
  CHECK(box.w > 100);
  CHECK(text > 100);
  CHECK(outside == 0);
}

TEST_CASE("PNG files are written whole through a temporary file, and a bad folder is one clear error") {
  fires::test::TempDir dir;
  Image im(3, 2);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x) {
      auto* p = im.pixel(x, y);
      p[0] = static_cast<std::uint8_t>(40 * x);
      p[1] = static_cast<std::uint8_t>(100 * y);
      p[2] = 7;
      p[3] = 255;
    }
  write_png(im, dir / "a.png");
  const Image back = read_png(dir / "a.png");
  CHECK(back.width == 3);
  CHECK(back.height == 2);
  CHECK(back.rgba == im.rgba);
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) (void)e, ++files;
  CHECK(files == 1);  // no temporary left behind
  CHECK_THROWS_AS(write_png(im, dir / "missing/a.png"), ImageFileError);
  CHECK_THROWS_AS(read_png(dir / "none.png"), ImageFileError);
  CHECK_THROWS_AS(encode_png(Image{}), ImageFileError);
}

TEST_CASE("the fast PNG encoder is lossless: every channel of a noisy view, alpha too, comes back") {
  fires::test::TempDir dir;
  Image im(961, 37);  // an odd width: rows are not a multiple of any word size
  std::uint32_t state = 12345;
  for (auto& byte : im.rgba) {
    state = state * 1664525u + 1013904223u;  // a linear congruential sequence: noise no filter predicts
    byte = static_cast<std::uint8_t>(state >> 24);
  }
  const std::vector<std::uint8_t> bytes = encode_png(im, "noise.png");
  REQUIRE(bytes.size() > 8);
  CHECK(bytes[1] == 'P');
  CHECK(bytes[2] == 'N');
  CHECK(bytes[3] == 'G');
  write_file_atomically(bytes, dir / "noise.png");
  CHECK(read_png(dir / "noise.png").rgba == im.rgba);
}
