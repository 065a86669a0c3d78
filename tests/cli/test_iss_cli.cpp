// fires-iss as a real process: scripted sessions (the sphere of three circles, a box drawn from
// a CSV file and strokes), rejected operations reported with their rule while the script goes on,
// malformed scripts named FILE:LINE with exit 2 and no output, bad and future-version session
// files for `info`, continuing a saved session with an alignment, the OBJ export.
#include <doctest/doctest.h>

#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "fires/test/process.hpp"
#include "fires/test/support.hpp"

namespace fs = std::filesystem;
using fires::test::last_json_line;
using fires::test::TempDir;
using fires::test::ToolRun;

namespace {

ToolRun iss(std::vector<std::string> args) { return fires::test::run_tool("fires-iss", std::move(args), 120); }

std::string pt(double x, double y, double z) {
  std::ostringstream s;
  s.precision(10);
  s << "[" << x << ", " << y << ", " << z << "]";
  return s.str();
}

// A circle of radius r about (cx, cy, cz) in the plane of axes a, b ('x', 'y', 'z'), as a YAML list.
std::string circle(double r, char a, char b, double phase, double cz = 0.6) {
  std::string s = "[";
  for (int i = 0; i <= 360; ++i) {
    const double t = 2 * M_PI * (i % 360) / 360.0 + phase;
    double p[3] = {0, 0, 0};
    p[a - 'x'] += r * std::cos(t);
    p[b - 'x'] += r * std::sin(t);
    s += (i ? ", " : "") + pt(p[0], p[1], p[2] + cz);
  }
  return s + "]";
}

std::string segment(double x0, double y0, double z0, double x1, double y1, double z1, int n = 100) {
  std::string s = "[";
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    s += (i ? ", " : "") + pt(x0 + t * (x1 - x0), y0 + t * (y1 - y0), z0 + t * (z1 - z0));
  }
  return s + "]";
}

}  // namespace

TEST_CASE("--help, bad usage") {
  auto r = iss({"--help"});
  CHECK(r.code == 0);
  CHECK(r.output.find("run") != std::string::npos);
  CHECK(r.output.find("info") != std::string::npos);
  CHECK(iss({"run", "--help"}).code == 0);
  r = iss({});
  CHECK(r.code == 2);
  r = iss({"run", "missing.yaml"});  // no --out
  CHECK(r.code == 2);
}

TEST_CASE("a scripted sphere: three circles -> the closed 8-face network; JSON, session and OBJ") {
  TempDir dir;
  fires::test::write_file(dir / "sphere.yaml",
                          "# three orthogonal circles (thesis Fig. 7.7)\n"
                          "tolerance: {intersect: 0.008, snap: 0.008}\n"
                          "operations:\n"
                          "  - op: insert\n    points: " +
                              circle(0.1, 'x', 'y', 0.3) +
                              "\n"
                              "  - op: insert\n    points: " +
                              circle(0.1, 'x', 'z', 1.1) +
                              "\n"
                              "  - {op: insert, points: " +
                              circle(0.1, 'y', 'z', 2.0) +
                              "}\n"
                              "  - {op: sharpness, near: " +
                              pt(0.1, 0, 0.6) + ", value: 1}\n");
  const auto r = iss({"run", dir / "sphere.yaml", "--out", dir / "sphere.json", "--obj", dir / "sphere.obj", "--json"});
  REQUIRE_MESSAGE(r.code == 0, r.output);
  const auto j = last_json_line(r.output);
  CHECK(j["vertices"] == 6);
  CHECK(j["edges"] == 12);
  CHECK(j["faces"] == 8);
  CHECK(j["polylines"] == 12);
  CHECK(j["boundary_loops"] == 0);
  CHECK(j["euler_characteristic"] == 2);
  CHECK(j["invariants_ok"] == true);
  CHECK(j["applied"] == 4);
  CHECK(j["rejected"].empty());
  const std::string obj = fires::test::read_file(dir / "sphere.obj");
  CHECK(obj.find("g sharp_curves") != std::string::npos);
  std::size_t lines = 0;
  for (std::size_t at = obj.find("\nl "); at != std::string::npos; at = obj.find("\nl ", at + 1)) ++lines;
  CHECK(lines == 12);
  const auto info = iss({"info", dir / "sphere.json", "--json"});
  REQUIRE(info.code == 0);
  const auto k = last_json_line(info.output);
  CHECK(k["faces"] == 8);
  CHECK(k["sharp_curves"] == 1);
  CHECK(k["version"] == 1);
}

