// The renderer node's stage, headless (EGL): keep-last state and bounded events with their
// counts, every finished curve in the image (sharp blue, others red), network colours, a PNG per
// surface revision and at the end from the throttled render thread, and navigation by the pen's
// view matrix.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "fires/render/camera.hpp"
#include "fires/render/image.hpp"
#include "fires/render/pen_navigation.hpp"
#include "fires/render/view_json.hpp"
#include "fires/renderer/live_view.hpp"
#include "fires/test/support.hpp"

using namespace fires;
using namespace fires::renderer;
namespace fs = std::filesystem;

namespace {

Params small(const std::string& dir) {
  Params p;
  p.out_dir = dir;
  p.width = 320;
  p.height = 240;
  return p;
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream f(path);
  return nlohmann::json::parse(f);
}

bool reddish(const std::array<int, 3>& c) { return c[0] > 150 && c[1] < 100 && c[2] < 100; }
bool bluish(const std::array<int, 3>& c) { return c[2] > 150 && c[0] < 100; }

/// Fraction of the points whose projection has a pixel of the predicate within 1 px.
template <class Pred>
double covered(const render::Image& im, const render::ViewParams& v, const nlohmann::json& box,
               const std::vector<Eigen::Vector3d>& pts, Pred pred) {
  int hit = 0, n = 0;
  for (const auto& q : pts) {
    const Eigen::Vector3d px = v.project(q);
    const int x = static_cast<int>(std::floor(px.x())), y = static_cast<int>(std::floor(px.y()));
    if (x < 2 || y < 2 || x >= im.width - 2 || y >= im.height - 2) continue;
    // Under the status text box (x, y, w, h): hidden by design, not counted.
    const double bx = box[0], by = box[1], bw = box[2], bh = box[3];
    if (px.x() >= bx - 2 && px.x() < bx + bw + 2 && px.y() >= by - 2 && px.y() < by + bh + 2) continue;
    ++n;
    bool found = false;
    for (int dy = -1; dy <= 1 && !found; ++dy)
      for (int dx = -1; dx <= 1 && !found; ++dx) found = pred(im.rgb(x + dx, y + dy));
    hit += found;
  }
  return n == 0 ? 0.0 : double(hit) / n;
}

std::vector<Eigen::Vector3d> arc(double z, double r, double phase) {
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i <= 60; ++i) {
    const double a = phase + i * 0.03;
    pts.emplace_back(r * std::cos(a), r * std::sin(a), z);
  }
  return pts;
}

