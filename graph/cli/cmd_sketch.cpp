// `fires sketch`: the main job — a drawing session on the simulated pen, pen strokes in, a surface
// out. Launches config/sim-session.yaml with the session (docs/sessions.md), records the blob, IMU
// and pen-event streams, then writes the session's results into DIR (default session/): the ISS
// session file, surface.obj, network.obj, the renderer's PNGs, recording.db and report.json.
// Everything is written into DIR.partial-PID first and renamed over DIR at the end.
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>
#include <yaml-cpp/yaml.h>

#include "commands.hpp"
#include "fires/geometry/polyline_mesh_io.hpp"
#include "fires/geometry/reconstruction/export.hpp"
#include "fires/geometry/reconstruction/reconstruct.hpp"
#include "fires/geometry/simplify/triangle_bvh.hpp"
#include "fires/launch/launcher.hpp"
#include "fires/mesh_codec/surface_mesh_codec.hpp"
#include "fires/motion/session.hpp"
#include "fires/msgs/instants.hpp"
#include "fires/msgs/messages.hpp"
#include "fires/msgs/schema.hpp"
#include "fires/recording/recording.hpp"
#include "fires/sketch/measures.hpp"

#ifndef FIRES_SOURCE_DIR
#define FIRES_SOURCE_DIR "."
#endif