TEST_CASE("rejected operations are reported with their rule and the script goes on; CSV curves; --in continues") {
  TempDir dir;
  // The boundary from a CSV file (with a header line and comments).
  std::string csv = "x,y,z  # metres\n";
  const double corners[5][2] = {{0, 0}, {0.2, 0}, {0.2, 0.2}, {0, 0.2}, {0, 0}};
  for (int c = 0; c < 4; ++c)
    for (int i = 0; i < 100; ++i) {
      const double t = i / 100.0;
      std::ostringstream line;
      line.precision(10);
      line << corners[c][0] + t * (corners[c + 1][0] - corners[c][0]) << ","
           << corners[c][1] + t * (corners[c + 1][1] - corners[c][1]) << ",0\n";
      csv += line.str();
    }
  csv += "0,0,0\n";
  fires::test::write_file(dir / "square.csv", csv);
  std::string lifted = "[";  // crosses the chord 25 mm above it: rule 2
  for (int i = 0; i <= 200; ++i) {
    const double x = 0.2 * i / 200.0;
    lifted += (i ? ", " : "") + pt(x, 0.1, 0.025 * std::exp(-std::pow((x - 0.1) / 0.03, 2)));
  }
  lifted += "]";
  std::string half = "[";  // from the bottom edge back to it: rule 1
  for (int i = 0; i <= 100; ++i) {
    const double t = M_PI * i / 100.0;
    half += (i ? ", " : "") + pt(0.05 - 0.03 * std::cos(t), 0.03 * std::sin(t), 0);
  }
  half += "]";
  // An asymmetric curve in the lower right face (the reference for the alignment below).
  auto wiggle = [](double t) {
    return std::array<double, 3>{0.15 + 0.05 * t, 0.06 * t * t + 0.015 * std::sin(M_PI * t), 0};
  };
  std::string asym = "[";
  for (int i = 0; i <= 100; ++i) {
    const auto p = wiggle(i / 100.0);
    asym += (i ? ", " : "") + pt(p[0], p[1], p[2]);
  }
  asym += "]";
  fires::test::write_file(dir / "s.yaml",
                          "operations:\n"
                          "  - {op: insert, file: square.csv}\n"
                          "  - {op: insert, points: " +
                              segment(0.1, 0, 0, 0.1, 0.2, 0) +
                              "}\n"
                              "  - {op: insert, points: " +
                              half +
                              "}\n"
                              "  - {op: insert, points: " +
                              lifted +
                              "}\n"
                              "  - {op: insert, points: " +
                              segment(0, 0.1, 0, 0.2, 0.1, 0) +
                              "}\n"
                              "  - {op: insert, points: " +
                              asym +
                              "}\n"
                              "  - {op: undo}\n"
                              "  - {op: redo}\n"
                              "  - {op: redo}\n");
  auto r = iss({"run", dir / "s.yaml", "--out", dir / "s.json", "--json"});
  REQUIRE_MESSAGE(r.code == 0, r.output);
  auto j = last_json_line(r.output);
  CHECK(j["faces"] == 5);
  CHECK(j["applied"] == 6);
  REQUIRE(j["rejected"].size() == 3);
  CHECK(j["rejected"][0]["index"] == 2);
  CHECK(j["rejected"][0]["rule"] == "rule1");
  CHECK(j["rejected"][1]["index"] == 3);
  CHECK(j["rejected"][1]["rule"] == "rule2");
  CHECK(j["rejected"][1]["text"].get<std::string>().find("mm apart") != std::string::npos);
  CHECK(j["rejected"][2]["op"] == "redo");
  CHECK(r.output.find("s.yaml:4: operation 3 (insert) rejected [rule1]") != std::string::npos);
  // Continue the saved session: the object moved (rotated 90 degrees about z and shifted); the
  // asymmetric curve redrawn in the new place aligns the network, then drawing goes on there.
  auto moved = [](std::array<double, 3> p) { return std::array<double, 3>{0.3 - p[1], p[0], p[2] + 0.05}; };
  std::string redrawn = "[";
  for (int i = 0; i <= 130; ++i) {
    const auto p = moved(wiggle(i / 130.0));
    redrawn += (i ? ", " : "") + pt(p[0], p[1], p[2]);
  }
  redrawn += "]";
  const auto ref = wiggle(0.5);
  const auto a = moved({0.0, 0.15, 0}), b = moved({0.1, 0.15, 0});
  fires::test::write_file(dir / "more.yaml",
                          "operations:\n"
                          "  - {op: align, reference_near: " +
                              pt(ref[0], ref[1], ref[2]) + ", points: " + redrawn +
                              "}\n"
                              "  - {op: insert, points: " +
                              segment(a[0], a[1], a[2], b[0], b[1], b[2]) + "}\n");
  r = iss({"run", dir / "more.yaml", "--in", dir / "s.json", "--out", dir / "t.json", "--json"});
  REQUIRE_MESSAGE(r.code == 0, r.output);
  j = last_json_line(r.output);
  CHECK_MESSAGE(j["rejected"].empty(), r.output);
  CHECK(j["faces"] == 6);
}

