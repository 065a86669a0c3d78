// Drawing sessions: the charger session compiles into a PenMotion whose tremor has the
// physiological spectrum and RMS, whose strokes start and end 1–3 mm off the aimed points and run
// on the object's surface within the tremor, whose buttons follow docs/interaction.md; the rounded
// box's analytic truth and its enclosed mesh are exact; bad files fail with FILE:LINE. The bottle:
// its profile interpolant, distances and closest points of body and handle, its enclosed mesh's
// area; its session selects skin, hole and glue with the right presses and taps with short flicks.
#include <doctest/doctest.h>

#include <cmath>
#include <complex>

#include "fires/motion/session.hpp"
#include "fires/test/support.hpp"

using namespace fires::motion;
using Eigen::Vector3d;

namespace {

constexpr double kPi = 3.141592653589793;

Session charger() { return Session::load(fires::test::source("config/sessions/charger.yaml")); }

}  // namespace

TEST_CASE("rounded box: closest points are on the surface, the distance is signed, the mesh is the half") {
  const auto box = make_rounded_box({0, 0.06, 0.6}, {0.06, 0.015, 0.03}, 0.015, {0, -1, 0});
  CHECK(box->signed_distance({0, 0.06, 0.6}) == doctest::Approx(-0.03));        // centre: −(hy + r)
  CHECK(box->signed_distance({0, 0.06 - 0.05, 0.6}) == doctest::Approx(0.02));  // 2 cm above the top
  CHECK(box->signed_distance({0.075 + 0.01, 0.06, 0.6}) == doctest::Approx(0.01));
  // On an edge rounding: distance from the inner box's edge minus r.
  const Vector3d e = Vector3d(0.06, 0.06 - 0.015, 0.6) + 0.02 * Vector3d(1, -1, 0).normalized();
  CHECK(box->signed_distance(e) == doctest::Approx(0.005));
  for (const Vector3d& p : {Vector3d(0.1, -0.02, 0.55), Vector3d(0.01, 0.06, 0.61), Vector3d(-0.2, 0.3, 0.9)}) {
    const Vector3d q = box->closest_point(p);
    CHECK(std::abs(box->signed_distance(q)) < 1e-12);
    CHECK((p - q).norm() == doctest::Approx(std::abs(box->signed_distance(p))).epsilon(1e-9));
  }
  const TruthMesh m = box->enclosed_mesh(0.002);
  REQUIRE(m.triangles.size() > 1000);
  double area = 0;
  for (const auto& t : m.triangles) {
    for (int k : t) {
      CHECK(std::abs(box->signed_distance(m.vertices[k])) < 1e-12);
      CHECK(m.vertices[k].y() <= 0.06 + 1e-12);
    }
    area += 0.5 * (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]).norm();
  }
  // The upper half's area: top face, upper halves of the walls, quarter cylinders along the top
  // edges and the upper halves of the vertical ones, half a sphere from the eight corners.
  const double hx = 0.06, hy = 0.015, hz = 0.03, r = 0.015;
  const double cylinders = 0.5 * kPi * r * (4 * hx + 4 * hz) + 0.5 * kPi * r * 4 * hy;  // top edges + vertical edges
  const double spheres = 0.5 * 4 * kPi * r * r;                                         // half a sphere
  const double walls = 2 * (2 * hx) * hy + 2 * (2 * hz) * hy;                           // upper halves of the walls
  const double top = 4 * hx * hz;
  CHECK(area == doctest::Approx(top + walls + cylinders + spheres).epsilon(0.01));
}

TEST_CASE("charger session: the file states its budget and every stroke") {
  const Session s = charger();
  CHECK(s.name == "charger");
  CHECK(s.stroke_budget == 7);
  CHECK(s.strokes.size() == 7);
  CHECK(s.strokes[0].closed);
  int sharp = 0;
  for (const auto& st : s.strokes)
    for (auto a : st.during) sharp += a == PenAction::MarkSharp;
  CHECK(sharp == 2);
}

