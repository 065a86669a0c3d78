// Drawing sessions: the charger session compiles into a PenMotion whose tremor has the
// physiological spectrum and RMS, whose strokes start and end 1–3 mm off the aimed points and run
// on the object's surface within the tremor, whose buttons follow docs/interaction.md; the rounded
// box's analytic truth and its enclosed mesh are exact; bad files fail with FILE:LINE.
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