TEST_CASE("malformed scripts: FILE:LINE, exit 2, no output file") {
  TempDir dir;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"operations:\n  - {op: insert, points: [[0, 0, 0], [1, 0]]}\n", ":2:"},
      {"operations:\n  - {op: draw, points: [[0, 0, 0], [1, 0, 0]]}\n", "unknown op 'draw'"},
      {"operations:\n  - op: insert\n    pionts: [[0, 0, 0], [1, 0, 0]]\n",
       ":3: operation 1 (insert) has an unknown field 'pionts'"},
      {"operations:\n  - {op: insert, file: nothere.csv}\n", "cannot read curve file"},
      {"operations: [\n", "not valid YAML"},
      {"tolerance: {intersect: -1}\noperations: []\n", "intersect"},
      {"tolerance: {intersekt: 0.01}\noperations: []\n", ":1: unknown tolerance 'intersekt'"},
      {"operations:\n  - {op: glue, curves: [[[0,0,0],[1,0,0]]], halves: [[0,0,0],[1,1,1]]}\n", "exactly two curves"},
      {"steps: []\n", "unknown field 'steps'"},
  };
  for (const auto& [text, why] : cases) {
    CAPTURE(text);
    fires::test::write_file(dir / "bad.yaml", text);
    const auto r = iss({"run", dir / "bad.yaml", "--out", dir / "out.json"});
    CHECK(r.code == 2);
    CHECK_MESSAGE(r.output.find(why) != std::string::npos, r.output);
    CHECK(r.output.find(dir / "bad.yaml") != std::string::npos);
    CHECK_FALSE(fs::exists(dir / "out.json"));
  }
  const auto r = iss({"run", dir / "absent.yaml", "--out", dir / "out.json"});
  CHECK(r.code == 2);
  CHECK(r.output.find("cannot read the script") != std::string::npos);
}

TEST_CASE("info: bad and future-version session files are one sentence and exit 2") {
  TempDir dir;
  fires::test::write_file(dir / "s.yaml",
                          "operations:\n  - {op: insert, points: " + circle(0.1, 'x', 'y', 0.0) + "}\n");
  REQUIRE(iss({"run", dir / "s.yaml", "--out", dir / "s.json"}).code == 0);
  std::string text = fires::test::read_file(dir / "s.json");
  const auto at = text.find("\"version\": 1");
  REQUIRE(at != std::string::npos);
  fires::test::write_file(dir / "future.json", text.replace(at, 12, "\"version\": 7"));
  auto r = iss({"info", dir / "future.json", "--json"});
  CHECK(r.code == 2);
  CHECK(r.output.find("version 7 is newer than this program reads (1)") != std::string::npos);
  fires::test::write_file(dir / "junk.json", "garbage");
  r = iss({"info", dir / "junk.json"});
  CHECK(r.code == 2);
  CHECK(r.output.find("not a JSON session file") != std::string::npos);
  r = iss({"info", dir / "nothing.json"});
  CHECK(r.code == 2);
  // A future-version start for `run --in` is refused the same way, nothing written.
  r = iss({"run", dir / "s.yaml", "--in", dir / "future.json", "--out", dir / "o.json"});
  CHECK(r.code == 2);
  CHECK_FALSE(fs::exists(dir / "o.json"));
}
