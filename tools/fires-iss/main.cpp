// fires-iss — scripted interactive surface sketching (thesis §5) and session information.
//
//   fires-iss run SCRIPT.yaml --out SESSION.json [--obj NET.obj] [--in START.json] [--json]
//   fires-iss info SESSION.json [--json]
//
// `run` applies the script's operations to a new session (or to START.json), writes the session
// file (and the curves as OBJ) atomically, reports every rejected operation on stderr and goes on.
// Script format: docs/iss-scripts.md; rules and tolerances: docs/iss.md.
// Exit codes: 0 success (rejected operations included), 2 bad usage or input (a malformed script
// names FILE:LINE; a bad session file; one sentence on stderr, no output written), 1 internal
// failure. --json prints one JSON object as the last stdout line. Runs over a second report
// progress on stderr.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <iostream>

#include "fires/geometry/iss/session.hpp"
#include "fires/geometry/polyline_mesh_io.hpp"
#include "script.hpp"

using namespace fires::geometry;
using namespace fires::geometry::iss;
using json = nlohmann::ordered_json;

namespace {

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

json counts(const PolylineMesh& m) {
  const auto s = m.stats();
  const auto v = m.validate();
  json j;
  j["vertices"] = s.vertices;
  j["edges"] = s.edges;
  j["faces"] = s.faces;
  j["polylines"] = s.polylines;
  j["curves"] = s.curves;
  j["boundary_loops"] = s.boundary_loops;
  j["euler_characteristic"] = s.euler_characteristic;
  j["components"] = s.components;
  j["consistently_oriented"] = s.consistently_oriented;
  j["invariants_ok"] = v.ok;
  if (!v.ok) j["invariant_violated"] = v.message;
  return j;
}

std::string summary(const PolylineMesh& m) {
  const auto s = m.stats();
  return std::to_string(s.vertices) + " vertices, " + std::to_string(s.edges) + " edges, " + std::to_string(s.faces) +
         " faces, " + std::to_string(s.boundary_loops) + " boundary loops, chi " +
         std::to_string(s.euler_characteristic);
}

int run(const std::string& script_path, const std::string& out, const std::string& obj, const std::string& start,
        bool want_json) {
  const auto t0 = std::chrono::steady_clock::now();
  fires::iss_tool::Script script;
  IssSession session;
  try {
    script = fires::iss_tool::read_script(script_path);
    if (!start.empty()) {
      const IssSession loaded = IssSession::load(start);
      session =
          IssSession(loaded.network(), fires::iss_tool::apply_tolerances(script, loaded.tolerances(), script_path));
    } else {
      session = IssSession(PolylineMesh{}, fires::iss_tool::apply_tolerances(script, IssTolerances{}, script_path));
    }
  } catch (const fires::iss_tool::ScriptError& e) {
    throw UsageError(e.what());
  } catch (const SessionError& e) {
    throw UsageError(e.what());
  }
  json rejected = json::array();
  std::size_t applied = 0;
  double last_progress = 0.0;
  const std::size_t n = script.operations.size();
  for (std::size_t i = 0; i < n; ++i) {
    const auto& so = script.operations[i];
    const OpOutcome o = session.apply(so.op);
    if (o.applied) {
      ++applied;
    } else {
      std::cerr << "fires-iss: " << script_path << ":" << so.line << ": operation " << i + 1 << " (" << o.op
                << ") rejected [" << o.rule << "]: " << o.text << "\n";
      rejected.push_back({{"index", i}, {"op", o.op}, {"rule", o.rule}, {"text", o.text}, {"line", so.line}});
    }
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (t > 1.0 && (t - last_progress > 0.5 || i + 1 == n)) {
      std::cerr << "fires-iss: " << i + 1 << "/" << n << " operations\n";
      last_progress = t;
    }
  }
  const auto check = session.network().validate();
  if (!check.ok) {
    std::cerr << "fires-iss: internal error: the network is invalid after the script (" << check.message << ").\n";
    return 1;
  }
  try {
    session.save(out);
    if (!obj.empty()) write_polyline_mesh_obj(session.network(), obj);
  } catch (const SessionError& e) {
    throw UsageError(e.what());
  } catch (const PolylineMeshFormatError& e) {
    throw UsageError(e.what());
  }
  std::cout << "fires-iss: " << applied << " of " << n << " operations applied, " << rejected.size() << " rejected; "
            << summary(session.network()) << "; wrote " << out << (obj.empty() ? "" : " and " + obj) << "\n";
  if (want_json) {
    json j = counts(session.network());
    j["operations"] = n;
    j["applied"] = applied;
    j["rejected"] = std::move(rejected);
    j["out"] = out;
    std::cout << j.dump() << "\n";
  }
  return 0;
}

int info(const std::string& path, bool want_json) {
  IssSession s;
  try {
    s = IssSession::load(path);
  } catch (const SessionError& e) {
    throw UsageError(e.what());
  }
  const auto& m = s.network();
  std::size_t sharp = 0, generated = 0;
  for (const auto& [id, c] : m.curves()) {
    sharp += c.sharpness >= 0.5f ? 1 : 0;
    generated += c.kind == CurveKind::kGenerated ? 1 : 0;
  }
  std::cout << path << ": " << summary(m) << ", " << m.curves().size() << " curves (" << sharp << " sharp, "
            << generated << " generated)\n";
  if (want_json) {
    json j = counts(m);
    j["version"] = kSessionFormatVersion;
    j["sharp_curves"] = sharp;
    j["generated_curves"] = generated;
    j["tolerances"] = {{"intersect", s.tolerances().intersect},
                       {"snap", s.tolerances().snap},
                       {"snap_mode", s.tolerances().snap_mode},
                       {"spacing", s.tolerances().spacing}};
    std::cout << j.dump() << "\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "fires-iss: scripted interactive surface sketching (thesis §5) and session information.\n"
      "Exit codes: 0 success, 2 bad usage or input, 1 internal failure."};
  app.require_subcommand(1);
  std::string script, out, obj, start, session;
  bool run_json = false, info_json = false;
  auto* r = app.add_subcommand("run", "apply a script of ISS operations and write the session file");
  r->add_option("SCRIPT", script, "the script (YAML, docs/iss-scripts.md)")->required();
  r->add_option("--out", out, "session file to write (JSON)")->required();
  r->add_option("--obj", obj, "also write the curves as OBJ polylines");
  r->add_option("--in", start, "start from this session file instead of an empty one");
  r->add_flag("--json", run_json, "print one JSON summary object as the last stdout line");
  auto* i = app.add_subcommand("info", "print the counts and topology of a session file");
  i->add_option("SESSION", session, "session file")->required();
  i->add_flag("--json", info_json, "print one JSON object as the last stdout line");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::CallForAllHelp& e) {
    std::cout << app.help("", CLI::AppFormatMode::All);
    return 0;
  } catch (const CLI::ParseError& e) {
    std::cerr << "fires-iss: " << e.what() << " (fires-iss --help)\n";
    return 2;
  }
  try {
    if (*r) return run(script, out, obj, start, run_json);
    return info(session, info_json);
  } catch (const UsageError& e) {
    std::cerr << "fires-iss: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "fires-iss: internal error: " << e.what() << "\n";
    return 1;
  }
}
