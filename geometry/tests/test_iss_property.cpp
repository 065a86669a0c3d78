// Property test: ≥ 10,000 seeded random ISS operations on random curves generated so that most
// are valid (chords with their ends on the boundary, crossings that meet, holes inside the
// surface, mirrored halves, skins and glued cans away from it, redrawn curves for alignment,
// undo/redo). After every operation: no crash, the invariants hold, the operation was applied or
// rejected with a rule and a sentence (never "internal"), a rejection left the network equal.
// Every tool must be applied ≥ 200 times and ≥ 30 % of all operations applied.
// FIRES_ISS_PROPERTY_OPS overrides the count (the sanitizer build runs fewer, see CMakeLists).
#include <doctest/doctest.h>

#include <Eigen/Geometry>

#include <chrono>
#include <cstdlib>
#include <map>
#include <random>

#include "fires/geometry/iss/session.hpp"
#include "iss_test_util.hpp"

using namespace fires::geometry;
using namespace fires::geometry::iss;
using namespace iss_test;

namespace {

struct Generator {
  std::mt19937 rng;
  std::uniform_real_distribution<double> U{0.0, 1.0};
  std::normal_distribution<double> N{0.0, 1.0};
  Eigen::Isometry3d frame = Eigen::Isometry3d::Identity();  // local sketch frame -> world
  Points boundary;                                          // the episode's boundary, local
  int slot = 0;                                             // next free place for a separate surface
  std::vector<Eigen::Isometry3d> frames_undo, frames_redo;

  explicit Generator(unsigned seed) : rng(seed) {}
  double u(double a, double b) { return a + (b - a) * U(rng); }

  Points world(const Points& local, double noise_rms) {
    Points out;
    for (const auto& p : local)
      out.push_back(frame * p + (noise_rms / std::sqrt(3.0)) * Vector3d(N(rng), N(rng), N(rng)));
    return out;
  }
  Vector3d jitter(double max) {
    Vector3d d(N(rng), N(rng), N(rng));
    return d.normalized() * u(0.0, max);
  }