namespace fires::cli {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// A repository file: relative to the current directory, else to the source tree fires was built from.
std::string repo_file(const std::string& rel) {
  if (fs::exists(rel)) return fs::absolute(rel).string();
  const fs::path p = fs::path(FIRES_SOURCE_DIR) / rel;
  return fs::exists(p) ? p.string() : std::string();
}

std::int64_t clock_ns(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

template <typename T>
const T* verified(const recording::MessageView& m) {
  flatbuffers::Verifier v(m.payload.data(), m.payload.size());
  return v.VerifyBuffer<T>(nullptr) ? flatbuffers::GetRoot<T>(m.payload.data()) : nullptr;
}

json distances_mm(const sketch::DistanceSummary& d) {
  return {{"mean", d.mean * 1e3}, {"p95", d.p95 * 1e3}, {"max", d.max * 1e3}, {"samples", d.samples}};
}

json latency_ms(const sketch::PercentileSummary& p) {
  return {{"p50", p.p50 * 1e3}, {"p95", p.p95 * 1e3}, {"max", p.max * 1e3}, {"samples", p.samples}};
}

/// What the recording says about the run.
struct RunRecord {
  std::vector<std::int64_t> releases_ns, curves_ns;
  std::vector<sketch::Publication> networks, surfaces;
  std::optional<geometry::PolylineMesh> last_network;
  std::optional<mesh_codec::Surface> last_surface;
  struct Diag {
    std::string code, text, subject;
  };
  std::vector<Diag> editor_diagnostics;
  std::size_t curves = 0;
};

RunRecord read_run(const std::string& db) {
  recording::RecordingReader r(db);
  RunRecord out;
  auto id = [&](const char* name) {
    const auto* t = r.find_topic(name);
    return t ? t->id : -1;
  };
  const int events = id("pen/events"), network = id("editor/network"), surface = id("reconstructor/surface"),
            diags = id("editor/diagnostics"), curves = id("smoother/curves");
  std::vector<int> ids;
  for (int t : {events, network, surface, diags, curves})
    if (t >= 0) ids.push_back(t);
  auto cur = r.read(ids, 0, std::numeric_limits<std::int64_t>::max());
  recording::MessageView m;
  while (cur.next(m)) {
    if (m.topic == events) {
      if (const auto* e = verified<msgs::PenEvent>(m); e && e->kind() == msgs::PenEventKind::StrokeEnd)
        out.releases_ns.push_back(m.source_ns);  // = host_receive_ns live; offset like every time in a replay
    } else if (m.topic == network) {
      if (const auto* n = verified<msgs::PolylineMesh>(m)) {
        out.networks.push_back({m.publish_ns, n->revision(), 0});
        out.last_network = mesh_codec::from_message(*n);
      }
    } else if (m.topic == surface) {
      if (const auto* s = verified<msgs::SurfaceMesh>(m)) {
        out.surfaces.push_back({m.publish_ns, s->revision(), s->source_revision()});
        out.last_surface = mesh_codec::surface_from_message(*s);
      }
    } else if (m.topic == diags) {
      if (const auto* d = verified<msgs::Diagnostic>(m))
        out.editor_diagnostics.push_back({d->code() ? d->code()->str() : "", d->text() ? d->text()->str() : "",
                                          d->subject() ? d->subject()->str() : ""});
    } else if (m.topic == curves) {
      ++out.curves;
      out.curves_ns.push_back(m.publish_ns);
    }
  }
  return out;
}

/// Every recorded payload of one topic, its instants moved by `shift` ns (fires/msgs/instants.hpp),
/// each in 8-byte aligned storage.
struct Payloads {
  std::vector<std::vector<std::uint64_t>> words;
  std::vector<std::size_t> sizes;
  std::vector<std::int64_t> source_ns;
};

Payloads topic_payloads(const recording::RecordingReader& r, const std::string& topic, std::int64_t shift) {
  Payloads out;
  const auto* t = r.find_topic(topic);
  if (!t) return out;
  auto cur = r.read({t->id}, 0, std::numeric_limits<std::int64_t>::max());
  recording::MessageView m;
  while (cur.next(m)) {
    std::vector<std::uint64_t> w((m.payload.size() + 7) / 8);
    std::memcpy(w.data(), m.payload.data(), m.payload.size());
    auto* p = reinterpret_cast<std::uint8_t*>(w.data());
    if (!msgs::verify_by_name(t->decl.type, p, m.payload.size())) continue;
    if (shift != 0)
      msgs::remap_instants(t->decl.type, p, m.payload.size(), [shift](std::int64_t x) { return x + shift; });
    out.words.push_back(std::move(w));
    out.sizes.push_back(m.payload.size());
    out.source_ns.push_back(m.source_ns);
  }
  return out;
}

/// Stage by stage, how much of a replay's recording equals the live run's: per topic the message
/// counts, how many messages at the same position are byte-identical once the replay's instants are
/// moved back onto the live clock, and the first position that differs (null: none).
json compare_stages(const std::string& live_db, const std::string& replay_db) {
  const recording::RecordingReader live(live_db), rep(replay_db);
  // The replay moved every instant by one offset (cmd_replay.cpp): read it off the first left blob list.
  const auto l0 = topic_payloads(live, "blobleft/blobs", 0), r0 = topic_payloads(rep, "blobleft/blobs", 0);
  const std::int64_t offset = !l0.source_ns.empty() && !r0.source_ns.empty() ? r0.source_ns[0] - l0.source_ns[0] : 0;
  json out = {{"offset_ns", offset}};
  json stages = json::object();
  for (const char* topic : {"blobleft/blobs", "blobright/blobs", "pen/imu", "pen/events", "matcher/matches",
                            "triangulator/points", "identifier/pose", "fuser/pose", "smoother/strokes",
                            "smoother/curves", "editor/network", "reconstructor/surface"}) {
    const auto a = topic_payloads(live, topic, 0), b = topic_payloads(rep, topic, -offset);
    std::size_t same = 0;
    std::optional<std::size_t> first;
    for (std::size_t i = 0; i < std::min(a.sizes.size(), b.sizes.size()); ++i) {
      const bool eq = a.sizes[i] == b.sizes[i] && std::memcmp(a.words[i].data(), b.words[i].data(), a.sizes[i]) == 0;
      same += eq;
      if (!eq && !first) first = i;
    }
    if (!first && a.sizes.size() != b.sizes.size()) first = std::min(a.sizes.size(), b.sizes.size());
    stages[topic] = {{"live", a.sizes.size()},
                     {"replay", b.sizes.size()},
                     {"identical", same},
                     {"first_difference", first ? json(*first) : json(nullptr)}};
  }
  out["stages"] = stages;
  return out;
}

/// surface-<revision>.png files and when they were written (CLOCK_MONOTONIC ns, converted from
/// their modification time).
std::vector<std::pair<std::uint64_t, std::int64_t>> snapshots(const std::string& dir) {
  const std::int64_t offset = clock_ns(CLOCK_MONOTONIC) - clock_ns(CLOCK_REALTIME);
  std::vector<std::pair<std::uint64_t, std::int64_t>> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("surface-", 0) != 0 || e.path().extension() != ".png") continue;
    struct stat st {};
    if (::stat(e.path().c_str(), &st) != 0) continue;
    const std::int64_t real = static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
    try {
      out.push_back({std::stoull(name.substr(8)), real + offset});
    } catch (const std::exception&) {
    }
  }
  return out;
}

