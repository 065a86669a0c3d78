// The session: undo of any sequence returns the initial session file byte for byte and redo
// replays it; save/load is lossless and byte-identical; every bad or future-version file is one
// clear error; noisy curves (1 mm RMS, ends 2-3 mm off the network) are accepted with the default
// thresholds and a curve 20 mm off is rejected with the distance.
#include <doctest/doctest.h>

#include <fstream>
#include <random>

#include "fires/geometry/iss/session.hpp"
#include "iss_test_util.hpp"
#include "fires/test/support.hpp"

using namespace fires::geometry;
using namespace fires::geometry::iss;
using namespace iss_test;

namespace {

InsertOp insert(Points p) { return InsertOp{CurveInput(std::move(p)), std::nullopt}; }

Points arc_up(const Vector3d& a, const Vector3d& b, double height, int n = 200) {
  Points p;
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    p.push_back(a + t * (b - a) + Vector3d(0, 0, height * std::sin(M_PI * t)));
  }
  return p;
}

// A sequence touching every tool.
std::vector<Operation> every_tool() {
  std::vector<Operation> ops;
  ops.push_back(insert(path({{0, 0, 0}, {0.3, 0, 0}, {0.3, 0.2, 0}, {0, 0.2, 0}, {0, 0, 0}})));
  ops.push_back(insert(segment({0.15, 0, 0}, {0.15, 0.2, 0})));
  ops.push_back(HoleOp{CurveInput(closed_circle({0.075, 0.1, 0}, 0.035, {1, 0, 0}, {0, 1, 0})), std::nullopt});
  ops.push_back(HoleOp{CurveInput(closed_circle({0.225, 0.1, 0}, 0.035, {1, 0, 0}, {0, 1, 0})), std::nullopt});
  GlueOp glue;
  glue.input.c1 = CurveInput(arc_up({0.075, 0.135, 0}, {0.225, 0.135, 0}, 0.08));
  glue.input.c2 = CurveInput(arc_up({0.075, 0.065, 0}, {0.225, 0.065, 0}, 0.08));
  glue.input.halves = {Vector3d(0.04, 0.1, 0), Vector3d(0.26, 0.1, 0)};
  ops.push_back(glue);
  ops.push_back(SharpnessOp{{0.0, 0.1, 0.0}, 1.0});
  Points half;
  for (int i = 0; i <= 100; ++i) {
    const double t = M_PI * i / 100.0;
    half.push_back({0.6 + 0.05 * std::cos(t), 0.07 * std::sin(t), 0.3});
  }
  ops.push_back(MirrorOp{CurveInput(half), std::nullopt});
  SkinOp sk;
  for (double z : {0.6, 0.7, 0.8})
    sk.input.profiles.push_back(CurveInput(closed_circle({0, 0, z}, 0.04, {1, 0, 0}, {0, 1, 0})));
  sk.input.spines = {CurveInput(segment({0.04, 0, 0.58}, {0.04, 0, 0.82})),
                     CurveInput(segment({-0.04, 0, 0.58}, {-0.04, 0, 0.82}))};
  ops.push_back(sk);
  ops.push_back(DeleteOp{{0.15, 0.02, 0.0}});
  return ops;
}

}  // namespace

