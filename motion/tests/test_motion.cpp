// The shared pen-motion model: analytic derivatives agree with the positions they describe,
// generators have the geometry they promise, buttons follow strokes and clicks, files parse
// (and fail with FILE:LINE), keyframes interpolate.
#include <doctest/doctest.h>

#include <cmath>

#include "fires/motion/motion.hpp"
#include "fires/test/support.hpp"

using namespace fires::motion;
using Eigen::Vector3d;

namespace {

constexpr double kPi = 3.141592653589793;

/// Checks v ≈ dp/dt, a ≈ dv/dt and the angular rates against finite differences at many times.
void check_derivatives(const PenMotion& m, double t0, double t1, double dt) {
  const double h = 1e-5;
  for (double t = t0 + 5e-4; t < t1 - 5e-4; t += dt) {  // away from rate jumps at the ends
    const auto s = m.at(t), sp = m.at(t + h), sm = m.at(t - h);
    CAPTURE(t);
    const Vector3d v_num = (sp.tip - sm.tip) / (2 * h);
    const Vector3d a_num = (sp.velocity - sm.velocity) / (2 * h);
    CHECK((v_num - s.velocity).norm() < 1e-5 * (1 + s.velocity.norm()));
    CHECK((a_num - s.acceleration).norm() < 1e-3 * (1 + s.acceleration.norm()));
    const Vector3d w_num = (sp.angular_velocity - sm.angular_velocity) / (2 * h);
    CHECK((w_num - s.angular_acceleration).norm() < 1e-2 * (1 + s.angular_acceleration.norm()));
    CHECK(std::abs(s.orientation.norm() - 1) < 1e-12);
  }
}

}  // namespace

TEST_CASE("pose_from_axis: the pen axis points where asked and roll turns +z about it") {
  const Vector3d axis = Vector3d(0.3, -0.8, -0.2).normalized();
  for (double roll : {0.0, 0.4, -1.2, 2.5}) {
    const Pose p = pose_from_axis({0.1, 0.2, 0.5}, axis * 3, roll);
    CHECK((p.orientation * Vector3d::UnitX() - axis).norm() < 1e-12);
    // Up in the pen frame: u = R^T up; roll reads back as atan2(u_y, u_z), pitch as asin(u_x).
    const Vector3d u = p.orientation.conjugate() * default_world_up();
    CHECK(std::atan2(u.y(), u.z()) == doctest::Approx(roll).epsilon(1e-12));
    CHECK(std::asin(u.x()) == doctest::Approx(std::asin(axis.dot(default_world_up()))).epsilon(1e-12));
  }
  CHECK_THROWS_AS(pose_from_axis({0, 0, 0}, {0, 0, 0}, 0), std::invalid_argument);
  // A vertical pen still gets a valid rotation.
  const Pose v = pose_from_axis({0, 0, 0}, {0, -1, 0}, 0.3);
  CHECK((v.orientation * Vector3d::UnitX() - Vector3d(0, -1, 0)).norm() < 1e-12);
}

TEST_CASE("pen geometry: LEDs on the +x axis at 0, d1, d1+d2, d1+d2+d3 (eq. 4.11)") {
  PenGeometry g;
  g.tip_led_offset = 0.01;
  const auto l = g.leds_pen();
  CHECK(l[0].x() == doctest::Approx(0.01));
  CHECK(l[1].x() == doctest::Approx(0.08));
  CHECK(l[2].x() == doctest::Approx(0.12));
  CHECK(l[3].x() == doctest::Approx(0.17));
  PenState s;
  s.tip = {1, 2, 3};
  s.orientation = pose_from_axis({0, 0, 0}, {0, 0, 1}, 0).orientation;
  CHECK((s.leds(g)[3] - Vector3d(1, 2, 3.17)).norm() < 1e-12);
}

TEST_CASE("line: minimum-jerk from rest to rest, peak speed 1.875 L/D at mid-time") {
  const Pose start = pose_from_axis({0, 0, 0.5}, {0, -1, -1}, 0);
  const auto m = MotionBuilder(start).line_to({0.2, 0, 0.5}, 2.0).build();
  CHECK(m.duration() == doctest::Approx(2.0));
  CHECK(m.at(0).velocity.norm() < 1e-12);
  CHECK(m.at(2).velocity.norm() < 1e-12);
  CHECK(m.at(2).acceleration.norm() < 1e-12);
  CHECK(m.at(1).tip.x() == doctest::Approx(0.1));
  CHECK(m.at(1).velocity.norm() == doctest::Approx(1.875 * 0.2 / 2.0));
  CHECK((m.at(5).tip - Vector3d(0.2, 0, 0.5)).norm() < 1e-12);  // holds the end
  CHECK(m.at(5).velocity.norm() == 0);
  CHECK((m.at(-1).tip - Vector3d(0, 0, 0.5)).norm() < 1e-12);
  check_derivatives(m, 0, 2, 0.013);
}

