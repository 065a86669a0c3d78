// chaos-soak — the live tracking graph (config/sim-tracking.yaml, unchanged) recorded with
// `fires launch --record`, while a seeded schedule SIGKILLs and SIGSTOPs its non-source nodes
// (fires/chaos/chaos.hpp has the schedule and the measures; this file only wires them).
//
//   build/bin/chaos-soak [--seconds S] [--seed N] [--graph FILE] [--spacing S] [--nodes A,B] [--out DIR] [--json]
//
// A stopped node is never continued: the launcher's health check kills and restarts it. Per fault
// it measures the recovery (fault → first valid fused pose captured after it, tapped on
// fuser/pose), the node's own first output after it, and the curves drawn after each recovery
// (tapped on smoother/curves); the next fault waits for such a curve (at most 20 s). After the
// run: no process of the graph left (the process table), and the recording's per-topic counts
// against the publishers' stats (`fires info --json`, the launcher's summary). Progress on
// stderr; with --json the last stdout line is the summary.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <zmq.hpp>

#include "fires/args/parse.hpp"
#include "fires/chaos/chaos.hpp"
#include "fires/launch/discovery.hpp"
#include "fires/launch/process.hpp"
#include "fires/msgs/messages.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/wire.hpp"

using namespace fires;
using namespace fires::runtime;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// The non-source nodes faulted, and the topic that shows each is back.
const std::vector<std::pair<std::string, std::string>> kFaulted = {
    {"matcher", "matcher/matches"},         {"triangulator", "triangulator/points"},
    {"identifier", "identifier/pose"},      {"fuser", "fuser/pose"},
    {"smoother", "smoother/preview"},       {"recorder", "recorder/_stats"},
    {"fires_record", "fires_record/_stats"}};

std::string self_dir() {
  std::error_code ec;
  const auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : p.parent_path().string();
}

/// Processes whose command line names the namespace (every node gets --namespace NS).
std::vector<pid_t> processes_of_namespace(const std::string& ns) {
  std::vector<pid_t> out;
  const std::string needle = std::string("--namespace") + '\0' + ns + '\0';
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename();
    if (name.empty() || !std::all_of(name.begin(), name.end(), ::isdigit)) continue;
    const pid_t pid = std::stoi(name);
    if (pid == ::getpid()) continue;
    std::ifstream f(e.path() / "cmdline", std::ios::binary);
    const std::string cmd((std::istreambuf_iterator<char>(f)), {});
    if (cmd.find(needle) != std::string::npos) out.push_back(pid);
  }
  return out;
}

bool pid_exists(pid_t p) { return ::kill(p, 0) == 0 || errno == EPERM; }

/// A zombie (exited, never reaped) whose command name is one of the graph's programs.
bool graph_zombie(pid_t p) {
  std::ifstream f("/proc/" + std::to_string(p) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(f)), {});
  const auto open = stat.find('('), close = stat.rfind(')');
  if (open == std::string::npos || close == std::string::npos || close + 2 >= stat.size()) return false;
  return stat[close + 2] == 'Z' && stat.compare(open + 1, 5, "fires") == 0;
}

json opt(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

}  // namespace