  Points new_boundary() {
    boundary.clear();
    const double R = u(0.08, 0.15);
    if (U(rng) < 0.5) {
      const double a = u(0.0, 0.15), ph = u(0, 6.28);
      const int k = U(rng) < 0.5 ? 2 : 3;
      for (int i = 0; i < 500; ++i) {
        const double t = 2 * M_PI * i / 500.0;
        const double r = R * (1 + a * std::sin(k * t + ph));
        boundary.push_back({r * std::cos(t), r * std::sin(t), 0});
      }
    } else {
      const int n = 4 + static_cast<int>(U(rng) * 3);
      std::vector<Vector3d> c;
      const double ph = u(0, 6.28);
      for (int i = 0; i <= n; ++i) {
        const double t = ph + 2 * M_PI * (i % n) / n;
        const double r = R * u(0.85, 1.1);
        c.push_back({r * std::cos(t), r * std::sin(t), 0});
      }
      c.back() = c.front();
      boundary = path(c);
      boundary.pop_back();
    }
    Points closed = boundary;
    closed.push_back(boundary.front());
    return world(closed, 0.0005);
  }
  Vector3d on_boundary(double s) {
    const std::size_t n = boundary.size();
    return boundary[static_cast<std::size_t>(s * n) % n];
  }
  // A chord (straight or bowed in the plane) between two boundary points.
  Points chord() {
    const double s0 = U(rng), s1 = s0 + u(0.25, 0.75);
    const Vector3d a = on_boundary(s0) + jitter(0.002), b = on_boundary(s1 - std::floor(s1)) + jitter(0.002);
    const Vector3d side = Vector3d(0, 0, 1).cross(b - a);
    const double bow = U(rng) < 0.5 ? 0.0 : u(-0.12, 0.12);
    Points p;
    const int n = std::max(2, static_cast<int>((b - a).norm() / 0.001));
    for (int i = 0; i <= n; ++i) {
      const double t = static_cast<double>(i) / n;
      Vector3d q = a + t * (b - a) + bow * 4 * t * (1 - t) * side;
      q.z() = 0;
      p.push_back(q);
    }
    return world(p, 0.0005);
  }
  Points hole() {
    const Vector3d c(u(-0.5, 0.5) * 0.1, u(-0.5, 0.5) * 0.1, 0);
    return world(closed_circle(c, u(0.012, 0.025), {1, 0, 0}, {0, 1, 0}, 300, u(0, 6.28)), 0.0005);
  }
  Vector3d place() { return Vector3d(0, 0, 0.35 + 0.16 * slot++); }
  Points mirror_half() {
    const Vector3d o = place();
    Points p;
    const double a = u(0.03, 0.06), b = u(0.03, 0.07);
    for (int i = 0; i <= 150; ++i) {
      const double t = M_PI * i / 150.0;
      p.push_back(o + Vector3d(a * std::cos(t), b * std::sin(t), 0.002 * std::sin(5 * t)));
    }
    return world(p, 0.0005);
  }
  SkinOp skin() {
    const Vector3d o = place();
    SkinOp op;
    const double r = u(0.025, 0.045);
    for (int k = 0; k < 3; ++k) {
      const double tilt = u(-0.2, 0.2);
      const Vector3d b(0, std::cos(tilt), std::sin(tilt));
      op.input.profiles.push_back(
          CurveInput(world(closed_circle(o + Vector3d(0, 0, 0.05 * k), r, {1, 0, 0}, b, 300, u(0, 6.28)), 0.0005)));
    }
    op.input.spines = {CurveInput(world(segment(o + Vector3d(r, 0, -0.015), o + Vector3d(r, 0, 0.115)), 0.0005)),
                       CurveInput(world(segment(o + Vector3d(-r, 0, -0.015), o + Vector3d(-r, 0, 0.115)), 0.0005))};
    return op;
  }
  // Two disks one above the other (two new surfaces) and the glue that makes them a can.
  std::vector<Operation> can() {
    const Vector3d o = place();
    const double r = u(0.03, 0.05), h = u(0.05, 0.08);
    std::vector<Operation> ops;
    ops.push_back(
        InsertOp{CurveInput(world(closed_circle(o, r, {1, 0, 0}, {0, 1, 0}, 300, u(0, 6.28)), 0.0005)), std::nullopt});
    const bool flip = U(rng) < 0.5;  // the second disk drawn either way round
    ops.push_back(
        InsertOp{CurveInput(world(closed_circle(o + Vector3d(0, 0, h), r, flip ? Vector3d(0, 1, 0) : Vector3d(1, 0, 0),
                                                flip ? Vector3d(1, 0, 0) : Vector3d(0, 1, 0), 300, u(0, 6.28)),
                                  0.0005)),
                 std::nullopt});
    GlueOp g;
    g.input.c1 = CurveInput(world(segment(o + Vector3d(r, 0, 0), o + Vector3d(r, 0, h)), 0.0005));
    g.input.c2 = CurveInput(world(segment(o + Vector3d(-r, 0, 0), o + Vector3d(-r, 0, h)), 0.0005));
    g.input.halves = {frame * (o + Vector3d(0, r, 0)), frame * (o + Vector3d(0, r, h))};
    ops.push_back(g);
    return ops;
  }
  // A point on a random curve of the network (world frame).
  Vector3d on_network(const PolylineMesh& m) {
    const auto e = static_cast<EdgeIndex>(U(rng) * m.n_edges()) % m.n_edges();
    const auto& p = m.edge_polyline(e).points;
    return p[static_cast<std::size_t>(U(rng) * p.size()) % p.size()];
  }
  // A random edge's polyline moved by a random rigid motion, with noise: its curve redrawn.
  AlignOp align(const PolylineMesh& m) {
    const auto e = static_cast<EdgeIndex>(U(rng) * m.n_edges()) % m.n_edges();
    const auto& p = m.edge_polyline(e).points;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(u(-0.6, 0.6), Vector3d(N(rng), N(rng), N(rng)).normalized()).toRotationMatrix();
    T.translation() = Vector3d(u(-0.05, 0.05), u(-0.05, 0.05), u(-0.05, 0.05));
    AlignOp op;
    op.reference_near = p[p.size() / 2];
    for (const auto& q : p) op.points.push_back(T * q + (0.0005 / std::sqrt(3.0)) * Vector3d(N(rng), N(rng), N(rng)));
    return op;
  }
};

std::size_t property_ops() {
  if (const char* env = std::getenv("FIRES_ISS_PROPERTY_OPS")) return static_cast<std::size_t>(std::atol(env));
#if defined(FIRES_SANITIZE)
  return 3000;
#else
  return 10000;
#endif
}

}  // namespace

