// latency-test — capture-to-preview latency of the running tracking chain
// (config/sim-tracking.yaml) at several camera rates on the simulated rig.
//
// For each rate the graph is launched (`fires launch`, its own namespace and pen tty) with the
// pen drawing a figure-eight; the tool subscribes to every stage's output like `fires tap` and
// measures, per message, now − source_ns (source_ns = the capture instant of the oldest sensor
// data used: the earlier camera's exposure start). Three figures per rate for the smoothed preview:
//   total           now − source_ns at the tool (p50_ms, p99_ms, max_ms);
//   after exposure  preview publish − the instant both frames of the pair were complete
//                   (source_ns + the pair's exposure offset + the exposure time): the processes
//                   plus the camera's readout/rendering (pipeline_added_*);
//   pipeline        preview publish − the publish of the later of the pair's two camera frames:
//                   only what the graph's processes add (pipeline_*), neither exposure nor readout
//                   (the synthetic camera's rendering, a real camera's transfer).
// The pipeline is split into hops from the envelopes' publish stamps, keyed by frame index and
// source_ns (hops: later frame → both blob lists → matcher → triangulator → identifier → fuser →
// preview), so a slow hop shows where the time goes. To see the frames' publish stamps the tool
// subscribes to both cameras' frames too (2 × 307 KB per pair over ipc; its CPU time is reported).
//
//   build/bin/latency-test --rates 30,100,120 --seconds 8
//   build/bin/latency-test --rates 120 --runs 3      # the pipeline goal, 3 consecutive runs
// Last stdout line: {"experiment":"latency-test","rates":[{"hz":h,"p50_ms":a,"p99_ms":b,"max_ms":c,
//   "pipeline_added_p50_ms":..,"pipeline_added_p99_ms":..,"pipeline_p50_ms":..,"pipeline_p99_ms":..,
//   "hops":[...],"stages":[...],"graph_cpu_s":..,"tool_cpu_s":..,"load_before":..}]}
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "fires/args/parse.hpp"
#include "fires/launch/discovery.hpp"
#include "fires/launch/process.hpp"
#include "fires/msgs/messages.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/wire.hpp"

using namespace fires;
using namespace fires::runtime;
using namespace fires::launch;
using nlohmann::json;

namespace {

struct Series {
  std::vector<double> v;  // s
  json summary() const {
    if (v.empty()) return {{"messages", 0}};
    auto s = v;
    std::sort(s.begin(), s.end());
    auto q = [&](double p) {
      return s[std::min(s.size() - 1, static_cast<std::size_t>(p * static_cast<double>(s.size())))] * 1e3;
    };
    return {{"messages", s.size()}, {"p50_ms", q(0.5)}, {"p99_ms", q(0.99)}, {"max_ms", s.back() * 1e3}};
  }
};

/// CPU seconds (user + system) of this process or of its waited-for descendants.
double cpu_seconds(int who) {
  rusage ru{};
  ::getrusage(who, &ru);
  return static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
         static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) * 1e-6;
}

/// The 1-minute load average.
double load_average() {
  double l = NAN;
  std::ifstream("/proc/loadavg") >> l;
  return l;
}

std::string self_dir() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : p.parent_path().string();
}

}  // namespace

