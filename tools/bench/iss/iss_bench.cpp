// Curve insertion latency (thesis §5.2.1): a curve crossing k faces inserted into grid networks
// of 10, 100 and 1,000 faces, each trial a fresh noisy stroke applied to the same network through
// IssSession::apply (what an editor does per stroke: the transactional copy, crossings, splits,
// refit, validation, the undo snapshot) and undone (not timed). Prints p50 / p99 / max per case
// and the p99 against the 2 ms goal at 100 faces; --json adds one JSON object as the last line.
//
//   fires-bench-iss [--trials N] [--seed S] [--json]
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <random>

#include <time.h>

#include "fires/args/parse.hpp"
#include "fires/geometry/iss/session.hpp"

using namespace fires::geometry;
using namespace fires::geometry::iss;
using Eigen::Vector3d;

namespace {

Points segment(const Vector3d& a, const Vector3d& b, double step = 0.001) {
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
  Points p;
  for (int i = 0; i <= n; ++i) p.push_back(a + (b - a) * (static_cast<double>(i) / n));
  return p;
}

struct Grid {
  int cols, rows;
  double width, height;
  IssSession session;
  double build_s = 0.0;
  double x(int c) const { return width * c / cols; }
  double y(int r) const { return height * r / rows; }
};

// A width x height rectangle split by (cols-1) vertical and (rows-1) horizontal curves.
Grid make_grid(int cols, int rows, double cell) {
  Grid g{cols, rows, cols * cell, rows * cell, IssSession{}};
  const auto t0 = std::chrono::steady_clock::now();
  auto add = [&](Points p) {
    const auto out = g.session.apply(InsertOp{CurveInput(std::move(p)), std::nullopt});
    if (!out.applied) throw std::runtime_error("building the grid failed: " + out.text);
  };
  Points boundary;
  const Vector3d c[5] = {{0, 0, 0}, {g.width, 0, 0}, {g.width, g.height, 0}, {0, g.height, 0}, {0, 0, 0}};
  for (int i = 0; i < 4; ++i) {
    auto s = segment(c[i], c[i + 1]);
    boundary.insert(boundary.end(), s.begin() + (i ? 1 : 0), s.end());
  }
  add(boundary);
  for (int k = 1; k < cols; ++k) add(segment({g.x(k), 0, 0}, {g.x(k), g.height, 0}));
  for (int k = 1; k < rows; ++k) add(segment({0, g.y(k), 0}, {g.width, g.y(k), 0}));
  g.build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return g;
}

// CPU time of this thread: on a shared machine the wall clock also counts the other processes.
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const double pos = p * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(pos);
  const double f = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v.back();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Curve insertion latency on grid networks of 10, 100 and 1,000 faces.", "fires-bench-iss"};
  int trials = 200;
  unsigned seed = 1;
  bool want_json = false;
  app.add_option("--trials", trials, "strokes per case")->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "random seed");
  app.add_flag("--json", want_json, "print one JSON object as the last stdout line");
  if (const int code = fires::args::parse(app, argc, argv); code >= 0) return code;
  std::mt19937 rng(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  struct Case {
    int cols, rows;
    std::vector<int> ks;
  };
  // 0.2 m x 0.08 m, 0.4 m x 0.4 m, 1.6 m x 1.0 m.
  const std::vector<Case> cases = {{5, 2, {1, 5}}, {10, 10, {1, 5, 10}}, {40, 25, {1, 5, 10, 40}}};
  nlohmann::json rows = nlohmann::json::array();
  std::printf("%-7s %-4s %-13s %-13s %-13s %-7s %s\n", "faces", "k", "p50 ms", "p99 ms", "max ms", "trials",
              "polyline points");
  std::printf("%-7s %-4s %-13s %-13s %-13s\n", "", "", "cpu (wall)", "cpu (wall)", "cpu (wall)");
  double p99_at_100 = 0.0;
  for (const auto& c : cases) {
    const double cell = 0.04;  // 40 mm cells: a stroke along a row stays 12-28 mm from the row's curves
    Grid g = make_grid(c.cols, c.rows, cell);
    const auto& net = g.session.network();
    std::size_t points = 0;
    for (const auto& p : net.polylines()) points += p.points.size();
    std::fprintf(stderr, "fires-bench-iss: %zu-face grid built in %.2f s\n", net.n_faces(), g.build_s);
    for (int k : c.ks) {
      std::vector<double> ms, cpu_ms;
      int rejected = 0;
      for (int t = 0; t < trials; ++t) {
        const int row = static_cast<int>(U(rng) * c.rows) % c.rows;
        const int c0 = static_cast<int>(U(rng) * (c.cols - k + 1)) % (c.cols - k + 1);
        const double y = g.y(row) + (0.3 + 0.4 * U(rng)) * (g.y(1) - g.y(0));
        // From vertical curve c0 to vertical curve c0 + k: k faces crossed, ends 0-2 mm off,
        // 0.5 mm RMS noise.
        Points p = segment({g.x(c0) + 0.002 * (U(rng) - 0.5), y, 0.0},
                           {g.x(c0 + k) + 0.002 * (U(rng) - 0.5), y + 0.004 * (U(rng) - 0.5), 0.0});
        for (auto& q : p) q += (0.0005 / std::sqrt(3.0)) * Vector3d(N(rng), N(rng), N(rng));
        const auto t0 = std::chrono::steady_clock::now();
        const double c0_cpu = thread_cpu_ms();
        const auto out = g.session.apply(InsertOp{CurveInput(std::move(p)), std::nullopt});
        const double cpu = thread_cpu_ms() - c0_cpu;
        const double dt = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        if (!out.applied) {
          ++rejected;
          continue;
        }
        ms.push_back(dt);
        cpu_ms.push_back(cpu);
        g.session.apply(UndoOp{});
      }
      if (ms.empty()) {
        std::fprintf(stderr, "fires-bench-iss: every stroke rejected for %zu faces, k = %d\n", net.n_faces(), k);
        return 1;
      }
      const double p50 = percentile(cpu_ms, 0.5), p99 = percentile(cpu_ms, 0.99);
      const double mx = *std::max_element(cpu_ms.begin(), cpu_ms.end());
      const double w50 = percentile(ms, 0.5), w99 = percentile(ms, 0.99), wmx = *std::max_element(ms.begin(), ms.end());
      if (net.n_faces() == 100 && p99 > p99_at_100) p99_at_100 = p99;
      auto cell = [](double a, double b) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.3f (%.3f)", a, b);
        return std::string(buf);
      };
      std::printf("%-7zu %-4d %-13s %-13s %-13s %-7zu %zu\n", net.n_faces(), k, cell(p50, w50).c_str(),
                  cell(p99, w99).c_str(), cell(mx, wmx).c_str(), cpu_ms.size(), points);
      rows.push_back({{"faces", net.n_faces()},
                      {"k", k},
                      {"p50_ms", p50},
                      {"p99_ms", p99},
                      {"max_ms", mx},
                      {"trials", ms.size()},
                      {"rejected", rejected},
                      {"polyline_points", points}});
    }
  }
  std::printf("goal: p99 <= 2 ms at 100 faces; worst CPU p99 at 100 faces %.3f ms = %.2f x the goal\n", p99_at_100,
              p99_at_100 / 2.0);
  if (want_json)
    std::cout << nlohmann::json{{"cases", rows},
                                {"p99_ms_at_100_faces", p99_at_100},
                                {"goal_ms", 2.0},
                                {"ratio_to_goal", p99_at_100 / 2.0}}
                     .dump()
              << "\n";
  return 0;
}