TEST_CASE("charger session: tremor in 8–12 Hz at 0.1–0.3 mm RMS, measured on the compiled motion") {
  Session s = charger();
  s.lead_in = 6.0;  // a long rest: there the tip is the start point plus the tremor alone
  const CompiledSession c = compile_session(s);
  const double fs = 200, t0 = 0.5;
  const int n = 1000;  // 5 s
  std::vector<Vector3d> x;
  Vector3d mean = Vector3d::Zero();
  for (int i = 0; i < n; ++i) x.push_back(c.motion.at(t0 + i / fs).tip), mean += x.back() / n;
  double ss = 0;
  for (auto& v : x) v -= mean, ss += v.squaredNorm();
  const double rms = std::sqrt(ss / n);
  CHECK(rms >= 0.0001);
  CHECK(rms <= 0.0003);
  CHECK(rms == doctest::Approx(s.hand.tremor_rms).epsilon(0.1));
  // Power spectrum (Hann window, DFT per axis): almost all of it between 8 and 12 Hz.
  double in_band = 0, total = 0;
  for (int k = 1; k < n / 2; ++k) {
    const double f = k * fs / n;
    double p = 0;
    for (int a = 0; a < 3; ++a) {
      std::complex<double> acc = 0;
      for (int i = 0; i < n; ++i) {
        const double w = 0.5 - 0.5 * std::cos(2 * kPi * i / (n - 1));
        acc += w * x[i][a] * std::polar(1.0, -2 * kPi * k * i / n);
      }
      p += std::norm(acc);
    }
    total += p;
    if (f >= 7.5 && f <= 12.5) in_band += p;
  }
  CHECK(in_band / total > 0.95);
  for (const auto& comp : c.tremor.components) {
    CHECK(comp.frequency_hz >= 8);
    CHECK(comp.frequency_hz <= 12);
  }
}

TEST_CASE("charger session: stroke ends 1–3 mm off the aim, strokes on the surface within the tremor") {
  const Session s = charger();
  const CompiledSession c = compile_session(s);
  REQUIRE(c.strokes.size() == s.strokes.size());
  const double tremor = c.tremor.bound();
  CHECK(tremor < 0.0006);
  for (std::size_t i = 0; i < c.strokes.size(); ++i) {
    const auto& st = c.strokes[i];
    CAPTURE(i);
    const double ds = (st.start - st.aimed_start).norm(), de = (st.end - st.aimed_end).norm();
    CHECK(ds >= 0.001 - 5e-5);
    CHECK(ds <= 0.003 + 5e-5);
    CHECK(de >= 0.001 - 5e-5);
    CHECK(de <= 0.003 + 5e-5);
    CHECK(st.release_t > st.press_t + 0.5);
    // The tremor-free drawn path is on the surface; the tip within the tremor of it.
    for (const auto& p : st.drawn_path) CHECK(std::abs(s.truth->signed_distance(p)) < 1e-9);
    double worst = 0;
    for (double t = st.press_t; t <= st.release_t; t += 0.01)
      worst = std::max(worst, std::abs(s.truth->signed_distance(c.motion.at(t).tip)));
    CHECK(worst <= tremor + 2e-5);
    // The true curve runs over the enclosed half, border to border.
    for (const auto& p : st.true_curve) CHECK(s.truth->enclosed(p));
    CHECK(st.true_curve.size() > 50);
  }
  // Closed boundary: aimed at its own start.
  CHECK((c.strokes[0].aimed_start - c.strokes[0].aimed_end).norm() < 1e-9);
}