int main(int argc, char** argv) {
  std::string rates_text = "30,100,120", rig = "minoru-sim", graph = FIRES_SOURCE_DIR "/config/sim-tracking.yaml",
              trajectory;
  double seconds = 8;
  std::uint64_t seed = 1;
  long frames = 0;
  bool json_only = false;
  std::string out_dir = ".";
  CLI::App app("latency of the tracking chain: capture source_ns → smoothed preview publish, per camera rate",
               "latency-test");
  app.add_option("--rates", rates_text, "camera rates, Hz, comma separated")->capture_default_str();
  app.add_option("--seconds", seconds, "drawing time per rate, s")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 600.0));
  app.add_option("--frames", frames, "frames per rate instead of --seconds (at the rate)");
  app.add_option("--rig", rig, "rig (minoru-sim)")->capture_default_str();
  app.add_option("--seed", seed, "sensor noise seed of both cameras")->capture_default_str();
  app.add_option("--graph", graph, "the graph to launch")->capture_default_str();
  app.add_option("--trajectory", trajectory,
                 "pen motion (.yaml/.csv); default: hold 2 s, then a figure-eight drawn for --seconds");
  app.add_option("--out", out_dir, "directory for the run files (motion, curves)")->capture_default_str();
  int runs = 1;
  double goal_p50_ms = 1.5, goal_p99_ms = 4.0;
  app.add_option("--runs", runs, "consecutive runs of every rate")->capture_default_str()->check(CLI::Range(1, 20));
  app.add_option("--goal-p50-ms", goal_p50_ms, "pipeline p50 goal, ms (each run says whether it met it)")
      ->capture_default_str();
  app.add_option("--goal-p99-ms", goal_p99_ms, "pipeline p99 goal, ms")->capture_default_str();
  app.add_flag("--json", json_only, "print only the JSON summary");
  if (const int code = fires::args::parse(app, argc, argv); code >= 0) return code;
  std::vector<double> rates;
  {
    std::stringstream ss(rates_text);
    std::string tok;
    while (std::getline(ss, tok, ',')) {
      try {
        const double r = std::stod(tok);
        if (!(r >= 1 && r <= 240)) throw std::invalid_argument("range");
        rates.push_back(r);
      } catch (const std::exception&) {
        std::cerr << "latency-test: --rates: '" << tok << "' is not a rate in [1, 240] Hz\n";
        return 2;
      }
    }
  }
  if (!std::filesystem::exists(graph)) {
    std::cerr << "latency-test: graph file " << graph << " does not exist\n";
    return 2;
  }
  const std::string fires_bin = self_dir() + "/fires";
  json result;
  result["experiment"] = "latency-test";
  result["rig"] = rig;
  result["graph"] = graph;
  result["cpus"] = static_cast<int>(::sysconf(_SC_NPROCESSORS_ONLN));
  json rates_json = json::array();
  try {
    for (int run = 0; run < runs; ++run)
      for (double hz : rates) {
        const double draw_s = frames > 0 ? static_cast<double>(frames) / hz : seconds;
        std::string motion = trajectory;
        const std::string tag =
            std::to_string(::getpid()) + "-" + std::to_string(static_cast<int>(hz)) + "-" + std::to_string(run + 1);
        if (motion.empty()) {
          motion = out_dir + "/latency-motion-" + tag + ".yaml";
          std::ofstream f(motion);
          f << "start: {tip: [0, 0.02, 0.6], axis: [0.2, -0.9, -0.4], roll: 0}\n"
            << "segments:\n  - hold: 2.0\n"
            << "  - figure_eight: {center: [0, 0.02, 0.6], width: 0.15, height: 0.08, normal: [0, 0, 1], period: "
            << draw_s << ", turns: 1, draw: true}\n  - hold: 1.0\n";
          if (!f) throw std::runtime_error("cannot write " + motion);
        }
        const std::string ns = "latency-" + tag;
        const std::string tty = "/tmp/fires-latency-" + tag + ".tty";
        const std::string curves = out_dir + "/latency-curves-" + tag + ".jsonl";
        char hzbuf[32];
        std::snprintf(hzbuf, sizeof hzbuf, "%g", hz);
        std::vector<std::string> args = {fires_bin, "launch", graph, "--namespace", ns};
        auto set = [&](const std::string& kv) {
          args.push_back("--set");
          args.push_back(kv);
        };
        for (const char* cam : {"camleft", "camright"}) {
          set(std::string(cam) + ".fps=" + hzbuf);
          set(std::string(cam) + ".motion=" + motion);
          set(std::string(cam) + ".rig=" + rig);
          set(std::string(cam) + ".seed=" + std::to_string(seed + (cam[3] == 'r' ? 1 : 0)));
        }
        set("pensim.motion=" + motion);
        set("pensim.link=" + tty);
        set("pen.device=" + tty);
        set("matcher.rig=" + rig);
        set("triangulator.rig=" + rig);
        set("recorder.path=" + curves);
        std::fprintf(stderr, "latency-test: %g Hz: launching %s\n", hz, graph.c_str());
        SpawnOptions so;
        so.argv = args;
        so.merge_stderr = true;
        Subprocess launcher(so);
        std::string log;
        const std::int64_t t_launch = now_ns();
        while (log.find("graph ready") == std::string::npos) {
          read_available(launcher.stdout_fd(), log);
          if (!launcher.running()) throw std::runtime_error("the graph stopped before it was ready:\n" + log);
          if (now_ns() - t_launch > 30'000'000'000)
            throw std::runtime_error("the graph was not ready within 30 s:\n" + log);
          ::usleep(20000);
        }
        // Every stage's output, as `fires tap` finds them (the frames for their publish stamps).
        const std::vector<std::string> stages = {"camleft/frames",  "camright/frames", "blobleft/blobs",
                                                 "blobright/blobs", "matcher/matches", "triangulator/points",
                                                 "identifier/pose", "fuser/pose",      "smoother/preview"};
        std::vector<std::unique_ptr<runtime::TopicSubscriber>> subs;
        for (const auto& t : stages) {
          std::string err;
          const auto loc = launch::locate_topic(t, "", ns, err);
          if (!loc) throw std::runtime_error("cannot find " + t + ": " + err);
          subs.push_back(std::make_unique<runtime::TopicSubscriber>(loc->topic, loc->endpoint, "",
                                                                    "latency-" + tag + "/in", 10000));
        }
        std::map<std::string, Series> per_stage;
        Series added, added_rx;
        std::map<std::int64_t, double> pair_offset;  // source_ns → |exposure offset| of the pair
        // Publish stamps: per camera by frame index (frames, blob lists), per stage by source_ns.
        std::map<std::uint64_t, std::int64_t> frame_pub[2], blob_pub[2];
        struct Pair {
          std::uint64_t left = 0, right = 0;
          std::int64_t publish = 0;
        };
        std::map<std::int64_t, Pair> matcher_pub;
        std::map<std::int64_t, std::int64_t> triangulator_pub, identifier_pub, fuser_pub;
        std::vector<std::pair<std::int64_t, std::int64_t>> previews;  // (source_ns, publish_ns)
        double exposure_s = 0.004;
        const double cpu_children0 = cpu_seconds(RUSAGE_CHILDREN), cpu_self0 = cpu_seconds(RUSAGE_SELF);
        const double load_before = load_average();
        const std::int64_t t_measure = now_ns();
        const std::int64_t t_end = now_ns() + static_cast<std::int64_t>((3.0 + draw_s + 1.0) * 1e9);
        std::vector<zmq::pollitem_t> items;
        for (auto& s : subs) items.push_back({static_cast<void*>(s->socket()), 0, ZMQ_POLLIN, 0});
        while (now_ns() < t_end && launcher.running()) {
          read_available(launcher.stdout_fd(), log);
          zmq::poll(items.data(), items.size(), std::chrono::milliseconds(20));
          for (std::size_t i = 0; i < subs.size(); ++i) {
            while (auto ev = subs[i]->receive()) {
              if (ev->kind != runtime::EventKind::Data) continue;
              const auto* env = ev->data->envelope;
              const std::int64_t src = env->source_ns(), pub = env->publish_ns();
              const double lat = static_cast<double>(ev->data->receive_ns - src) * 1e-9;
              per_stage[stages[i]].v.push_back(lat);
              const std::string& st = stages[i];
              if (st == "camleft/frames" || st == "camright/frames") {
                const auto* f = flatbuffers::GetRoot<msgs::CameraFrame>(ev->data->payload);
                frame_pub[st == "camright/frames"].emplace(f->frame_index(), pub);
              } else if (st == "blobleft/blobs" || st == "blobright/blobs") {
                const auto* bl = flatbuffers::GetRoot<msgs::BlobList>(ev->data->payload);
                if (bl->exposure_s() > 0) exposure_s = bl->exposure_s();
                blob_pub[st == "blobright/blobs"].emplace(bl->frame_index(), pub);
              } else if (st == "matcher/matches") {
                const auto* sm = flatbuffers::GetRoot<msgs::StereoMatches>(ev->data->payload);
                pair_offset[src] = std::abs(sm->time_offset_s());
                matcher_pub.emplace(src, Pair{sm->left_frame_index(), sm->right_frame_index(), pub});
              } else if (st == "triangulator/points") {
                triangulator_pub.emplace(src, pub);
              } else if (st == "identifier/pose") {
                identifier_pub.emplace(src, pub);
              } else if (st == "fuser/pose") {
                fuser_pub.emplace(src, pub);
              } else if (st == "smoother/preview") {
                previews.emplace_back(src, pub);
                const auto it = pair_offset.find(src);
                if (it != pair_offset.end()) {
                  const double available = static_cast<double>(src) * 1e-9 + it->second + exposure_s;
                  added.v.push_back(static_cast<double>(pub) * 1e-9 - available);
                  added_rx.v.push_back(static_cast<double>(ev->data->receive_ns) * 1e-9 - available);
                }
              }
            }
          }
        }
        // Pipeline and hops, once every stamp has arrived (a frame may reach the tool after the
        // preview made from it: the sockets are read one after the other).
        const char* hop_names[] = {"frame->blobs",          "blobs->matcher",
                                   "matcher->triangulator", "triangulator->identifier",
                                   "identifier->fuser",     "fuser->preview"};
        Series pipeline, hop[6];
        std::size_t unmatched_previews = 0;
        for (const auto& [src, pub] : previews) {
          const auto m = matcher_pub.find(src);
          const auto tr = triangulator_pub.find(src), id = identifier_pub.find(src), fu = fuser_pub.find(src);
          if (m == matcher_pub.end() || tr == triangulator_pub.end() || id == identifier_pub.end() ||
              fu == fuser_pub.end()) {
            ++unmatched_previews;
            continue;
          }
          const auto fl = frame_pub[0].find(m->second.left), fr = frame_pub[1].find(m->second.right);
          const auto bl = blob_pub[0].find(m->second.left), br = blob_pub[1].find(m->second.right);
          if (fl == frame_pub[0].end() || fr == frame_pub[1].end() || bl == blob_pub[0].end() ||
              br == blob_pub[1].end()) {
            ++unmatched_previews;
            continue;
          }
          const std::int64_t later_frame = std::max(fl->second, fr->second);
          const std::int64_t stamps[] = {
              later_frame, std::max(bl->second, br->second), m->second.publish, tr->second, id->second, fu->second,
              pub};
          pipeline.v.push_back(static_cast<double>(pub - later_frame) * 1e-9);
          for (int h = 0; h < 6; ++h) hop[h].v.push_back(static_cast<double>(stamps[h + 1] - stamps[h]) * 1e-9);
        }
        launcher.signal(SIGINT);
        if (!launcher.wait_for(10)) {
          launcher.signal(SIGKILL);
          launcher.wait_for(5);
        }
        read_available(launcher.stdout_fd(), log);
        subs.clear();
        json r;
        r["hz"] = hz;
        r["load_before"] = load_before;
        r["load_after"] = load_average();
        // The launcher waits for its nodes, so they count among this process's waited-for children.
        r["graph_cpu_s"] = cpu_seconds(RUSAGE_CHILDREN) - cpu_children0;
        r["tool_cpu_s"] = cpu_seconds(RUSAGE_SELF) - cpu_self0;
        r["run_s"] = static_cast<double>(now_ns() - t_measure) * 1e-9;
        const json pv = per_stage["smoother/preview"].summary();
        if (!pv.contains("p50_ms"))
          throw std::runtime_error("no preview message arrived at " + std::string(hzbuf) + " Hz:\n" + log);
        r["p50_ms"] = pv["p50_ms"];
        r["p99_ms"] = pv["p99_ms"];
        r["max_ms"] = pv["max_ms"];
        r["preview_messages"] = pv["messages"];
        const json ad = added.summary(), adr = added_rx.summary();
        r["pipeline_added_p50_ms"] = ad.value("p50_ms", NAN);
        r["pipeline_added_p99_ms"] = ad.value("p99_ms", NAN);
        r["pipeline_added_max_ms"] = ad.value("max_ms", NAN);
        r["pipeline_added_at_receive_p50_ms"] = adr.value("p50_ms", NAN);
        r["pipeline_added_at_receive_p99_ms"] = adr.value("p99_ms", NAN);
        const json pl = pipeline.summary();
        r["pipeline_p50_ms"] = pl.value("p50_ms", NAN);
        r["pipeline_p99_ms"] = pl.value("p99_ms", NAN);
        r["pipeline_max_ms"] = pl.value("max_ms", NAN);
        r["pipeline_messages"] = pl.value("messages", 0);
        r["pipeline_unmatched"] = unmatched_previews;
        json hops = json::array();
        for (int h = 0; h < 6; ++h) {
          json x = hop[h].summary();
          x["hop"] = hop_names[h];
          hops.push_back(x);
        }
        r["hops"] = hops;
        json st = json::array();
        for (const auto& s : stages) {
          json x = per_stage[s].summary();
          x["topic"] = s;
          st.push_back(x);
        }
        r["stages"] = st;
        r["run"] = run + 1;
        r["pipeline_goal_met"] =
            r["pipeline_p50_ms"].get<double>() <= goal_p50_ms && r["pipeline_p99_ms"].get<double>() <= goal_p99_ms;
        rates_json.push_back(r);
        std::error_code ec;
        if (trajectory.empty()) std::filesystem::remove(motion, ec);
        if (!json_only) {
          std::printf(
              "run %d, %g Hz: total (now - exposure start) p50 %.2f ms, p99 %.2f ms, max %.2f ms; after exposure p50 "
              "%.2f ms, "
              "p99 %.2f ms; pipeline p50 %.2f ms, p99 %.2f ms, max %.2f ms (%d previews)%s\n",
              run + 1, hz, r["p50_ms"].get<double>(), r["p99_ms"].get<double>(), r["max_ms"].get<double>(),
              r["pipeline_added_p50_ms"].get<double>(), r["pipeline_added_p99_ms"].get<double>(),
              r["pipeline_p50_ms"].get<double>(), r["pipeline_p99_ms"].get<double>(),
              r["pipeline_max_ms"].get<double>(), r["pipeline_messages"].get<int>(),
              r["pipeline_goal_met"].get<bool>() ? " [goal met]" : " [goal missed]");
          std::printf("  load %.2f -> %.2f; CPU: graph %.2f s, this tool %.2f s in %.1f s\n", load_before,
                      r["load_after"].get<double>(), r["graph_cpu_s"].get<double>(), r["tool_cpu_s"].get<double>(),
                      r["run_s"].get<double>());
          std::printf("  %-26s %9s %9s %9s\n", "pipeline hop (publish)", "p50 ms", "p99 ms", "max ms");
          for (const auto& x : hops)
            if (x.contains("p50_ms"))
              std::printf("  %-26s %9.3f %9.3f %9.3f\n", x["hop"].get<std::string>().c_str(), x["p50_ms"].get<double>(),
                          x["p99_ms"].get<double>(), x["max_ms"].get<double>());
          std::printf("  %-22s %9s %9s %9s %8s\n", "stage (now - source_ns)", "p50 ms", "p99 ms", "max ms", "msgs");
          for (const auto& x : st)
            if (x.contains("p50_ms"))
              std::printf("  %-22s %9.2f %9.2f %9.2f %8d\n", x["topic"].get<std::string>().c_str(),
                          x["p50_ms"].get<double>(), x["p99_ms"].get<double>(), x["max_ms"].get<double>(),
                          x["messages"].get<int>());
        }
      }
  } catch (const std::exception& e) {
    std::cerr << "latency-test: " << e.what() << "\n";
    return 1;
  }
  result["rates"] = rates_json;
  result["pipeline_goal"] = {{"p50_ms", goal_p50_ms}, {"p99_ms", goal_p99_ms}};
  std::cout << result.dump() << std::endl;
  return 0;
}