int main(int argc, char** argv) {
  double seconds = 600, spacing = 9.5;
  std::uint64_t seed = 1;
  std::string graph = FIRES_SOURCE_DIR "/config/sim-tracking.yaml", out_dir;
  bool json_out = false;
  CLI::App app(
      "chaos soak of the live tracking graph: seeded SIGKILL/SIGSTOP of its non-source nodes while it runs\n"
      "and records (fires launch --record); recovery per fault, curves, leftovers, recording counts",
      "chaos-soak");
  app.add_option("--seconds", seconds, "length of the soak after the graph is ready, s")
      ->capture_default_str()
      ->check(CLI::Range(20.0, 86400.0));
  app.add_option("--seed", seed, "seed of the fault schedule")->capture_default_str();
  app.add_option("--graph", graph, "the graph to run (its nodes must include the faulted ones)")->capture_default_str();
  app.add_option("--spacing", spacing, "planned time between faults, s")
      ->capture_default_str()
      ->check(CLI::Range(2.0, 600.0));
  std::vector<std::string> nodes;
  app.add_option("--nodes", nodes, "nodes to fault (default: all seven non-source nodes)")->delimiter(',');
  app.add_option("--out", out_dir, "directory for the run's files (default: a new one under /tmp)");
  app.add_flag("--json", json_out, "print a JSON summary as the last stdout line");
  if (const int code = fires::args::parse(app, argc, argv); code >= 0) return code;
  if (!fs::is_regular_file(graph)) {
    std::cerr << "chaos-soak: graph file " << graph << " does not exist\n";
    return 2;
  }
  const std::string tag = fmt::format("{}-{}", ::getpid(), seed);
  if (out_dir.empty()) out_dir = "/tmp/chaos-soak-" + tag;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) {
    std::cerr << "chaos-soak: cannot create " << out_dir << ": " << ec.message() << "\n";
    return 2;
  }
  const std::string ns = "chaos-" + tag, tty = out_dir + "/pen.tty", curves = out_dir + "/curves.jsonl",
                    rec = out_dir + "/recording.db";
  const std::string fires_bin = self_dir() + "/fires";
  auto progress = [](const std::string& s) { std::cerr << "chaos-soak: " << s << std::endl; };

  try {
    chaos::ScheduleOptions so;
    so.seconds = seconds;
    so.seed = seed;
    so.spacing_s = spacing;
    for (const auto& [n, t] : kFaulted)
      if (nodes.empty() || std::find(nodes.begin(), nodes.end(), n) != nodes.end()) so.nodes.push_back(n);
    for (const auto& n : nodes)
      if (std::none_of(kFaulted.begin(), kFaulted.end(), [&](const auto& f) { return f.first == n; })) {
        std::cerr << "chaos-soak: --nodes: '" << n << "' is not one of the faulted nodes (matcher, triangulator, "
                  << "identifier, fuser, smoother, recorder, fires_record)\n";
        return 2;
      }
    const auto schedule = chaos::make_schedule(so);

    launch::SpawnOptions sp;
    sp.argv = {fires_bin,
               "launch",
               graph,
               "--namespace",
               ns,
               "--record",
               rec,
               "--record-overwrite",
               "--json",
               "--set",
               "pensim.link=" + tty,
               "--set",
               "pen.device=" + tty,
               "--set",
               "recorder.path=" + curves};
    sp.merge_stderr = true;
    progress("launching " + graph + " (namespace " + ns + ", files in " + out_dir + "), " +
             std::to_string(schedule.size()) + " faults planned over " + fmt::format("{:.0f}", seconds) + " s");
    launch::Subprocess launcher(sp);
    std::string log;
    std::size_t parsed = 0;
    std::map<std::string, pid_t> current;  // node → its latest pid, from the launcher's "started" lines
    std::map<std::string, int> starts;
    std::set<pid_t> all_pids;
    const std::regex started_re(R"(\[fires\] started (\S+) \(pid (\d+)\))");
    auto pump = [&] {
      launch::read_available(launcher.stdout_fd(), log);
      const auto nl = log.rfind('\n');
      if (nl == std::string::npos || nl < parsed) return;
      const std::string fresh = log.substr(parsed, nl + 1 - parsed);
      parsed = nl + 1;
      for (std::sregex_iterator it(fresh.begin(), fresh.end(), started_re), end; it != end; ++it) {
        const pid_t p = std::stoi((*it)[2]);
        current[(*it)[1]] = p;
        ++starts[(*it)[1]];
        all_pids.insert(p);
      }
    };
    const auto t_launch = now_ns();
    while (log.find("graph ready") == std::string::npos) {
      pump();
      if (!launcher.running()) throw std::runtime_error("the graph stopped before it was ready:\n" + log);
      if (now_ns() - t_launch > 60'000'000'000)
        throw std::runtime_error("the graph was not ready within 60 s:\n" + log);
      ::usleep(20000);
    }
    // The taps: fused poses, curves, and each faulted node's own output.
    auto subscribe = [&](const std::string& topic) {
      std::string err;
      const auto loc = launch::locate_topic(topic, "", ns, err);
      if (!loc) throw std::runtime_error("cannot find " + topic + ": " + err);
      return std::make_unique<TopicSubscriber>(loc->topic, loc->endpoint, "", "chaos-soak-" + tag + "/" + topic, 10000);
    };
    std::vector<std::unique_ptr<TopicSubscriber>> subs;
    subs.push_back(subscribe("fuser/pose"));
    subs.push_back(subscribe("smoother/curves"));
    std::vector<std::string> sub_node = {"fuser", ""};
    for (const auto& [n, t] : kFaulted)
      if (t != "fuser/pose") {
        subs.push_back(subscribe(t));
        sub_node.push_back(n);
      }
    std::vector<zmq::pollitem_t> items;
    for (auto& s : subs) items.push_back({static_cast<void*>(s->socket()), 0, ZMQ_POLLIN, 0});

    chaos::RecoveryTracker tracker;
    std::map<std::string, std::int64_t> last_fault_at;
    std::uint64_t poses = 0;
    const auto t0 = now_ns();
    const auto t_end = t0 + s_to_ns(seconds);
    std::size_t next = 0;
    std::int64_t fault_ns = 0;
    int fault_starts = 0;               // the faulted node's "started" count at the fault
    constexpr double kGiveUpS = 30;     // a fault not recovered by then is counted unrecovered
    constexpr double kCurveWaitS = 20;  // > two stroke cycles of the built-in motion (≈ 8.2 s each)
    while (now_ns() < t_end && launcher.running()) {
      pump();
      zmq::poll(items.data(), items.size(), std::chrono::milliseconds(10));
      for (std::size_t i = 0; i < subs.size(); ++i)
        while (auto ev = subs[i]->receive()) {
          if (ev->kind != EventKind::Data) continue;
          const auto* env = ev->data->envelope;
          if (i == 0) {
            const auto* p = flatbuffers::GetRoot<msgs::PenPose>(ev->data->payload);
            ++poses;
            tracker.pose(ev->data->receive_ns, env->source_ns(), p->valid());
          } else if (i == 1) {
            const auto* c = flatbuffers::GetRoot<msgs::SmoothedCurve>(ev->data->payload);
            tracker.curve(ev->data->receive_ns, c->begin_ns());
          }
          if (!sub_node[i].empty() && env->publish_ns() > last_fault_at[sub_node[i]])
            tracker.node_output(sub_node[i], ev->data->receive_ns);
        }
      const auto now = now_ns();
      if (fault_ns && !tracker.recovered() && ns_to_s(now - fault_ns) > kGiveUpS) {
        progress("fault " + std::to_string(tracker.faults().size()) + " not recovered within 30 s");
        tracker.give_up();
      }
      if (next >= schedule.size() || !tracker.recovered()) continue;
      const auto& f = schedule[next];
      if (ns_to_s(now - t0) < f.at_s) continue;
      // No fault starts in the cool-down: the curves after the last fault are drawn then.
      if (ns_to_s(now - t0) > seconds - so.cooldown_s) {
        progress(fmt::format("{} planned fault(s) left out: the cool-down of {:.0f} s began", schedule.size() - next,
                             so.cooldown_s));
        next = schedule.size();
        continue;
      }
      // Strokes drawn after the recovery must have become a curve (or kCurveWaitS passed) first,
      // so every fault shows whether curves come back.
      if (!tracker.faults().empty()) {
        const auto& prev = tracker.faults().back();
        if (prev.recovered_ns && tracker.curves_after_each().back() == 0 &&
            ns_to_s(now - *prev.recovered_ns) < kCurveWaitS)
          continue;
      }
      // The previous faulted node must be running again (restarted) before the next fault.
      if (fault_ns && next > 0 && starts[schedule[next - 1].node] <= fault_starts) continue;
      const auto it = current.find(f.node);
      if (it == current.end()) throw std::runtime_error("the launcher never started node '" + f.node + "'");
      fault_starts = starts[f.node];
      fault_ns = now_ns();
      ::kill(it->second, f.kind == chaos::FaultKind::Kill ? SIGKILL : SIGSTOP);
      last_fault_at[f.node] = fault_ns;
      tracker.fault(f.node, f.kind, fault_ns);
      ++next;
      const auto& prev = tracker.faults();
      std::string last;
      if (prev.size() >= 2) {
        const auto r = prev[prev.size() - 2].recovery_s();
        last = r ? fmt::format("; previous recovered in {:.2f} s", *r) : "; previous not recovered";
      }
      progress(fmt::format("{:.1f} s: fault {}/{}: {} {} (pid {}){}", ns_to_s(fault_ns - t0), next, schedule.size(),
                           chaos::to_string(f.kind), f.node, it->second, last));
    }
    const bool launcher_died = !launcher.running();
    // Stop the graph as a user does (SIGINT), then look for anything left.
    progress("stopping the graph (SIGINT)");
    launcher.signal(SIGINT);
    std::optional<int> st;
    for (int i = 0; i < 300 && !(st = launcher.wait_for(0.1)); ++i) pump();
    pump();
    launch::read_available(launcher.stdout_fd(), log);
    ::usleep(200'000);
    int leftover = 0;
    std::vector<std::string> leftovers;
    for (pid_t p : processes_of_namespace(ns)) {
      ++leftover;
      leftovers.push_back(std::to_string(p));
    }
    for (pid_t p : all_pids)
      if (pid_exists(p) && std::find(leftovers.begin(), leftovers.end(), std::to_string(p)) == leftovers.end()) {
        // A reused pid is not ours: count it when its command line is a graph node's, or it is a
        // zombie of a graph program (a zombie has no command line).
        std::ifstream f("/proc/" + std::to_string(p) + "/cmdline", std::ios::binary);
        const std::string cmd((std::istreambuf_iterator<char>(f)), {});
        if (cmd.find(ns) != std::string::npos || graph_zombie(p)) {
          ++leftover;
          leftovers.push_back(std::to_string(p));
        }
      }
    for (const auto& p : leftovers) progress("left over: pid " + p);

    // The launcher's summary: each publisher's final count, where it never restarted.
    std::map<std::string, std::uint64_t> publisher_count;
    {
      json summary;
      std::istringstream is(log);
      for (std::string line; std::getline(is, line);)
        if (line.starts_with("{\"exit_code\"") || line.starts_with("{\"graph\""))
          summary = json::parse(line, nullptr, false);
      std::set<std::string> restarted;
      if (summary.contains("nodes"))
        for (const auto& n : summary["nodes"])
          if (n.value("restarts", 0) > 0) restarted.insert(n.value("id", ""));
      if (summary.contains("topics"))
        for (const auto& t : summary["topics"])
          if (t.value("direction", "") == "out" && !restarted.count(t.value("node", "")))
            publisher_count[t.value("topic", "")] = t.value("messages", std::uint64_t{0});
    }
    // The recording, as `fires info` reads it.
    const auto info = launch::run_capture({fires_bin, "info", rec, "--json"}, 120);
    std::vector<chaos::TopicAccount> accounts;
    json info_json;
    {
      std::istringstream is(info.out);
      for (std::string line; std::getline(is, line);)
        if (line.starts_with("{")) info_json = json::parse(line, nullptr, false);
    }
    if (!info_json.contains("topics"))
      throw std::runtime_error("fires info " + rec + " failed:\n" + info.out + info.err);
    for (const auto& t : info_json["topics"]) {
      const std::string name = t.value("topic", "");
      if (name.ends_with("/_stats") || name.ends_with("/_diag")) continue;  // never end: no published count
      chaos::TopicAccount a;
      a.topic = name;
      a.stored = t.value("messages", std::uint64_t{0});
      a.lost = t.value("lost", std::uint64_t{0});
      a.overflow = t.value("overflow", std::uint64_t{0});
      if (t.contains("published") && t["published"].is_number()) a.published = t["published"].get<std::uint64_t>();
      if (auto it = publisher_count.find(name); it != publisher_count.end()) a.publisher_messages = it->second;
      accounts.push_back(a);
    }
    const auto counts = chaos::check_counts(accounts);
    for (const auto& p : counts.problems) progress("counts: " + p);

    const auto& faults = tracker.faults();
    // The curve recorder's file keeps what it held before its faults (a restarted recorder goes
    // on with the file): at least every curve tapped before its last fault is in it.
    int curves_in_file = 0;
    {
      std::ifstream f(curves);
      for (std::string line; std::getline(f, line);) {
        const auto j = json::parse(line, nullptr, false);
        if (j.is_object() && j.value("type", "") == "curve") ++curves_in_file;
      }
    }
    std::int64_t last_recorder_fault = 0;
    for (const auto& f : faults)
      if (f.node == "recorder") last_recorder_fault = f.at_ns;
    const int curves_before_recorder_fault = tracker.curves_received_before(last_recorder_fault);
    const bool curve_file_kept = curves_in_file >= curves_before_recorder_fault;
    if (!curve_file_kept)
      progress(fmt::format("{} has {} curves, fewer than the {} tapped before the curve recorder's last fault", curves,
                           curves_in_file, curves_before_recorder_fault));
    const auto kills = chaos::summarize(faults, chaos::FaultKind::Kill);
    const auto stops = chaos::summarize(faults, chaos::FaultKind::Stop);
    const auto all = chaos::summarize(faults, std::nullopt);
    const auto after_each = tracker.curves_after_each();
    int recovered = 0;
    json per_fault = json::array();
    std::cout << fmt::format("{:>3} {:>8} {:<13} {:<5} {:>10} {:>10} {:>7}\n", "#", "at_s", "node", "kind",
                             "recovery_s", "node_back_s", "curves");
    for (std::size_t i = 0; i < faults.size(); ++i) {
      const auto& f = faults[i];
      recovered += f.recovered_ns.has_value();
      const auto back = f.node_back_ns ? std::optional<double>(ns_to_s(*f.node_back_ns - f.at_ns)) : std::nullopt;
      std::cout << fmt::format("{:>3} {:>8.1f} {:<13} {:<5} {:>10} {:>10} {:>7}\n", i + 1, ns_to_s(f.at_ns - t0),
                               f.node, chaos::to_string(f.kind),
                               f.recovery_s() ? fmt::format("{:.3f}", *f.recovery_s()) : "-",
                               back ? fmt::format("{:.3f}", *back) : "-", after_each[i]);
      per_fault.push_back({{"at_s", ns_to_s(f.at_ns - t0)},
                           {"node", f.node},
                           {"kind", chaos::to_string(f.kind)},
                           {"recovery_s", opt(f.recovery_s())},
                           {"node_back_s", opt(back)},
                           {"curves_after", after_each[i]}});
    }
    const int exit_status = st ? launch::exit_code_of(*st) : -1;
    json accounts_json = json::array();
    for (const auto& a : accounts)
      accounts_json.push_back(
          {{"topic", a.topic},
           {"stored", a.stored},
           {"lost", a.lost},
           {"overflow", a.overflow},
           {"published", a.published ? json(*a.published) : json(nullptr)},
           {"publisher_messages", a.publisher_messages ? json(*a.publisher_messages) : json(nullptr)}});
    json result = {{"experiment", "chaos-soak"},
                   {"graph", graph},
                   {"seed", seed},
                   {"seconds", seconds},
                   {"faults", faults.size()},
                   {"kills", kills.n},
                   {"stops", stops.n},
                   {"recovered", recovered},
                   {"kill_recovery_p50_s", opt(kills.p50)},
                   {"kill_recovery_p95_s", opt(kills.p95)},
                   {"kill_recovery_max_s", opt(kills.max)},
                   {"stop_recovery_p50_s", opt(stops.p50)},
                   {"stop_recovery_p95_s", opt(stops.p95)},
                   {"stop_recovery_max_s", opt(stops.max)},
                   {"recovery_max_s", opt(all.max)},
                   {"stop_handling", "SIGSTOP, never SIGCONT: the launcher's health check kills and restarts the node"},
                   {"poses", poses},
                   {"curves", tracker.curves()},
                   {"curves_after_last_fault", tracker.curves_after_last_fault()},
                   {"curves_in_file", curves_in_file},
                   {"curves_before_recorder_fault", curves_before_recorder_fault},
                   {"curve_file_kept", curve_file_kept},
                   {"leftover_processes", leftover},
                   {"counts_consistent", counts.consistent && counts.checked > 0},
                   {"topics_checked", counts.checked},
                   {"topics_unknown", counts.unknown},
                   {"count_problems", counts.problems},
                   {"launcher_exit_code", exit_status},
                   {"launcher_died_early", launcher_died},
                   {"recording", rec},
                   {"segments", info_json.value("segments", 1)},
                   {"closed_cleanly", info_json.value("closed_cleanly", false)},
                   {"per_fault", per_fault},
                   {"topics", accounts_json}};
    {
      std::ofstream f(out_dir + "/launcher.log");
      f << log;
    }
    std::cout << fmt::format(
        "faults {} ({} kills, {} stops), recovered {}; kill recovery p50 {} p95 {} s, stop p95 {} s, max {} s; "
        "curves {} ({} after the last fault); leftover processes {}; counts consistent: {} ({} topics checked, {} "
        "unknown); launcher exit {}\n",
        faults.size(), kills.n, stops.n, recovered, kills.p50 ? fmt::format("{:.3f}", *kills.p50) : "-",
        kills.p95 ? fmt::format("{:.3f}", *kills.p95) : "-", stops.p95 ? fmt::format("{:.3f}", *stops.p95) : "-",
        all.max ? fmt::format("{:.3f}", *all.max) : "-", tracker.curves(), tracker.curves_after_last_fault(), leftover,
        counts.consistent && counts.checked > 0 ? "yes" : "no", counts.checked, counts.unknown, exit_status);
    if (json_out) std::cout << result.dump() << std::endl;
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "chaos-soak: " << e.what() << "\n";
    return 1;
  }
}