TEST_CASE("charger session: buttons — draw held exactly while drawing, mark_sharp mid-stroke, pen up outside") {
  const Session s = charger();
  const CompiledSession c = compile_session(s);
  const auto& m = c.motion;
  for (std::size_t i = 0; i < c.strokes.size(); ++i) {
    const auto& st = c.strokes[i];
    CAPTURE(i);
    CHECK((m.buttons_at(st.press_t + 0.01) & 1) == 1);
    CHECK((m.buttons_at(st.release_t - 0.01) & 1) == 1);
    CHECK((m.buttons_at(st.press_t - 0.01) & 1) == 0);
    CHECK((m.buttons_at(st.release_t + 0.01) & 1) == 0);
    bool sharp = false;
    for (double t = st.press_t; t < st.release_t; t += 0.004) sharp |= (m.buttons_at(t) & 4) != 0;
    CHECK(sharp == !s.strokes[i].during.empty());
    // Before the stroke the pen comes from above the object (pen up, outside it).
    CHECK(s.truth->signed_distance(m.at(st.press_t - 0.6).tip) > 0.005);
  }
  // Draw-button presses are exactly the strokes.
  int presses = 0;
  std::uint8_t prev = 0;
  for (const auto& e : m.button_events()) presses += (e.buttons & 1) && !(prev & 1), prev = e.buttons;
  CHECK(presses == static_cast<int>(c.strokes.size()));
  // Deterministic: the same file compiles to the same motion; from_spec plays it too.
  const PenMotion again = PenMotion::from_spec(fires::test::source("config/sessions/charger.yaml"));
  for (double t = 0; t < m.duration(); t += 0.37) CHECK((again.at(t).tip - m.at(t).tip).norm() < 1e-15);
  CHECK(again.duration() == doctest::Approx(m.duration()));
}

TEST_CASE("session files: errors name the file and line") {
  const std::string ok = fires::test::read_file(fires::test::source("config/sessions/charger.yaml"));
  auto fails_with = [](const std::string& text, const std::string& part) {
    try {
      (void)Session::parse_yaml(text, "s.yaml");
      FAIL("no error for " << part);
    } catch (const std::invalid_argument& e) {
      const std::string w = e.what();
      CAPTURE(w);
      CHECK(w.rfind("s.yaml:", 0) == 0);
      CHECK(w.find(part) != std::string::npos);
    }
  };
  auto replace = [&](const std::string& from, const std::string& to) {
    std::string t = ok;
    const auto at = t.find(from);
    REQUIRE(at != std::string::npos);
    return t.replace(at, from.size(), to);
  };
  fails_with(replace("stroke_budget: 7", "stroke_budget: 9"), "stroke_budget of 9");
  fails_with(replace("during: [mark_sharp]", "during: [sharpen]"), "unknown pen action 'sharpen'");
  fails_with(replace("shape: rounded_box", "shape: teapot"), "unknown object shape");
  fails_with(replace("radius: 0.015", "radius: -1"), "must be > 0");
  fails_with(replace("tremor_rms:", "tremor_rmz:"), "unknown key 'tremor_rmz'");
  fails_with(replace("closed: true", "closed: maybe"), "closed must be true or false");
  fails_with("session: x\nstroke_budget: 1\n", "needs 'object'");
  CHECK(Session::looks_like_session(ok));
  CHECK_FALSE(Session::looks_like_session("segments: []"));
}

namespace {

Session bottle() { return Session::load(fires::test::source("config/sessions/bottle.yaml")); }

/// The bottle of config/sessions/bottle.yaml, built in code (the same numbers).
BottleSpec bottle_spec() {
  BottleSpec b;
  b.base = {0.0, 0.075, 0.6};
  b.axis = {0, -1, 0};
  b.profile = {{0, 0.033},     {0.010, 0.036}, {0.080, 0.036}, {0.100, 0.029},
               {0.115, 0.018}, {0.128, 0.014}, {0.150, 0.014}};
  b.enclosed_heights = {0.010, 0.145};
  b.handle = true;
  b.handle_direction = {1, 0, 0};
  b.handle_height = 0.050;
  b.handle_offset = 0.036;
  b.handle_radius = 0.021;
  b.tube_radius = 0.007;
  return b;
}

/// A point at height h, angle th (from +x toward +z) and distance rho from the bottle's axis.
Vector3d at_bottle(double h, double th, double rho) {
  return Vector3d(0, 0.075, 0.6) + Vector3d(rho * std::cos(th), -h, rho * std::sin(th));
}

}  // namespace