TEST_CASE("circle: radius, constant speed 2πr/T, centripetal acceleration v²/r") {
  CircleSpec c;
  c.center = {0.01, -0.02, 0.5};
  c.radius = 0.05;
  c.normal = Vector3d(0.2, 0.1, 1).normalized();
  c.period_s = 1.5;
  c.turns = 2;
  const Pose start = pose_from_axis({0, 0, 0.5}, {0.2, -0.9, -0.4}, 0.0);
  const auto m = MotionBuilder(start).transit(0.4).circle(c, true).build();
  CHECK(m.duration() == doctest::Approx(0.4 + 3.0));
  const double v = 2 * kPi * c.radius / c.period_s;
  for (double t = 0.45; t < 3.35; t += 0.07) {
    const auto s = m.at(t);
    CAPTURE(t);
    CHECK((s.tip - c.center).norm() == doctest::Approx(c.radius).epsilon(1e-12));
    CHECK(std::abs((s.tip - c.center).dot(c.normal)) < 1e-12);
    CHECK(s.velocity.norm() == doctest::Approx(v).epsilon(1e-9));
    CHECK(s.acceleration.norm() == doctest::Approx(v * v / c.radius).epsilon(1e-9));
    CHECK(s.angular_velocity.norm() < 1e-9);  // orientation is held
    CHECK(s.buttons == 1);                    // drawing
  }
  CHECK(m.at(0.2).buttons == 0);  // transit: pen up
  check_derivatives(m, 0.4, 3.4, 0.031);
}

TEST_CASE("figure-eight: passes the centre twice per turn, derivatives consistent, eased ends at rest") {
  FigureEightSpec f;
  f.center = {0, 0, 0.6};
  f.width = 0.2;
  f.height = 0.1;
  f.period_s = 2;
  f.ease = true;
  MotionBuilder b(pose_from_axis(f.center, {0, -1, -0.5}, 0.2));
  const auto m = b.figure_eight(f, false).build();
  CHECK(m.duration() == doctest::Approx(2));
  CHECK(m.at(0).velocity.norm() < 1e-12);
  CHECK(m.at(2).velocity.norm() < 1e-12);
  double max_x = 0, max_y = 0;
  for (double t = 0; t <= 2; t += 0.001) {
    const auto s = m.at(t);
    max_x = std::max(max_x, std::abs(s.tip.x() - f.center.x()));
    max_y = std::max(max_y, std::abs(s.tip.y() - f.center.y()));
  }
  CHECK(max_x == doctest::Approx(0.1).epsilon(1e-4));
  CHECK(max_y == doctest::Approx(0.05).epsilon(1e-3));
  CHECK((m.at(1.0).tip - f.center).norm() < 1e-12);  // the crossing at φ = π
  check_derivatives(m, 0, 2, 0.017);
}

TEST_CASE("spin: a pure rotation about the tip gives ω = rate·axis and LEDs on circles") {
  const Vector3d k = Vector3d(0.2, -1, 0.3).normalized();
  const double rate = 2.5;
  const auto m = MotionBuilder(pose_from_axis({0, 0, 0.5}, {1, 0, 0}, 0)).hold(0.2).spin(k, rate, 3.0).build();
  for (double t = 0.3; t < 3.1; t += 0.1) {
    const auto s = m.at(t);
    CAPTURE(t);
    CHECK((s.angular_velocity - rate * k).norm() < 1e-7);
    CHECK(s.angular_acceleration.norm() < 1e-3);
    CHECK((s.tip - Vector3d(0, 0, 0.5)).norm() < 1e-15);
    const Vector3d r = s.orientation * Vector3d(0.1, 0, 0);
    const Vector3d a = s.point_acceleration({0.1, 0, 0});
    CHECK((a - rate * k.cross(rate * k.cross(r))).norm() < 1e-5);
    const Vector3d r_perp = r - r.dot(k) * k;
    CHECK(a.norm() == doctest::Approx(rate * rate * r_perp.norm()).epsilon(1e-5));
  }
  CHECK(m.at(0.1).angular_velocity.norm() < 1e-12);
}