// A UV sphere of radius r at (0, 0, 0.6).
Surface sphere(std::uint64_t revision, double r) {
  Surface s;
  s.revision = revision;
  const int n = 24, m = 12;
  s.vertices.emplace_back(0, 0, 0.6 + r);
  for (int i = 1; i < m; ++i)
    for (int j = 0; j < n; ++j) {
      const double t = M_PI * i / m, f = 2 * M_PI * j / n;
      s.vertices.emplace_back(r * std::sin(t) * std::cos(f), r * std::sin(t) * std::sin(f), 0.6 + r * std::cos(t));
    }
  s.vertices.emplace_back(0, 0, 0.6 - r);
  const auto ring = [&](int i, int j) { return static_cast<std::uint32_t>(1 + (i - 1) * n + (j % n)); };
  const auto last = static_cast<std::uint32_t>(s.vertices.size() - 1);
  for (int j = 0; j < n; ++j) {
    s.triangles.insert(s.triangles.end(), {0, ring(1, j), ring(1, j + 1)});
    s.triangles.insert(s.triangles.end(), {last, ring(m - 1, j + 1), ring(m - 1, j)});
    for (int i = 1; i + 1 < m; ++i) {
      s.triangles.insert(s.triangles.end(), {ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
      s.triangles.insert(s.triangles.end(), {ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
    }
  }
  return s;
}

}  // namespace

TEST_CASE("bad parameters are one sentence naming the parameter") {
  Params p;
  p.fps = 0;
  CHECK_THROWS_WITH_AS(p.validate(), doctest::Contains("fps"), std::invalid_argument);
  p = Params{};
  p.view = "sideways";
  CHECK_THROWS_WITH_AS(LiveView{p}, doctest::Contains("sideways"), std::invalid_argument);
}

TEST_CASE("a script is parsed whole at construction: each bad step is one sentence naming it") {
  const auto steps = parse_script({"wait:0.5", "wait_network:3", "click:Apply sharpness", "click_network:0"});
  REQUIRE(steps.size() == 4);
  CHECK(steps[0].kind == ScriptStep::Kind::Wait);
  CHECK(steps[0].seconds == 0.5);
  CHECK(steps[1].kind == ScriptStep::Kind::WaitNetwork);
  CHECK(steps[1].number == 3);
  CHECK(steps[2].kind == ScriptStep::Kind::Click);
  CHECK(steps[2].label == "Apply sharpness");
  CHECK(steps[3].kind == ScriptStep::Kind::ClickNetwork);
  for (const std::string bad :
       {"wait", "wait:-1", "wait:soon", "wait_network:1.5", "click:", "click_network:x", "press:Undo"}) {
    CAPTURE(bad);
    Params p;
    p.script = {"wait:0", bad};
    CHECK_THROWS_WITH_AS(p.validate(), doctest::Contains(("script: step '" + bad + "'").c_str()),
                         std::invalid_argument);
  }
}

TEST_CASE("state is keep-last and counted as skipped; events are queued up to the capacity, the rest counted") {
  test::TempDir dir;
  Params p = small(dir.path());
  p.event_capacity = 4;
  LiveView view(p);
  for (int i = 0; i < 1000; ++i) view.post_pose({0.001 * i, 0, 0.6}, {0, -1, 0}, i * 10'000'000LL);
  int accepted = 0;
  for (int i = 0; i < 6; ++i) accepted += view.push_curve({std::uint64_t(i), arc(0.6, 0.05, i), false, false});
  CHECK(accepted == 4);
  Counts c = view.counts();
  CHECK(c.events == 4);
  CHECK(c.events_dropped == 2);
  CHECK(c.skipped >= 3 * 999);  // pen, trail and navigation pose: all but the last of each replaced
  view.render_once();
  c = view.counts();
  CHECK(c.curves_shown == 4);
  CHECK(c.frames == 1);
  // Room again after the frame took the queue.
  CHECK(view.push_curve({7, arc(0.6, 0.05, 0), false, false}));
}

TEST_CASE("every finished curve is drawn where it projects: sharp ones blue, the others red; so is the network") {
  test::TempDir dir;
  LiveView view(small(dir.path()));
  const auto a = arc(0.6, 0.05, 0.0), b = arc(0.62, 0.08, 2.0), c = arc(0.58, 0.03, 4.0);
  REQUIRE(view.push_curve({1, a, false, false}));
  REQUIRE(view.push_curve({2, b, true, false}));
  Network net;
  net.revision = 3;
  net.curves.push_back({10, c, false, false});
  view.post_network(net);
  const std::string png = dir / "curves.png";
  view.render_once(png);
  const auto j = read_json(dir / "curves.json");
  CHECK(j["curves"] == nlohmann::json::array({1, 2}));
  const render::Image im = render::read_png(png);
  if (const char* keep = std::getenv("FIRES_RENDER_TEST_OUT"))
    fs::copy_file(png, std::string(keep) + "/renderer-curves.png", fs::copy_options::overwrite_existing);
  const render::ViewParams v = render::view_params_from_json(j);
  CHECK(covered(im, v, j["status_box"], a, reddish) > 0.9);
  CHECK(covered(im, v, j["status_box"], b, bluish) > 0.9);
  CHECK(covered(im, v, j["status_box"], c, reddish) > 0.9);
  CHECK(covered(im, v, j["status_box"], a, bluish) < 0.1);
  // Most of each curve is outside the text box, so the fractions above are over many points.
  int outside = 0;
  for (const auto& q : b)
    outside += v.project(q).y() > j["status_box"][1].get<double>() + j["status_box"][3].get<double>() + 2;
  CHECK(outside > 40);
}

TEST_CASE("a new surface revision is drawn and written at once, not at the next frame tick; one PNG at the end") {
  test::TempDir dir;
  Params p = small(dir.path());
  p.fps = 0.02;  // a tick every 50 s: a surface written within the bound below was not waiting for one
  LiveView view(p);
  // Waits for the render thread's counts, not for wall time: the first frame (GL set-up) may take
  // seconds under ASan on a loaded machine. `limit` is the give-up time of a broken thread.
  const auto wait_for = [&](const auto& done, std::chrono::seconds limit) {
    const auto give_up = std::chrono::steady_clock::now() + limit;
    while (!done(view.counts()) && std::chrono::steady_clock::now() < give_up)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    return done(view.counts());
  };
  view.start();
  REQUIRE(wait_for([](const Counts& c) { return c.frames >= 1; }, std::chrono::seconds(30)));  // the first frame
  // After it, the next tick is 50 s away; 10 s is wide for a 320 × 240 view drawn by Mesa's software
  // rasteriser on a loaded two-core machine under ASan (milliseconds alone).
  view.post_surface(sphere(1, 0.05));
  CHECK(wait_for([](const Counts& c) { return c.snapshots >= 1; }, std::chrono::seconds(10)));  // surface-1.png
  view.post_surface(sphere(2, 0.1));
  CHECK(wait_for([](const Counts& c) { return c.snapshots >= 2; }, std::chrono::seconds(10)));  // surface-2.png
  view.stop();
  CHECK(view.error() == "");
  CHECK(fs::exists(dir / "surface-1.png"));
  CHECK(fs::exists(dir / "surface-2.png"));
  REQUIRE(fs::exists(dir / "final.png"));
  const Counts c = view.counts();
  CHECK(c.snapshots == 3);  // surface-1, surface-2, final
  CHECK(c.frames == 4);     // the first, one per surface, the final one: no tick came due
  CHECK(c.skipped == 0);
  // The JSON beside a surface's PNG says where its time went, stage after stage.
  const auto t = read_json(dir / "surface-2.json")["timing_ns"];
  const char* stages[] = {"surface_posted", "frame", "installed", "drawn", "read", "encoded", "written"};
  for (int i = 1; i < 7; ++i) {
    CAPTURE(stages[i]);
    CHECK(t[stages[i - 1]].get<std::int64_t>() > 0);
    CHECK(t[stages[i - 1]].get<std::int64_t>() <= t[stages[i]].get<std::int64_t>());
  }
  // The sphere is drawn in its mean-curvature colour (one colour: H is constant) with a legend.
  const render::Image im = render::read_png(dir / "final.png");
  const auto centre = im.rgb(im.width / 2, im.height / 2);
  CHECK(centre[0] + centre[1] + centre[2] > 150);
  const auto j = read_json(dir / "final.json");
  CHECK(j["surface_revision"] == 2);
  CHECK(j["timing_ns"]["surface_posted"] == 0);  // the final frame installed no surface
}

TEST_CASE("a surface replaced before a frame takes it is skipped: only the newest revision is drawn") {
  test::TempDir dir;
  LiveView view(small(dir.path()));
  view.post_surface(sphere(2, 0.08));
  view.post_surface(sphere(3, 0.1));
  view.render_once("");
  CHECK_FALSE(fs::exists(dir / "surface-2.png"));
  REQUIRE(fs::exists(dir / "surface-3.png"));
  CHECK(view.counts().skipped == 1);
  CHECK(read_json(dir / "surface-3.json")["surface_revision"] == 3);
}

TEST_CASE("navigation by the pen: the view is the pen navigator's for the pose") {
  test::TempDir dir;
  Params p = small(dir.path());
  p.navigate = true;
  p.navigate_behind = 0.05;
  LiveView view(p);
  view.push_curve({1, arc(0.6, 0.05, 0), false, false});
  const Eigen::Vector3d tip(0.01, 0.02, 0.4), dir_to_leds = Eigen::Vector3d(0.2, -0.3, -0.9).normalized();
  view.post_pose(tip, dir_to_leds, 1'000'000'000);
  view.render_once(dir / "nav.png");
  render::PenNavigationOptions o;
  o.behind = 0.05;
  render::PenNavigator nav(o);
  const Eigen::Matrix4d expected = nav.update(tip, dir_to_leds, 1'000'000'000);
  const auto j = read_json(dir / "nav.json");
  CHECK(j["navigating"] == true);
  const render::ViewParams v = render::view_params_from_json(j);
  CHECK((v.view - expected).norm() < 1e-6);
  // The eye looks along −direction: a point ahead of the tip projects to the image centre.
  const Eigen::Vector3d ahead = v.project(tip - 0.2 * dir_to_leds);
  CHECK(ahead.x() == doctest::Approx(160).epsilon(0.01));
  CHECK(ahead.y() == doctest::Approx(120).epsilon(0.01));
  view.set_navigating(false);
  view.render_once(dir / "free.png");
  CHECK((render::view_params_from_json(read_json(dir / "free.json")).view - expected).norm() > 1e-3);
}

TEST_CASE("the command panel: tool buttons, Undo, a click on a curve and its sharpness become Commands") {
  test::TempDir dir;
  Params p = small(dir.path());
  p.width = 640;
  p.height = 480;
  LiveView view(p);
  const auto a = arc(0.6, 0.05, 0.0);
  REQUIRE(view.push_curve({5, a, false, false}));
  const auto frame = [&](const std::string& png = {}) { view.render_once(png.empty() ? png : dir / png); };
  const auto click = [&](double x, double y) {
    view.inject_mouse(x, y, false);
    frame();
    view.inject_mouse(x, y, true);
    frame();
    view.inject_mouse(x, y, false);
    frame();
    frame();
  };
  const auto centre = [&](const std::string& label) {
    frame("layout.png");
    const auto j = read_json(dir / "layout.json");
    CAPTURE(j.dump());
    REQUIRE(j["buttons"].contains(label));
    const auto& b = j["buttons"][label];
    return std::pair<double, double>{b[0].get<double>() + b[2].get<double>() / 2,
                                     b[1].get<double>() + b[3].get<double>() / 2};
  };
  frame("none.png");
  CHECK(read_json(dir / "none.json")["buttons"].empty());  // headless: no panel until mouse input is fed
  view.inject_mouse(0, 0, false);
  frame();
  auto [hx, hy] = centre("Hole");
  click(hx, hy);
  auto cmds = view.take_commands();
  REQUIRE(cmds.size() == 1);
  CHECK(cmds[0].kind == msgs::CommandKind::SelectTool);
  CHECK(cmds[0].tool == msgs::Tool::Hole);
  CHECK(cmds[0].name == "SelectTool");
  CHECK(cmds[0].command_id == 1);

  auto [ux, uy] = centre("Undo");
  click(ux, uy);
  cmds = view.take_commands();
  REQUIRE(cmds.size() == 1);
  CHECK(cmds[0].kind == msgs::CommandKind::Undo);

  // A click on the curve (where it projects, away from the panel) picks it: SelectNear there.
  const auto j = read_json(dir / "layout.json");
  const render::ViewParams v = render::view_params_from_json(j);
  const Eigen::Vector3d px = v.project(a[10]);
  click(px.x(), px.y());
  cmds = view.take_commands();
  REQUIRE(cmds.size() == 1);
  CHECK(cmds[0].kind == msgs::CommandKind::SelectNear);
  REQUIRE(cmds[0].point);
  const Eigen::Vector3d at(cmds[0].point->x(), cmds[0].point->y(), cmds[0].point->z());
  CHECK((at - a[10]).norm() < 0.003);
  frame("picked.png");
  CHECK(read_json(dir / "picked.json")["picked"] == 5);

  auto [sx, sy] = centre("Apply sharpness");
  click(sx, sy);
  cmds = view.take_commands();
  REQUIRE(cmds.size() == 1);
  CHECK(cmds[0].kind == msgs::CommandKind::SetSharpness);
  CHECK(cmds[0].value == doctest::Approx(1.0));
  REQUIRE(cmds[0].point);

  // Navigate is the Navigate action: it turns navigation by the pen on; another tool turns it off.
  auto [nx, ny] = centre("Navigate");
  click(nx, ny);
  CHECK(view.navigating());
  view.select_tool(msgs::Tool::Insert);
  CHECK_FALSE(view.navigating());
  view.select_tool(msgs::Tool::Navigate);
  CHECK(view.navigating());
}