TEST_CASE("bottle: the profile interpolant, signed distances and closest points of body and handle") {
  const BottleSpec spec = bottle_spec();
  // The monotone cubic passes through the knots and does not overshoot between them.
  for (const auto& k : spec.profile) CHECK(spec.radius_at(k[0]) == doctest::Approx(k[1]).epsilon(1e-12));
  for (double h = 0.080; h <= 0.128; h += 0.0005) {
    CHECK(spec.radius_at(h) <= 0.036 + 1e-12);
    CHECK(spec.radius_at(h) >= 0.014 - 1e-12);
    CHECK(spec.radius_at(h + 0.0005) <= spec.radius_at(h) + 1e-12);  // the shoulder narrows monotonically
  }
  const auto b = make_bottle(spec);
  // Body: on the axis at mid height, −r; on the straight wall 0; outside it, the radial gap; the
  // caps are flat.
  CHECK(b->signed_distance(at_bottle(0.060, 0, 0)) == doctest::Approx(-0.036).epsilon(1e-6));
  CHECK(std::abs(b->signed_distance(at_bottle(0.030, kPi, 0.036))) < 1e-9);
  CHECK(b->signed_distance(at_bottle(0.030, kPi, 0.050)) == doctest::Approx(0.014).epsilon(1e-6));
  CHECK(b->signed_distance(at_bottle(0.160, 0.3, 0.005)) == doctest::Approx(0.010).epsilon(1e-6));
  // Handle: the torus' outer line (centre circle 21 mm from the wall at 50 mm, tube 7 mm).
  const Vector3d outer = at_bottle(0.050, 0, 0.036 + 0.021 + 0.007);
  CHECK(std::abs(b->signed_distance(outer)) < 1e-12);
  CHECK((b->normal(outer) - Vector3d(1, 0, 0)).norm() < 1e-9);
  CHECK(b->signed_distance(at_bottle(0.050, 0, 0.036 + 0.021)) == doctest::Approx(-0.007));  // the tube's centre
  CHECK(b->signed_distance(at_bottle(0.050, 0, 0.036 + 0.021 + 0.010)) == doctest::Approx(0.003));
  // The body's normal on the wall is radial.
  CHECK((b->normal(at_bottle(0.040, kPi, 0.036)) - Vector3d(-1, 0, 0)).norm() < 1e-6);
  // Closest points lie on the surface at the distance the signed distance states (inside the handle
  // too: the 4th and 6th points).
  for (const Vector3d& p : {at_bottle(0.02, 2.0, 0.06), at_bottle(0.11, -1.0, 0.03), at_bottle(0.05, 0.1, 0.07),
                            at_bottle(0.07, 0.05, 0.045), at_bottle(0.2, 0.0, 0.0), at_bottle(0.04, 0.0, 0.048)}) {
    const Vector3d q = b->closest_point(p);
    CAPTURE(p.transpose());
    CHECK(std::abs(b->signed_distance(q)) < 1e-9);
    CHECK((p - q).norm() == doctest::Approx(std::abs(b->signed_distance(p))).epsilon(1e-6));
  }
  // Bad descriptions are refused.
  BottleSpec bad = spec;
  bad.profile.front()[0] = 0.01;
  CHECK_THROWS_AS(make_bottle(bad), std::invalid_argument);
  bad = spec;
  bad.tube_radius = 0.03;
  CHECK_THROWS_AS(make_bottle(bad), std::invalid_argument);
  bad = spec;
  bad.enclosed_heights = {0.1, 0.2};
  CHECK_THROWS_AS(make_bottle(bad), std::invalid_argument);
}