void write_text_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f << text;
    if (!f) throw std::runtime_error("cannot write " + tmp + " (" + std::strerror(errno) + ")");
  }
  fs::rename(tmp, path);
}

}  // namespace

int cmd_sketch(int argc, char** argv) {
  CLI::App app(
      "The main job: a drawing session on the simulated pen — pen strokes in, a surface out. Launches\n"
      "config/sim-session.yaml with the session, waits until it ends by itself, and leaves in DIR the ISS\n"
      "session file, surface.obj, network.obj, a PNG per reconstruction and final.png, recording.db (blobs,\n"
      "IMU, pen events) and report.json (strokes, accepted/rejected, network and surface sizes, genus,\n"
      "accuracy against the session's ground truth, release-to-surface latency). docs/sessions.md.",
      "fires sketch");
  std::string session = "charger", out = "session", graph = "config/sim-session.yaml";
  bool headless = false, json_out = false, record_frames = false;
  std::string method = "v2";
  std::string log_dir;
  app.add_option("--session", session, "charger, bottle, or a session file (.yaml)");
  app.add_option("--out", out, "output folder (replaced when the run succeeds)");
  app.add_option("--graph", graph, "the session graph");
  app.add_option("--method", method, "reconstruction: v2 (default) or v1")->check(CLI::IsMember({"v1", "v2"}));
  app.add_flag("--headless", headless, "no window even when $DISPLAY is set (PNGs only)");
  app.add_flag("--record-frames", record_frames, "also record the camera frames (≈ 1 GB a minute)");
  app.add_option("--log-dir", log_dir, "also write each node's output to DIR/NODE.log");
  app.add_flag("--json", json_out, "print report.json as the last stdout line");
  std::string replay;
  app.add_option("--replay", replay,
                 "re-run the session from a live run's recording.db: the pen driver and both blob detectors\n"
                 "replaced by the recorded IMU, pen events and blobs (--replace NODE=replay:DB); the report\n"
                 "compares the network and surface with the recording's")
      ->check(CLI::ExistingFile);
  if (int r = parse(app, argc, argv); r >= 0) return r;

  const bool is_file = session.find('/') != std::string::npos || fs::path(session).extension() == ".yaml";
  const std::string session_path = is_file ? (fs::exists(session) ? fs::absolute(session).string() : "")
                                           : repo_file("config/sessions/" + session + ".yaml");
  if (session_path.empty()) {
    std::cerr << "fires sketch: no session '" << session << "' (want charger, bottle or a session .yaml file)\n";
    return 2;
  }
  const std::string graph_path = repo_file(graph);
  if (graph_path.empty()) {
    std::cerr << "fires sketch: the session graph " << graph << " does not exist\n";
    return 2;
  }
  motion::Session s;
  motion::CompiledSession compiled;
  try {
    s = motion::Session::load(session_path);
    compiled = motion::compile_session(s);
  } catch (const std::invalid_argument& e) {
    std::cerr << "fires sketch: " << e.what() << "\n";
    return 2;
  }
  const double duration = compiled.motion.duration() + 0.5;
  const fs::path final_dir = fs::absolute(out);
  const fs::path work = final_dir.string() + ".partial-" + std::to_string(::getpid());
  std::error_code ec;
  fs::remove_all(work, ec);
  if (!fs::create_directories(work, ec) || ec) {
    std::cerr << "fires sketch: cannot create " << work.string() << " (" << ec.message() << ")\n";
    return 2;
  }
  std::cerr << "fires sketch: session '" << s.name << "' from " << session_path << ": " << s.strokes.size()
            << " strokes, " << std::lround(duration) << " s; results in " << final_dir.string() << "\n";

  launch::LaunchOptions o;
  o.graph_path = graph_path;
  o.ns = "sketch-" + std::to_string(::getpid());
  o.log_dir = log_dir;
  const std::string pen_link = (work / "pen.tty").string();
  const int frames = static_cast<int>(std::ceil(duration * 30));
  const bool window = !headless && std::getenv("DISPLAY") && *std::getenv("DISPLAY");
  o.sets = {"pensim.motion=" + session_path,
            "camleft.motion=" + session_path,
            "camright.motion=" + session_path,
            "pensim.duration=" + std::to_string(duration),
            "pensim.link=" + pen_link,
            "pen.device=" + pen_link,
            "camleft.fps=30",
            "camright.fps=30",
            "camleft.frames=" + std::to_string(frames),
            "camright.frames=" + std::to_string(frames),
            "editor.autosave=" + (work / "iss-session.json").string(),
            "renderer.out_dir=" + work.string(),
            "reconstructor.method=" + method,
            std::string("renderer.headless=") + (window ? "false" : "true")};
  o.record = (work / "recording.db").string();
  o.record_topics = {"blobleft/blobs",     "blobright/blobs",       "pen/imu",
                     "pen/events",         "smoother/curves",       "editor/network",
                     "editor/diagnostics", "reconstructor/surface", "reconstructor/diagnostics",
                     "matcher/matches",    "triangulator/points",   "identifier/pose",
                     "fuser/pose",         "smoother/strokes"};
  if (record_frames) {
    o.record_topics.push_back("camleft/frames");
    o.record_topics.push_back("camright/frames");
  }
  std::optional<RunRecord> live;
  if (!replay.empty()) {
    // The sources are the recording: the pen driver and both blob detectors are replaced by what
    // they published (--replace NODE=replay:DB), and the nodes that only fed them — the pen
    // simulator and both cameras — do not run at all: the replay runs a copy of the graph without
    // them (replay-graph.yaml in DIR), and the renderer without the simulator's ground truth.
    const std::string db = fs::absolute(replay).string();
    try {
      live = read_run(db);
    } catch (const std::exception& e) {
      std::cerr << "fires sketch: " << replay << ": " << e.what() << "\n";
      return 2;
    }
    const std::set<std::string> dropped{"pensim", "camleft", "camright"};
    try {
      YAML::Node g = YAML::LoadFile(graph_path);
      YAML::Node kept(YAML::NodeType::Sequence);
      for (YAML::Node n : g["nodes"]) {
        const std::string id = n["id"].as<std::string>();
        if (dropped.count(id)) continue;
        std::vector<std::string> unwired;  // inputs wired to a dropped node (the renderer's truth)
        if (n["inputs"] && n["inputs"].IsMap())
          for (const auto& in : n["inputs"])
            if (in.second.IsScalar() &&
                dropped.count(in.second.as<std::string>().substr(0, in.second.as<std::string>().find('/'))))
              unwired.push_back(in.first.as<std::string>());
        for (const auto& in : unwired) n["inputs"].remove(in);
        kept.push_back(n);
      }
      g["nodes"] = kept;
      YAML::Emitter e;
      e << g;
      const std::string derived = (work / "replay-graph.yaml").string();
      write_text_atomic(derived,
                        "# " + graph_path + " without the nodes a replay of " + db + " replaces\n" + e.c_str() + "\n");
      o.graph_path = derived;
    } catch (const std::exception& e) {
      std::cerr << "fires sketch: " << graph_path << ": " << e.what() << "\n";
      return 2;
    }
    for (const char* node : {"pen", "blobleft", "blobright"}) o.replaces.push_back(std::string(node) + "=replay:" + db);
    std::erase_if(o.sets, [&](const std::string& set) { return dropped.count(set.substr(0, set.find('.'))) > 0; });
    std::erase_if(o.record_topics, [](const std::string& t) { return t.find("frames") != std::string::npos; });
  }
  const int rc = launch::launch(o);
  if (rc != 0) {
    std::cerr << "fires sketch: the session graph ended with exit code " << rc << "; what it wrote is in "
              << work.string() << "\n";
    return rc == 2 ? 2 : 1;
  }

  try {
    RunRecord run = read_run(o.record);
    if (!run.last_network) throw std::runtime_error("the editor published no network");
    geometry::write_polyline_mesh_obj(*run.last_network, (work / "network.obj").string());
    if (!run.last_surface) run.last_surface.emplace();  // no surface published: an empty one
    const bool has_surface = run.last_surface->mesh.num_faces() > 0;
    if (has_surface) geometry::write_surface(run.last_surface->mesh, (work / "surface.obj").string());

    json rep;
    rep["session"] = s.name;
    rep["session_file"] = session_path;
    rep["stroke_budget"] = s.stroke_budget;
    rep["strokes"] = s.strokes.size();
    rep["releases"] = run.releases_ns.size();
    rep["curves"] = run.curves;
    std::size_t accepted = 0;
    json rejected = json::array(), diagnostics = json::array();
    for (const auto& d : run.editor_diagnostics) {
      diagnostics.push_back({{"code", d.code}, {"text", d.text}, {"tool", d.subject}});
      if (d.code == "applied") ++accepted;
      if (d.code.rfind("rejected", 0) == 0) rejected.push_back({{"reason", d.code}, {"text", d.text}});
    }
    rep["accepted"] = accepted;
    rep["rejected"] = rejected;
    rep["editor_diagnostics"] = diagnostics;
    const auto ns = run.last_network->stats();
    std::size_t sharp_curves = 0;
    for (const auto& [cid, info] : run.last_network->curves()) sharp_curves += info.sharpness > 0.5f;
    rep["network"] = {{"V", ns.vertices},
                      {"E", ns.edges},
                      {"F", ns.faces},
                      {"curves", ns.curves},
                      {"sharp_curves", sharp_curves},
                      {"boundary_loops", ns.boundary_loops},
                      {"revision", run.networks.back().revision}};
    const auto topo = sketch::surface_topology(run.last_surface->mesh);
    rep["surface"] = {{"V", topo.vertices},
                      {"F", topo.faces},
                      {"E", topo.edges},
                      {"boundary_loops", topo.boundary_loops},
                      {"components", topo.components},
                      {"euler_characteristic", topo.euler_characteristic},
                      {"method", run.last_surface->method},
                      {"subdivision", run.last_surface->subdivision}};
    rep["genus"] = topo.genus;

    std::cerr << "fires sketch: measuring the surface against the ground truth\n";
    sketch::SurfaceAccuracy acc;
    if (has_surface) {
      acc = sketch::measure_accuracy(run.last_surface->mesh, *s.truth);
      rep["surface_to_truth_mm"] = distances_mm(acc.surface_to_truth);
      rep["truth_to_surface_mm"] = distances_mm(acc.truth_to_surface);
    } else {
      rep["surface_to_truth_mm"] = nullptr;  // no surface to measure (the report says why: rejected)
      rep["truth_to_surface_mm"] = nullptr;
      rep["genus"] = nullptr;
    }
    const auto truth_net = sketch::network_from_true_curves(s, compiled);
    geometry::ReconstructionOptions truth_options;
    truth_options.method = geometry::parse_reconstruction_method(method);
    const auto truth_rec = geometry::reconstruct(truth_net.network, truth_options);
    const auto truth_acc = sketch::measure_accuracy(truth_rec.surface, *s.truth);
    rep["true_curves_surface_to_truth_mm"] = distances_mm(truth_acc.surface_to_truth);
    rep["true_curves_truth_to_surface_mm"] = distances_mm(truth_acc.truth_to_surface);
    rep["true_curves_rejected"] = truth_net.rejected;
    geometry::write_surface(truth_rec.surface, (work / "true-curves-surface.obj").string());

    const auto lat =
        sketch::stroke_latencies(run.releases_ns, run.curves_ns, run.networks, run.surfaces, snapshots(work.string()));
    std::vector<double> to_curve, to_network, to_surface, to_snapshot;
    // The parts of the budget (docs/latency-budget.md): each stage's share, stroke by stroke.
    std::vector<double> smoother, editor, reconstruction, render;
    json per = json::array();
    for (const auto& l : lat) {
      json j = {{"release_ns", l.release_ns}, {"network_revision", l.network_revision}};
      auto add = [&](const std::optional<double>& v, std::vector<double>& all, const char* key) {
        if (!v) return;
        all.push_back(*v);
        j[key] = *v * 1e3;
      };
      add(l.to_curve_s, to_curve, "to_curve_ms");
      add(l.to_network_s, to_network, "to_network_ms");
      add(l.to_surface_s, to_surface, "to_surface_ms");
      add(l.to_snapshot_s, to_snapshot, "to_snapshot_ms");
      if (l.to_curve_s) smoother.push_back(*l.to_curve_s);
      if (l.to_curve_s && l.to_network_s) editor.push_back(*l.to_network_s - *l.to_curve_s);
      if (l.to_network_s && l.to_surface_s) reconstruction.push_back(*l.to_surface_s - *l.to_network_s);
      if (l.to_surface_s && l.to_snapshot_s) render.push_back(*l.to_snapshot_s - *l.to_surface_s);
      per.push_back(j);
    }
    rep["release_to_curve_ms"] = latency_ms(sketch::percentiles(to_curve));
    rep["release_to_network_ms"] = latency_ms(sketch::percentiles(to_network));
    rep["release_to_surface_ms"] = latency_ms(sketch::percentiles(to_surface));
    rep["release_to_snapshot_ms"] = latency_ms(sketch::percentiles(to_snapshot));
    rep["latency_parts_ms"] = {{"smoother", latency_ms(sketch::percentiles(smoother))},
                               {"editor", latency_ms(sketch::percentiles(editor))},
                               {"reconstruction", latency_ms(sketch::percentiles(reconstruction))},
                               {"render_png", latency_ms(sketch::percentiles(render))}};
    rep["per_stroke"] = per;
    if (live) {
      // Replay: the same network and surface as the live run's?
      json cmp;
      const auto lns = live->last_network ? live->last_network->stats() : geometry::PolylineMeshStats{};
      cmp["network_same_counts"] =
          lns.vertices == ns.vertices && lns.edges == ns.edges && lns.faces == ns.faces && lns.curves == ns.curves;
      if (live->last_surface && live->last_surface->mesh.points.size() == run.last_surface->mesh.points.size() &&
          live->last_surface->mesh.face_vertices == run.last_surface->mesh.face_vertices) {
        double dmax = 0;
        for (std::size_t i = 0; i < run.last_surface->mesh.points.size(); ++i)
          dmax = std::max(dmax, (run.last_surface->mesh.points[i] - live->last_surface->mesh.points[i]).norm());
        cmp["surface_same_topology"] = true;
        cmp["surface_max_vertex_distance_m"] = dmax;
      } else {
        cmp["surface_same_topology"] = false;
      }
      if (live->last_surface && has_surface && live->last_surface->mesh.num_faces() > 0) {
        const geometry::TriangleBVH tree(live->last_surface->mesh.points, [&] {
          std::vector<std::array<int, 3>> t;
          const auto& m = live->last_surface->mesh;
          for (int f = 0; f < m.num_faces(); ++f)
            for (std::size_t k = 1; k + 1 < m.face(f).size(); ++k)
              t.push_back({m.face(f)[0], m.face(f)[k], m.face(f)[k + 1]});
          return t;
        }());
        double dmax = 0;
        for (const auto& p : run.last_surface->mesh.points)
          dmax = std::max(dmax, std::sqrt(tree.closest(p).distance_sq));
        cmp["surface_to_live_surface_max_m"] = dmax;
      }
      try {
        cmp.update(compare_stages(fs::absolute(replay).string(), o.record));
      } catch (const std::exception& e) {
        cmp["stages"] = e.what();
      }
      rep["replay"] = cmp;
      rep["replay_of"] = fs::absolute(replay).string();
    }
    write_text_atomic((work / "report.json").string(), rep.dump(2) + "\n");

    fs::remove(work / "pen.tty", ec);
    fs::remove_all(final_dir, ec);
    fs::rename(work, final_dir);

    char line[512];
    std::snprintf(line, sizeof line,
                  "fires sketch: %s: %zu strokes, %zu accepted, %zu rejected; network V%zu E%zu F%zu; surface V%zu "
                  "F%zu genus %ld; surface->truth mean %.2f p95 %.2f max %.2f mm (true curves: mean %.2f); "
                  "release->surface p95 %.0f ms, ->snapshot p95 %.0f ms; %s",
                  s.name.c_str(), s.strokes.size(), accepted, rejected.size(), ns.vertices, ns.edges, ns.faces,
                  topo.vertices, topo.faces, topo.genus, acc.surface_to_truth.mean * 1e3,
                  acc.surface_to_truth.p95 * 1e3, acc.surface_to_truth.max * 1e3, truth_acc.surface_to_truth.mean * 1e3,
                  sketch::percentiles(to_surface).p95 * 1e3, sketch::percentiles(to_snapshot).p95 * 1e3,
                  (final_dir / "report.json").c_str());
    std::cout << line << "\n";
    if (json_out) std::cout << rep.dump() << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "fires sketch: " << e.what() << "; what the run wrote is in " << work.string() << "\n";
    return 1;
  }
}

}  // namespace fires::cli