TEST_CASE("property: seeded random ISS operations keep the invariants, each applied or rejected with a diagnostic") {
  const std::size_t total = property_ops();
  Generator g(424242);
  std::map<std::string, std::size_t> applied, attempted;
  std::map<std::string, std::size_t> rejected_rules;
  std::map<std::string, std::string> example;  // one diagnostic per rule
  std::size_t ops = 0, applied_all = 0, episodes = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t history = 200;
  std::string last_op;
  while (ops < total) {
    IssSession s;
    s.set_history_limit(history);
    g.frame = Eigen::Isometry3d::Identity();
    g.frame.linear() =
        Eigen::AngleAxisd(g.u(0, 3), Vector3d(g.N(g.rng), g.N(g.rng), g.N(g.rng)).normalized()).toRotationMatrix();
    g.frame.translation() = Vector3d(g.u(-0.2, 0.2), g.u(-0.2, 0.2), g.u(0.4, 0.8));
    g.slot = 0;
    g.frames_undo.clear();
    g.frames_redo.clear();
    ++episodes;
    std::vector<Operation> queue{InsertOp{CurveInput(g.new_boundary()), std::nullopt}};
    std::size_t in_episode = 0;
    while (ops < total && in_episode < 60) {
      if (queue.empty()) {
        // The sketch's boundary (curve 1) was deleted: the chords and holes have no surface left.
        if (s.network().empty() || !s.network().has_curve(1)) break;
        const double r = g.U(g.rng);
        if (r < 0.20)
          queue.push_back(InsertOp{CurveInput(g.chord()), std::nullopt});
        else if (r < 0.30)
          queue.push_back(HoleOp{CurveInput(g.hole()), std::nullopt});
        else if (r < 0.36)
          queue.push_back(MirrorOp{CurveInput(g.mirror_half()), std::nullopt});
        else if (r < 0.44)
          queue.push_back(DeleteOp{g.on_network(s.network())});
        else if (r < 0.51)
          queue.push_back(SharpnessOp{g.on_network(s.network()), g.U(g.rng) < 0.5 ? 1.0 : g.u(0, 1)});
        else if (r < 0.62)
          for (auto& op : g.can()) queue.push_back(std::move(op));
        else if (r < 0.69)
          queue.push_back(g.skin());
        else if (r < 0.77)
          queue.push_back(g.align(s.network()));
        else if (r < 0.90) {
          queue.push_back(UndoOp{});
          if (g.U(g.rng) < 0.6) queue.push_back(RedoOp{});
        } else {
          queue.push_back(RedoOp{});
        }
      }
      const Operation op = std::move(queue.front());
      queue.erase(queue.begin());
      const PolylineMesh before = s.network();
      const Eigen::Isometry3d frame_before = g.frame;
      const OpOutcome out = s.apply(op);
      const std::string this_op = out.op + (out.applied ? " applied" : " rejected");
      ++ops;
      ++in_episode;
      attempted[out.op]++;
      const auto v = s.network().validate();
      REQUIRE_MESSAGE(v.ok, "after op " << ops << " (" << out.op << "): " << v.message);
      REQUIRE_MESSAGE(out.rule != rules::kInternal, "op " << ops << ": " << out.text);
      if (out.applied) {
        applied[out.op]++;
        ++applied_all;
        if (std::holds_alternative<UndoOp>(op)) {
          g.frames_redo.push_back(g.frame);
          if (!g.frames_undo.empty()) g.frame = g.frames_undo.back(), g.frames_undo.pop_back();
        } else if (std::holds_alternative<RedoOp>(op)) {
          g.frames_undo.push_back(g.frame);
          if (!g.frames_redo.empty()) g.frame = g.frames_redo.back(), g.frames_redo.pop_back();
        } else {
          g.frames_undo.push_back(frame_before);
          if (g.frames_undo.size() > history) g.frames_undo.erase(g.frames_undo.begin());
          g.frames_redo.clear();
          if (out.alignment) g.frame = out.alignment->motion * g.frame;
        }
      } else {
        REQUIRE_MESSAGE(!out.rule.empty(), "op " << ops << " rejected without a rule");
        REQUIRE_MESSAGE(!out.text.empty(), "op " << ops << " rejected without a diagnostic");
        REQUIRE_MESSAGE(s.network() == before,
                        "op " << ops << " (" << out.op << ") was rejected but changed the network");
        rejected_rules[out.op + "/" + out.rule]++;
        example.emplace(out.op + "/" + out.rule, out.text);
        if (std::getenv("FIRES_ISS_PROPERTY_TRACE"))
          MESSAGE("op " << ops << " " << out.op << " rejected: " << out.text << " (previous: " << last_op << ")");
        // A rejected step of a can: drop the rest of it.
        if (std::holds_alternative<InsertOp>(op) && !queue.empty() && std::holds_alternative<InsertOp>(queue.front()))
          queue.clear();
        if (std::holds_alternative<InsertOp>(op) && !queue.empty() && std::holds_alternative<GlueOp>(queue.front()))
          queue.clear();
      }
      last_op = this_op;
      if (s.network().n_faces() > 80) break;
      if (ops % 1000 == 0) {
        // The session file round-trips at any point.
        const auto copy = IssSession::from_json(s.to_json(), "property");
        REQUIRE(copy.network() == s.network());
      }
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::string table;
  for (const auto& [op, n] : attempted)
    table += "  " + op + ": " + std::to_string(applied[op]) + " applied of " + std::to_string(n) + "\n";
  std::string why;
  for (const auto& [k, n] : rejected_rules) why += "  " + k + ": " + std::to_string(n) + "  e.g. " + example[k] + "\n";
  MESSAGE(ops << " operations in " << episodes << " episodes, " << seconds << " s, " << applied_all << " applied\n"
              << table << "rejections by rule:\n"
              << why);
  CHECK(ops >= total);
  CHECK(static_cast<double>(applied_all) >= 0.3 * static_cast<double>(ops));
  const std::size_t per_tool = total >= 10000 ? 200 : total / 50;
  for (const char* op : {"insert", "hole", "mirror", "delete", "sharpness", "glue", "skin", "align", "undo", "redo"}) {
    CAPTURE(op);
    CHECK(applied[op] >= per_tool);
  }
}