TEST_CASE("bottle: the enclosed mesh is the body's side between the enclosed heights plus the handle outside it") {
  const BottleSpec spec = bottle_spec();
  const auto b = make_bottle(spec);
  const TruthMesh m = b->enclosed_mesh(0.0015);
  REQUIRE(m.triangles.size() > 10000);
  double area = 0;
  std::size_t on_handle = 0;
  for (const auto& t : m.triangles) {
    for (int k : t) {
      // On the surface: the body's distance is to its meridian sampled every 0.25 mm (sag < 1 µm).
      CHECK(std::abs(b->signed_distance(m.vertices[k])) < 1e-6);
      CHECK(b->enclosed(m.vertices[k]));
    }
    const Vector3d c = (m.vertices[t[0]] + m.vertices[t[1]] + m.vertices[t[2]]) / 3;
    on_handle += std::hypot(c.x(), c.z() - 0.6) > 0.0365;
    area += 0.5 * (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]).norm();
  }
  CHECK(on_handle > 1000);
  // The side of revolution ∫ 2π r √(1 + r′²) dh, less the two junction disks (π·rt² each, nearly),
  // plus the half torus outside the body (2π²·R·rt): the cut through the tube at the wall is
  // nearly a plane through the centre circle's ends.
  double side = 0;
  const double dh = 1e-5;
  for (double h = 0.010; h < 0.145; h += dh) {
    const double r0 = spec.radius_at(h), r1 = spec.radius_at(h + dh);
    side += 2 * kPi * 0.5 * (r0 + r1) * std::hypot(dh, r1 - r0);
  }
  const double rt = 0.007, R = 0.021;
  const double expected = side - 2 * kPi * rt * rt + 2 * kPi * kPi * R * rt;
  CHECK(area == doctest::Approx(expected).epsilon(0.03));
  // Off the enclosed part: the caps, below the first profile, inside the handle.
  CHECK_FALSE(b->enclosed(at_bottle(0.150, 0.4, 0.01)));
  CHECK_FALSE(b->enclosed(at_bottle(0.005, 0.4, spec.radius_at(0.005))));
  CHECK_FALSE(b->enclosed(at_bottle(0.029, 0.0, 0.036)));  // the wall where the handle meets it
  CHECK(b->enclosed(at_bottle(0.029, kPi, 0.036)));
}