TEST_CASE("polyline strokes: draw button held on strokes, released on the transits between them") {
  const Vector3d c(0, 0, 0.5);
  MotionBuilder b(pose_from_axis(c, {0, -1, -1}, 0));
  b.transit(0.3).strokes({{c + Vector3d(0.05, 0, 0), c + Vector3d(0.05, 0.05, 0)}, {c + Vector3d(-0.05, 0, 0), c}},
                         0.1);
  const auto m = b.build();
  // transit 0.3, edge 0.05/0.1 = 0.5 s, transit 0.3, edge 0.5 s
  CHECK(m.duration() == doctest::Approx(1.6));
  const auto& ev = m.button_events();
  REQUIRE(ev.size() == 4);
  CHECK(ev[0].t == doctest::Approx(0.3));
  CHECK(ev[0].buttons == 1);
  CHECK(ev[1].t == doctest::Approx(0.8));
  CHECK(ev[1].buttons == 0);
  CHECK(ev[2].t == doctest::Approx(1.1));
  CHECK(ev[3].t == doctest::Approx(1.6));
  CHECK(m.at(0.5).buttons == 1);
  CHECK(m.at(0.9).buttons == 0);
  // Sharp corner: the pen stops at each vertex.
  CHECK(m.at(0.8).velocity.norm() < 1e-12);
  CHECK((m.at(0.8).tip - (c + Vector3d(0.05, 0.05, 0))).norm() < 1e-12);
  check_derivatives(m, 0, 1.6, 0.019);
}

TEST_CASE("clicks OR onto strokes and neither end nor start them") {
  const auto m =
      MotionBuilder().click(2, 0.2).hold(0.1).line_to({0.1, 0, 0.5}, 1.0, true).click(4, 0.1).hold(0.5).build();
  CHECK(m.buttons_at(0.05) == 2);
  CHECK(m.buttons_at(0.15) == 3);  // stroke started at 0.1 while button 1 is still held
  CHECK(m.buttons_at(0.5) == 1);
  CHECK(m.buttons_at(1.15) == 4);  // stroke ended at 1.1, click of button 2 until 1.2
  CHECK(m.buttons_at(1.3) == 0);
  CHECK_THROWS_AS(MotionBuilder().click(0x10, 0.1), std::invalid_argument);
}

TEST_CASE("keyframes: natural cubic spline through every key; rates from a sampled spin") {
  // Keys sampled from a known rotation at 1 rad/s about z and a parabola in x.
  std::vector<Keyframe> keys;
  const Pose p0 = pose_from_axis({0, 0, 0.5}, {1, 0, 0}, 0);
  for (int i = 0; i <= 40; ++i) {
    Keyframe k;
    k.t = 0.05 * i;
    k.pose.tip = {0.02 * k.t * k.t, 0, 0.5};
    k.pose.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(k.t, Vector3d::UnitZ())) * p0.orientation;
    k.buttons = i >= 10 && i < 20 ? 1 : 0;
    keys.push_back(k);
  }
  const auto m = MotionBuilder(p0).keyframes(keys).build();
  CHECK(m.duration() == doctest::Approx(2.0));
  for (const auto& k : keys) {
    const auto s = m.at(k.t);
    CHECK((s.tip - k.pose.tip).norm() < 1e-12);
    CHECK(s.orientation.angularDistance(k.pose.orientation) < 1e-7);
  }
  for (double t = 0.5; t < 1.5; t += 0.05) {
    const auto s = m.at(t);
    CHECK((s.angular_velocity - Vector3d::UnitZ()).norm() < 2e-3);
    CHECK(s.velocity.x() == doctest::Approx(0.04 * t).epsilon(1e-2));
  }
  CHECK(m.buttons_at(0.6) == 1);
  CHECK(m.buttons_at(1.1) == 0);
  check_derivatives(m, 0, 2, 0.023);
}