TEST_CASE("undo of any sequence returns the initial session byte-identical; redo replays it") {
  IssSession s;
  std::vector<std::string> states{s.to_json()};
  for (const auto& op : every_tool()) {
    const auto out = s.apply(op);
    REQUIRE_MESSAGE(out.applied, out.op << ": " << out.text);
    require_valid(s.network());
    states.push_back(s.to_json());
  }
  // An alignment that moves everything (the skinned tube's first profile redrawn elsewhere).
  Eigen::Isometry3d move = Eigen::Isometry3d::Identity();
  move.linear() = Eigen::AngleAxisd(0.7, Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix();
  move.translation() = Vector3d(0.05, -0.02, 0.1);
  Points redrawn;
  for (const auto& p : circle({0, 0, 0.6}, 0.04, {1, 0, 0}, {0, 1, 0}, 300, 0.5)) redrawn.push_back(move * p);
  const auto al = s.apply(AlignOp{{0.0, 0.04, 0.6}, redrawn});
  REQUIRE_MESSAGE(al.applied, al.text);
  require_valid(s.network());
  states.push_back(s.to_json());
  const std::size_t n = states.size() - 1;
  for (std::size_t k = n; k > 0; --k) {
    const auto out = s.apply(UndoOp{});
    REQUIRE(out.applied);
    require_valid(s.network());
    CHECK(s.to_json() == states[k - 1]);
  }
  CHECK(s.to_json() == states.front());
  CHECK_FALSE(s.apply(UndoOp{}).applied);
  for (std::size_t k = 1; k <= n; ++k) {
    REQUIRE(s.apply(RedoOp{}).applied);
    require_valid(s.network());
    CHECK(s.to_json() == states[k]);
  }
  CHECK_FALSE(s.apply(RedoOp{}).applied);
  // A new operation after an undo clears the redo stack.
  REQUIRE(s.apply(UndoOp{}).applied);
  REQUIRE(s.apply(SharpnessOp{{0.0, 0.1, 0.0}, 0.0}).applied);
  CHECK_FALSE(s.can_redo());
}

TEST_CASE("save -> load -> save is byte-identical and lossless") {
  IssSession s;
  for (const auto& op : every_tool()) REQUIRE(s.apply(op).applied);
  fires::test::TempDir dir;
  s.save(dir / "a.json");
  const IssSession t = IssSession::load(dir / "a.json");
  CHECK(t.network() == s.network());
  t.save(dir / "b.json");
  CHECK(fires::test::read_file(dir / "a.json") == fires::test::read_file(dir / "b.json"));
  // Custom tolerances travel with the session.
  IssTolerances tol;
  tol.intersect = 0.006;
  tol.snap_mode = false;
  IssSession c(s.network(), tol);
  const IssSession d = IssSession::from_json(c.to_json(), "x.json");
  CHECK(d.tolerances().intersect == 0.006);
  CHECK_FALSE(d.tolerances().snap_mode);
}

TEST_CASE("bad, unreadable and future-version session files are one clear error each") {
  IssSession s;
  REQUIRE(s.apply(insert(path({{0, 0, 0}, {0.2, 0, 0}, {0.2, 0.2, 0}, {0, 0.2, 0}, {0, 0, 0}}))).applied);
  REQUIRE(s.apply(insert(segment({0.1, 0, 0}, {0.1, 0.2, 0}))).applied);
  const std::string good = s.to_json();
  fires::test::TempDir dir;
  auto expect = [&](const std::string& text, const std::string& why) {
    const std::string path = dir / "bad.json";
    fires::test::write_file(path, text);
    try {
      IssSession::load(path);
      FAIL("no error for " << why);
    } catch (const SessionError& e) {
      const std::string msg = e.what();
      CAPTURE(msg);
      CHECK(msg.find(path) == 0);
      CHECK(msg.find(why) != std::string::npos);
      CHECK(std::count(msg.begin(), msg.end(), '\n') == 0);
    }
  };
  auto replace = [&](std::string from, std::string to) {
    std::string t = good;
    const auto at = t.find(from);
    REQUIRE(at != std::string::npos);
    t.replace(at, from.size(), to);
    return t;
  };
  expect("", "empty");
  expect("{ not json", "not a JSON session file");
  expect("{\"format\": \"something else\", \"version\": 1}", "not a FIRES ISS session file");
  expect(replace("\"version\": 1", "\"version\": 2"), "version 2 is newer than this program reads (1)");
  expect(replace("\"faces\"", "\"facets\""), "no 'faces' field");
  expect(replace("\"intersect\": 0.008", "\"intersect\": -1"), "intersect");
  // A face that is not closed: invariant 4, named.
  {
    std::string t = good;
    const auto at = t.find("\"faces\": [");
    REQUIRE(at != std::string::npos);
    const auto first = t.find('[', at + 10);
    const auto comma = t.find(',', first);
    t.erase(first + 1, comma - first);  // drop the first entry of the first face
    expect(t, "invariant 4");
  }
  try {
    IssSession::load(dir / "missing.json");
    FAIL("no error");
  } catch (const SessionError& e) {
    CHECK(std::string(e.what()).find("cannot open") != std::string::npos);
  }
  // Saving into a folder that does not exist fails cleanly, leaving nothing.
  CHECK_THROWS_AS(s.save(dir / "nope/s.json"), SessionError);
}

TEST_CASE("noisy curves (1 mm RMS, ends 2-3 mm off) are accepted; 20 mm off is rejected with the distance") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(0.0, 2 * M_PI);
  std::uniform_real_distribution<double> E(0.002, 0.003);
  // Moves an end by 2-3 mm in a random direction.
  auto off = [&](Vector3d p) -> Vector3d {
    const double a = U(rng), b = U(rng) / 2;
    return p + E(rng) * Vector3d(std::cos(a) * std::sin(b), std::sin(a) * std::sin(b), std::cos(b));
  };
  unsigned seed = 100;
  auto noisy_segment = [&](Vector3d a, Vector3d b) { return noisy(segment(off(a), off(b)), 0.001, seed++); };
  IssSession s;
  const auto boundary = noisy(closed_circle({0, 0, 0}, 0.12, {1, 0, 0}, {0, 1, 0}, 800), 0.001, seed++);
  REQUIRE(s.apply(insert(boundary)).applied);
  for (int k = 0; k < 6; ++k) {
    const double t = M_PI * k / 6.0 + 0.1;
    const Vector3d a(0.12 * std::cos(t), 0.12 * std::sin(t), 0), b = -a;
    const auto out = s.apply(insert(noisy_segment(a, b)));
    CHECK_MESSAGE(out.applied, k << ": " << out.text);
    require_valid(s.network());
  }
  // Six diameters through (about) one point: every pair meets near the centre.
  CHECK(s.network().n_faces() >= 12);
  // The noisy box with corner strokes.
  IssSession box;
  const double a = 0.2, b = 0.16, h = 0.12;
  const Vector3d v0(0, 0, 0), v1(a, 0, 0), v2(a, b, 0), v3(0, b, 0), t0(0, 0, h), t1(a, 0, h), t2(a, b, h), t3(0, b, h);
  for (const auto& p : std::vector<Points>{
           noisy(path({v0, v1, v2, v3, v0}), 0.001, seed++), noisy(path({off(v0), t0, t1, off(v1)}), 0.001, seed++),
           noisy(path({off(v2), t2, t3, off(v3)}), 0.001, seed++), noisy_segment(t1, t2), noisy_segment(t3, t0)}) {
    const auto out = box.apply(insert(p));
    CHECK_MESSAGE(out.applied, out.text);
    require_valid(box.network());
  }
  CHECK(box.network().n_vertices() == 8);
  CHECK(box.network().n_edges() == 12);
  CHECK(box.network().n_faces() == 6);
  // 20 mm off the network.
  const std::string before = s.to_json();
  const Vector3d dir(std::cos(1.4), std::sin(1.4), 0.0);               // between two diameters
  const auto out = s.apply(insert(segment(0.14 * dir, -0.12 * dir)));  // starts 20 mm outside the circle
  CHECK_FALSE(out.applied);
  CHECK_MESSAGE(out.rule == rules::kOffNetwork, out.text);
  const auto at = out.text.find("starts ");
  REQUIRE(at != std::string::npos);
  const double mm = std::stod(out.text.substr(at + 7));
  CHECK(mm == doctest::Approx(20.0).epsilon(0.05));
  CHECK(out.text.find("mm from the network (at most 8.0 mm)") != std::string::npos);
  CHECK(s.to_json() == before);
}