TEST_CASE("bottle session: skin, hole and glue selected by the pen's buttons, taps as short flicks") {
  // The tool cycle of docs/interaction.md §3, and the quicker way round it.
  CHECK(tool_presses(PenTool::Draw, PenTool::Skin) == std::vector<PenAction>(4, PenAction::NextTool));
  CHECK(tool_presses(PenTool::Skin, PenTool::Hole) == std::vector<PenAction>(2, PenAction::PrevTool));
  CHECK(tool_presses(PenTool::Hole, PenTool::Glue) == std::vector<PenAction>(1, PenAction::NextTool));
  CHECK(tool_presses(PenTool::Draw, PenTool::Navigate) == std::vector<PenAction>(1, PenAction::PrevTool));
  CHECK(tool_presses(PenTool::Insert, PenTool::Insert).empty());
  CHECK(next_pen_tool(PenTool::Navigate, true) == PenTool::Insert);
  CHECK(next_pen_tool(PenTool::Insert, false) == PenTool::Navigate);

  const Session s = bottle();
  CHECK(s.name == "bottle");
  CHECK(s.stroke_budget == 15);
  REQUIRE(s.strokes.size() == 15);
  const CompiledSession c = compile_session(s);
  REQUIRE(c.strokes.size() == 15);
  // 7 closed profiles and 2 spines with Skin, 2 closed holes with Hole, C1, C2 and 2 taps with Glue.
  for (std::size_t i = 0; i < 15; ++i) {
    CAPTURE(i);
    const auto& st = c.strokes[i];
    const PenTool want = i < 9 ? PenTool::Skin : i < 11 ? PenTool::Hole : PenTool::Glue;
    CHECK(st.tool == want);
    CHECK(s.strokes[i].closed == (i < 7 || i == 9 || i == 10));
    CHECK(st.tap == (i >= 13));
    double length = 0;
    for (std::size_t k = 1; k < st.true_curve.size(); ++k) length += (st.true_curve[k] - st.true_curve[k - 1]).norm();
    if (st.tap) {
      // A pick: 5 mm to 1 cm (the smoother keeps it, the editor reads it as a tap), shifted whole.
      CHECK(length >= 0.005);
      CHECK(length <= 0.010);
      // (the same offset at both ends, up to its turn with the wall over the flick: 7 mm on r = 36 mm)
      CHECK(((st.start - st.aimed_start) - (st.end - st.aimed_end)).norm() < 0.003 * 0.25);
      CHECK((st.start - st.aimed_start).norm() >= 0.001 - 5e-5);
      CHECK((st.start - st.aimed_start).norm() <= 0.003 + 5e-5);
    } else {
      CHECK(length > 0.05);
    }
    for (const auto& p : st.drawn_path) CHECK(std::abs(s.truth->signed_distance(p)) < 1e-6);
  }
  // Profiles and holes run on the enclosed part; the glue curves leave the wall for the handle.
  for (std::size_t i : {1u, 3u, 9u, 10u, 13u, 14u})
    for (const auto& p : c.strokes[i].true_curve) CHECK(s.truth->enclosed(p));
  // Button 1: four short presses (next_tool: Insert, Hole, Glue, Skin) before the first profile,
  // two long ones (prev_tool: Glue, Hole) before the first hole, one short one before C1.
  const auto& m = c.motion;
  std::vector<double> presses;  // durations of button-1 presses, in order
  double down = -1;
  std::uint8_t prev = 0;
  for (const auto& e : m.button_events()) {
    if ((e.buttons & 2) && !(prev & 2)) down = e.t;
    if (!(e.buttons & 2) && (prev & 2)) presses.push_back(e.t - down);
    prev = e.buttons;
  }
  REQUIRE(presses.size() == 7);
  for (std::size_t k = 0; k < 7; ++k) {
    CAPTURE(k);
    const bool long_press = k == 4 || k == 5;
    CHECK((presses[k] >= 0.5) == long_press);  // the driver's long_press is 0.5 s
  }
  int draw = 0;
  prev = 0;
  for (const auto& e : m.button_events()) draw += (e.buttons & 1) && !(prev & 1), prev = e.buttons;
  CHECK(draw == 15);
}

TEST_CASE("session files: tools and taps are checked") {
  const std::string ok = fires::test::read_file(fires::test::source("config/sessions/bottle.yaml"));
  auto fails_with = [](const std::string& text, const std::string& part) {
    try {
      (void)Session::parse_yaml(text, "b.yaml");
      FAIL("no error for " << part);
    } catch (const std::invalid_argument& e) {
      const std::string w = e.what();
      CAPTURE(w);
      CHECK(w.rfind("b.yaml:", 0) == 0);
      CHECK(w.find(part) != std::string::npos);
    }
  };
  auto replace = [&](const std::string& from, const std::string& to) {
    std::string t = ok;
    const auto at = t.find(from);
    REQUIRE(at != std::string::npos);
    return t.replace(at, from.size(), to);
  };
  fails_with(replace("tool: skin", "tool: paint"), "unknown tool 'paint'");
  fails_with(replace("tap: true", "tap: true\n    closed: true"), "a tap is a short open flick");
  fails_with(replace("tap: true", "tap: often"), "tap must be true or false");
  fails_with(replace("profile: [[0, 0.033]", "profile: [[0.001, 0.033]"), "starts at height 0");
  fails_with(replace("enclosed_heights: [0.010, 0.145]", "enclosed_heights: [0.010, 0.2]"), "enclosed heights");
  fails_with(replace("tube_radius: 0.007", "tube_radius: 0.07"), "tube_radius");
  fails_with(replace("handle: {direction", "handle: {colour: 1, direction"), "unknown key 'colour'");
}