TEST_CASE("CSV keyframes parse, and bad files fail with FILE:LINE") {
  const auto m = PenMotion::parse_csv(
      "# recorded\n"
      "t,x,y,z,qw,qx,qy,qz,buttons\n"
      "0.5, 0, 0, 0.5, 1, 0, 0, 0, 0\n"
      "1.5, 0.1, 0, 0.5, 1, 0, 0, 0, 1\n"
      "2.5, 0.1, 0.1, 0.5, 0.7071068, 0, 0, 0.7071068, 0\n",
      "rec.csv");
  CHECK(m.duration() == doctest::Approx(2.5));
  CHECK((m.at(0.2).tip - Vector3d(0, 0, 0.5)).norm() < 1e-12);  // holds the first key until t0
  CHECK((m.at(1.5).tip - Vector3d(0.1, 0, 0.5)).norm() < 1e-12);
  CHECK(m.buttons_at(2.0) == 1);
  CHECK(m.buttons_at(2.6) == 0);

  auto err = [](const std::string& text) {
    try {
      PenMotion::parse_csv(text, "bad.csv");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK(err("t,x,y\n") == "bad.csv:1: the header must be 't,x,y,z,qw,qx,qy,qz' optionally followed by ',buttons'");
  CHECK(err("t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n1,0,0,zz,1,0,0,0\n") ==
        "bad.csv:3: 'zz' in column z is not a finite number");
  CHECK(err("t,x,y,z,qw,qx,qy,qz\n1,0,0,0,1,0,0,0\n1,0,0,0,1,0,0,0\n") == "bad.csv:3: times must increase strictly");
  CHECK(err("t,x,y,z,qw,qx,qy,qz\n0,0,0,0,0,0,0,0\n") == "bad.csv:2: the quaternion is zero");
}

TEST_CASE("YAML trajectories: every segment type, relative CSV, errors with FILE:LINE") {
  fires::test::TempDir d;
  fires::test::write_file(d / "keys.csv", "t,x,y,z,qw,qx,qy,qz\n0,0,0,0.5,1,0,0,0\n1,0.05,0,0.5,1,0,0,0\n");
  fires::test::write_file(d / "m.yaml", R"(# every segment type
start: {tip: [0, 0, 0.5], axis: [0.2, -0.9, -0.4], roll: 0.1}
transit: 0.25
segments:
  - hold: 0.5
  - line: {to: [0.05, 0, 0.5], duration: 1, draw: true}
  - move: {tip: [0.05, 0.02, 0.5], axis: [0, -1, -1], duration: 0.5}
  - circle: {center: [0, 0, 0.5], radius: 0.04, normal: [0, 0, 1], period: 1, turns: 2, draw: true}
  - figure_eight: {center: [0, 0, 0.5], width: 0.1, height: 0.05, period: 2, ease: true}
  - polyline: {points: [[0, 0, 0.5], [0.02, 0, 0.5], [0.02, 0.02, 0.5]], speed: 0.05}
  - strokes: {strokes: [[[0, 0, 0.5], [0.01, 0, 0.5]]], speed: 0.05}
  - spin: {axis: [0, -1, 0], rate: 1, duration: 1}
  - keyframes: {csv: keys.csv}
  - click: {buttons: 2, hold: 0.1}
  - buttons: 8
  - hold: {duration: 0.2}
)");
  const auto m = PenMotion::load(d / "m.yaml");
  CHECK(m.duration() > 8);
  CHECK(m.buttons_at(0.7) == 1);
  CHECK(m.buttons_at(m.duration() - 0.05) == 8);
  CHECK_FALSE(m.loops());
  // Continuity of the whole timeline: no position jumps anywhere.
  for (double t = 0; t < m.duration(); t += 0.001) CHECK((m.at(t + 0.001).tip - m.at(t).tip).norm() < 0.001);

  auto err = [&](const std::string& text) {
    fires::test::write_file(d / "e.yaml", text);
    try {
      PenMotion::load(d / "e.yaml");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string f = d / "e.yaml";
  CHECK(err("segments:\n  - hold: 1\n  - line: {to: [0, 0], duration: 1}\n") ==
        f + ":3: to must be a list of 3 numbers [x, y, z]");
  CHECK(err("segments:\n  - jump: {}\n") == f + ":2: unknown segment type 'jump' (known: hold, line, move, circle, "
                                                "figure_eight, polyline, strokes, spin, keyframes, click, buttons)");
  CHECK(err("segments:\n  - circle: {center: [0, 0, 1], radius: -1}\n") == f + ":2: circle: radius must be > 0 m");
  CHECK(err("segments:\n  - line: {to: [0, 0, 1], duration: 1, speed: 2}\n") ==
        f + ":2: unknown key 'speed' in line (allowed: to, duration, draw)");
  CHECK(err("segments: [\n").find(f + ":") == 0);
  CHECK(err("") == f + ": empty trajectory file");
  CHECK_THROWS_WITH_AS(PenMotion::load(d / "nope.yaml"), doctest::Contains("cannot read the trajectory file"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(PenMotion::load(d / "m.txt"), doctest::Contains("unknown trajectory format"),
                       std::invalid_argument);
}

TEST_CASE("built-in motions: consistent derivatives; loops wrap; unknown names are rejected") {
  for (const auto& name : PenMotion::builtin_names()) {
    CAPTURE(name);
    const auto m = PenMotion::builtin(name);
    CHECK(m.duration() > 1);
    check_derivatives(m, 0, m.duration(), 0.0517);
  }
  const auto c = PenMotion::builtin("circle");
  CHECK(c.loops());
  CHECK((c.at(0.3).tip - c.at(0.3 + c.duration()).tip).norm() < 1e-12);
  CHECK_THROWS_WITH_AS(PenMotion::builtin("squiggle"), doctest::Contains("unknown built-in motion 'squiggle'"),
                       std::invalid_argument);
  CHECK(PenMotion::from_spec("spin").duration() == doctest::Approx(7.283185307179586));
}

TEST_CASE("motion clock maps monotonic ns to scaled motion time and back") {
  MotionClock clk{1'000'000'000, 10.0};
  CHECK(clk.at(1'500'000'000) == doctest::Approx(5.0));
  CHECK(clk.to_ns(5.0) == 1'500'000'000);
}
