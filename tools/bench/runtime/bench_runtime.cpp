// bench-runtime: per-hop latency and throughput of the FIRES runtime against raw cppzmq
// PUB/SUB on the same endpoint kinds, in one run (issue 2's benchmark).
//
// For each transport (ipc, tcp loopback) and payload (100 B, 4 KB, 300 KB, 1.2 MB):
//   latency:    a publisher process sends at a fixed rate, a subscriber process measures
//               now − send time (raw: stamp written in the payload before send; runtime:
//               source_ns taken before building the message, measured in the input callback,
//               i.e. after envelope and payload verification) → p50/p99/max;
//   throughput: the publisher sends back to back, the subscriber times first..last message;
//               raw and runtime alternate --repeat times (default 3) and the best rate of each
//               counts (on a shared machine the best run is the least disturbed one); CPU time
//               (user + system, both processes, start-up included) per message is the median.
// Each role runs in its own process. Prints a table and ratios; --json adds a summary line.
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>

#include <nlohmann/json.hpp>
#include <zmq.hpp>

#include "fires/graph_file/run_node.hpp"
#include "fires/launch/process.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/node.hpp"

using namespace fires;
using namespace fires::runtime;
using namespace fires::launch;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

struct Result {
  std::vector<double> latency_us;
  std::size_t received = 0;
  std::size_t expected = 0;
  double seconds = 0;  // first to last message
};

json to_json(const Result& r) {
  return {{"latency_us", r.latency_us}, {"received", r.received}, {"expected", r.expected}, {"seconds", r.seconds}};
}

void write_json(const std::string& path, const json& j) {
  std::ofstream(path + ".tmp") << j.dump();
  fs::rename(path + ".tmp", path);
}

// ---- raw cppzmq roles -----------------------------------------------------------------

int raw_pub(const std::string& ep, std::size_t size, std::size_t count, double rate, int hwm) {
  zmq::context_t ctx(1);
  zmq::socket_t pub(ctx, zmq::socket_type::xpub);  // XPUB only to see the subscriber arrive
  pub.set(zmq::sockopt::sndhwm, hwm);
  pub.set(zmq::sockopt::linger, 5000);
  pub.bind(ep);
  zmq::message_t sub;
  (void)pub.recv(sub);  // wait for the subscription (same guarantee the runtime gives)
  std::vector<std::uint8_t> buf(std::max<std::size_t>(size, 16), 7);
  const std::int64_t period = rate > 0 ? static_cast<std::int64_t>(1e9 / rate) : 0;
  std::int64_t next = now_ns();
  for (std::size_t i = 0; i < count; ++i) {
    if (period) {
      next += period;
      while (now_ns() < next) {
        const auto left = next - now_ns();
        if (left > 200'000) std::this_thread::sleep_for(std::chrono::nanoseconds(left - 100'000));
      }
    }
    const std::int64_t t = now_ns();
    std::memcpy(buf.data(), &t, 8);
    std::memcpy(buf.data() + 8, &i, 8);
    pub.send(zmq::buffer(buf), zmq::send_flags::none);
  }
  return 0;
}

int raw_sub(const std::string& ep, std::size_t count, const std::string& out, int hwm) {
  zmq::context_t ctx(1);
  zmq::socket_t sub(ctx, zmq::socket_type::sub);
  sub.set(zmq::sockopt::rcvhwm, hwm);
  sub.set(zmq::sockopt::subscribe, "");
  sub.set(zmq::sockopt::rcvtimeo, 3000);
  sub.connect(ep);
  Result r;
  r.expected = count;
  r.latency_us.reserve(count);
  std::int64_t first = 0, last = 0;
  while (r.received < count) {
    zmq::message_t m;
    if (!sub.recv(m)) break;  // timeout: the rest was dropped
    const std::int64_t now = now_ns();
    std::int64_t t;
    std::memcpy(&t, m.data(), 8);
    r.latency_us.push_back(static_cast<double>(now - t) * 1e-3);
    if (!first) first = now;
    last = now;
    ++r.received;
  }
  r.seconds = ns_to_s(last - first);
  write_json(out, to_json(r));
  return 0;
}

// ---- runtime roles (real nodes, started standalone from a generated graph) -------------

int node_role(int argc, char** argv, bool publisher) {
  NodeInterface iface(publisher ? "bench_pub" : "bench_sub", "runtime benchmark role");
  if (publisher)
    iface.output<msgs::Counter>("out", "payload")
        .param("size", 100, "")
        .param("count", 1000, "")
        .param("rate", 1000.0, "");
  else
    iface.input<msgs::Counter>("in", "payload").param("count", 1000, "").param("report", "", "");
  return graph_file::run_node(argc, argv, iface, [publisher](Node& node) {
    if (publisher) {
      auto out = node.output<msgs::Counter>("out");
      const auto size = static_cast<std::size_t>(node.param<std::int64_t>("size"));
      const auto count = node.param<std::int64_t>("count");
      const double rate = node.param<double>("rate");
      auto sent = std::make_shared<std::int64_t>(0);
      auto send_one = [out, size, sent]() mutable {
        const std::int64_t t = now_ns();
        auto& b = out.builder();
        std::uint8_t* p = nullptr;
        auto pad = b.CreateUninitializedVector(size > 24 ? size - 24 : 1, &p);
        std::memset(p, 7, size > 24 ? size - 24 : 1);
        out.publish(msgs::CreateCounter(b, static_cast<std::uint64_t>(*sent), 0, 0, pad), t);
        ++*sent;
      };
      node.on_start([&node, send_one, count, rate, sent]() mutable {
        if (rate > 0) {
          node.every(1.0 / rate, [&node, send_one, count, sent]() mutable {
            send_one();
            if (*sent >= count) node.stop(0);
          });
        } else {
          while (*sent < count) send_one();
          node.stop(0);
        }
      });
    } else {
      const auto count = static_cast<std::size_t>(node.param<std::int64_t>("count"));
      const auto report = node.param<std::string>("report");
      auto r = std::make_shared<Result>();
      auto first = std::make_shared<std::int64_t>(0);
      r->expected = count;
      node.on_message<msgs::Counter>("in", [r, first](const Message<msgs::Counter>& m) {
        const std::int64_t now = now_ns();
        r->latency_us.push_back(static_cast<double>(now - m.info.source_ns) * 1e-3);
        if (!*first) *first = now;
        r->seconds = ns_to_s(now - *first);
        ++r->received;
      });
      node.on_inputs_closed([&node] { node.stop(0); });
      node.on_stop([r, report] { write_json(report, to_json(*r)); });
    }
  });
}

// ---- orchestration ---------------------------------------------------------------------

struct Stats {
  double p50 = 0, p99 = 0, max = 0, rate = 0, mbps = 0;
  std::size_t received = 0, expected = 0;
  double cpu_s = 0;   // user + system of both processes (all their threads)
  double faults = 0;  // minor page faults of both processes
};

/// CPU seconds of the waited-for children so far.
double children_cpu_s() {
  rusage ru{};
  ::getrusage(RUSAGE_CHILDREN, &ru);
  return static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
         static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) * 1e-6;
}

/// Minor page faults of the waited-for children so far (a fresh buffer per message shows here).
double children_faults() {
  rusage ru{};
  ::getrusage(RUSAGE_CHILDREN, &ru);
  return static_cast<double>(ru.ru_minflt);
}

Stats summarise(const json& j, std::size_t size) {
  Stats s;
  auto v = j["latency_us"].get<std::vector<double>>();
  s.received = j["received"];
  s.expected = j["expected"];
  if (!v.empty()) {
    std::sort(v.begin(), v.end());
    s.p50 = v[v.size() / 2];
    s.p99 = v[std::min(v.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(v.size())))];
    s.max = v.back();
  }
  const double secs = j["seconds"];
  if (secs > 0 && s.received > 1) {
    s.rate = static_cast<double>(s.received - 1) / secs;
    s.mbps = s.rate * static_cast<double>(size) / 1e6;
  }
  return s;
}

std::string self_path() { return fs::read_symlink("/proc/self/exe").string(); }

Stats run_raw(const std::string& ep, std::size_t size, std::size_t count, double rate, const std::string& dir) {
  const std::string report = dir + "/raw.json";
  fs::remove(report);
  const int hwm = rate > 0 ? 1000 : 0;
  const double cpu0 = children_cpu_s(), faults0 = children_faults();
  SpawnOptions so;
  so.capture_stdout = so.capture_stderr = false;
  so.argv = {self_path(), "raw-sub", ep, std::to_string(count), report, std::to_string(hwm)};
  Subprocess sub(so);
  so.argv = {self_path(),          "raw-pub",          ep, std::to_string(size), std::to_string(count),
             std::to_string(rate), std::to_string(hwm)};
  Subprocess pub(so);
  pub.wait_for(120);
  sub.wait_for(120);
  Stats s = summarise(json::parse(std::ifstream(report)), size);
  s.cpu_s = children_cpu_s() - cpu0;
  s.faults = children_faults() - faults0;
  return s;
}

Stats run_runtime(const std::string& transport, int port, std::size_t size, std::size_t count, double rate,
                  const std::string& dir) {
  const std::string report = dir + "/node.json";
  fs::remove(report);
  const int hwm = rate > 0 ? 1000 : 1000000;
  std::string out = "{type: Counter, hwm: " + std::to_string(hwm) + "}";
  if (transport == "tcp") out = "{type: Counter, hwm: " + std::to_string(hwm) + ", port: " + std::to_string(port) + "}";
  const std::string g = "graph: bench\nnodes:\n  - id: pub\n    executable: " + self_path() +
                        "\n    args: [node-pub]\n    outputs: {out: " + out +
                        "}\n    params: {size: " + std::to_string(size) + ", count: " + std::to_string(count) +
                        ", rate: " + std::to_string(rate) + "}\n  - id: sub\n    executable: " + self_path() +
                        "\n    args: [node-sub]\n    inputs: {in: {from: pub/out, depth: " + std::to_string(hwm) +
                        "}}\n    params: {count: " + std::to_string(count) + ", report: \"" + report + "\"}\n";
  const std::string gpath = dir + "/bench.yaml";
  std::ofstream(gpath) << g;
  const double cpu0 = children_cpu_s(), faults0 = children_faults();
  SpawnOptions so;
  so.capture_stdout = so.capture_stderr = false;
  so.env["FIRES_RUN_DIR"] = dir + "/run";
  so.env["FIRES_LAUNCHED"] = "1";  // quiet log prefix
  so.argv = {self_path(), "node-sub", "--graph", gpath, "--id", "sub", "--log-level", "warn"};
  Subprocess sub(so);
  so.argv = {self_path(), "node-pub", "--graph", gpath, "--id", "pub", "--log-level", "warn"};
  Subprocess pub(so);
  pub.wait_for(120);
  sub.wait_for(120);
  Stats s = summarise(json::parse(std::ifstream(report)), size);
  s.cpu_s = children_cpu_s() - cpu0;
  s.faults = children_faults() - faults0;
  return s;
}

std::string human(std::size_t size) {
  if (size >= 1'000'000) return std::to_string(size / 100'000 / 10.0).substr(0, 3) + " MB";
  if (size >= 1000) return std::to_string(size / 1000) + " KB";
  return std::to_string(size) + " B";
}

}  // namespace

int main(int argc, char** argv) {
  const std::string role = argc > 1 ? argv[1] : "";
  if (role == "raw-pub" && argc == 7)
    return raw_pub(argv[2], std::stoul(argv[3]), std::stoul(argv[4]), std::stod(argv[5]), std::stoi(argv[6]));
  if (role == "raw-sub" && argc == 6) return raw_sub(argv[2], std::stoul(argv[3]), argv[4], std::stoi(argv[5]));
  if (role == "node-pub" || role == "node-sub") return node_role(argc - 1, argv + 1, role == "node-pub");
  bool json_out = false;
  double seconds = 2.0;
  std::vector<std::string> transports = {"ipc", "tcp"};
  std::vector<std::size_t> payloads = {100, 4096, 307200, 1228800};
  int repeat = 3;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json") {
      json_out = true;
    } else if (a == "--seconds" && i + 1 < argc) {
      seconds = std::stod(argv[++i]);
    } else if (a == "--repeat" && i + 1 < argc) {
      repeat = std::atoi(argv[++i]);
      if (repeat < 1 || repeat > 20) {
        std::cerr << "bench-runtime: --repeat must be in [1, 20]\n";
        return 2;
      }
    } else if (a == "--transport" && i + 1 < argc) {
      const std::string t = argv[++i];
      if (t != "ipc" && t != "tcp") {
        std::cerr << "bench-runtime: --transport must be ipc or tcp, not '" << t << "'\n";
        return 2;
      }
      transports = {t};
    } else if (a == "--payload" && i + 1 < argc) {
      const std::string v = argv[++i];
      char* end = nullptr;
      const auto n = std::strtoull(v.c_str(), &end, 10);
      if (v.empty() || *end != '\0' || n < 16 || n > 64'000'000) {
        std::cerr << "bench-runtime: --payload must be a byte count in [16, 64000000], not '" << v << "'\n";
        return 2;
      }
      payloads = {static_cast<std::size_t>(n)};
    } else if (a == "-h" || a == "--help") {
      std::cout << "bench-runtime [--seconds S] [--repeat N] [--transport ipc|tcp] [--payload BYTES] [--json]\n"
                   "Per-hop latency (p50/p99/max at a fixed rate, S seconds per case) and throughput of the\n"
                   "FIRES runtime vs raw cppzmq PUB/SUB over ipc and tcp loopback, payloads 100 B .. 1.2 MB\n"
                   "(--transport and --payload run one case only).\n";
      return 0;
    } else {
      std::cerr << "bench-runtime: unknown option '" << a << "' (try --help)\n";
      return 2;
    }
  }
  signal(SIGPIPE, SIG_IGN);
  char tmpl[] = "/tmp/fires-bench-XXXXXX";
  const std::string dir = ::mkdtemp(tmpl);
  json rows = json::array();
  std::printf("%-4s %-7s | %-26s | %-26s | %-6s | %-22s | %-22s | %-10s | %-22s | %-17s | %s\n", "tx", "payload",
              "raw p50/p99/max us", "runtime p50/p99/max us", "ratio", "raw thru msg/s (MB/s)", "rt thru msg/s (MB/s)",
              "thru ratio", "thru CPU us/msg raw/rt", "faults/msg raw/rt", "latency-run loss raw/rt");
  int port = 41000 + (::getpid() % 500) * 40;
  for (const std::string& tx : transports) {
    for (std::size_t size : payloads) {
      const double rate = size > 400'000 ? 250.0 : 1000.0;
      const auto n = static_cast<std::size_t>(rate * seconds);
      const std::size_t flood = size > 400'000 ? 400 : size > 10'000 ? 2000 : 50'000;
      const std::string ep = tx == "ipc" ? "ipc://" + dir + "/raw" : "tcp://127.0.0.1:" + std::to_string(port);
      std::fprintf(stderr, "bench-runtime: %s %s ...\n", tx.c_str(), human(size).c_str());
      const Stats raw = run_raw(ep, size, n, rate, dir);
      const Stats rt = run_runtime(tx, port + 1, size, n, rate, dir);
      // Throughput: best rate of `repeat` alternating runs, median CPU time.
      Stats raw_t, rt_t;
      std::vector<double> raw_cpu, rt_cpu, raw_faults, rt_faults;
      for (int r = 0; r < repeat; ++r) {
        const int p = port + 2 + 2 * r;
        const Stats a = run_raw(tx == "ipc" ? ep + "t" : "tcp://127.0.0.1:" + std::to_string(p), size, flood, 0, dir);
        const Stats b = run_runtime(tx, p + 1, size, flood, 0, dir);
        if (a.rate > raw_t.rate) raw_t = a;
        if (b.rate > rt_t.rate) rt_t = b;
        raw_cpu.push_back(a.cpu_s);
        rt_cpu.push_back(b.cpu_s);
        raw_faults.push_back(a.faults);
        rt_faults.push_back(b.faults);
      }
      std::sort(raw_faults.begin(), raw_faults.end());
      std::sort(rt_faults.begin(), rt_faults.end());
      raw_t.faults = raw_faults[raw_faults.size() / 2];
      rt_t.faults = rt_faults[rt_faults.size() / 2];
      std::sort(raw_cpu.begin(), raw_cpu.end());
      std::sort(rt_cpu.begin(), rt_cpu.end());
      raw_t.cpu_s = raw_cpu[raw_cpu.size() / 2];
      rt_t.cpu_s = rt_cpu[rt_cpu.size() / 2];
      port += 2 + 2 * repeat;
      const double ratio = raw.p50 > 0 ? rt.p50 / raw.p50 : 0;
      char a[64], b[64], c[64], d[64];
      std::snprintf(a, sizeof a, "%.1f / %.1f / %.0f", raw.p50, raw.p99, raw.max);
      std::snprintf(b, sizeof b, "%.1f / %.1f / %.0f", rt.p50, rt.p99, rt.max);
      std::snprintf(c, sizeof c, "%.0f (%.0f)", raw_t.rate, raw_t.mbps);
      std::snprintf(d, sizeof d, "%.0f (%.0f)", rt_t.rate, rt_t.mbps);
      const double thru_ratio = raw_t.rate > 0 ? rt_t.rate / raw_t.rate : 0;
      const double raw_cpu_us = raw_t.cpu_s * 1e6 / static_cast<double>(flood),
                   rt_cpu_us = rt_t.cpu_s * 1e6 / static_cast<double>(flood);
      char e[64], f[64];
      std::snprintf(e, sizeof e, "%.1f / %.1f", raw_cpu_us, rt_cpu_us);
      std::snprintf(f, sizeof f, "%.1f / %.1f", raw_t.faults / static_cast<double>(flood),
                    rt_t.faults / static_cast<double>(flood));
      std::printf("%-4s %-7s | %-26s | %-26s | %5.2fx | %-22s | %-22s | %9.2fx | %-22s | %-17s | %zu/%zu\n", tx.c_str(),
                  human(size).c_str(), a, b, ratio, c, d, thru_ratio, e, f, raw.expected - raw.received,
                  rt.expected - rt.received);
      std::fflush(stdout);
      rows.push_back({{"transport", tx},
                      {"payload_bytes", size},
                      {"rate_hz", rate},
                      {"raw_p50_us", raw.p50},
                      {"raw_p99_us", raw.p99},
                      {"runtime_p50_us", rt.p50},
                      {"runtime_p99_us", rt.p99},
                      {"p50_ratio", ratio},
                      {"runtime_lost", rt.expected - rt.received},
                      {"raw_lost", raw.expected - raw.received},
                      {"raw_throughput_msgs", raw_t.rate},
                      {"runtime_throughput_msgs", rt_t.rate},
                      {"throughput_ratio", thru_ratio},
                      {"raw_throughput_cpu_us_per_msg", raw_cpu_us},
                      {"runtime_throughput_cpu_us_per_msg", rt_cpu_us},
                      {"raw_throughput_faults_per_msg", raw_t.faults / static_cast<double>(flood)},
                      {"runtime_throughput_faults_per_msg", rt_t.faults / static_cast<double>(flood)},
                      {"runtime_throughput_lost", rt_t.expected - rt_t.received}});
    }
  }
  fs::remove_all(dir);
  if (json_out) std::cout << json{{"benchmark", "runtime"}, {"rows", rows}}.dump() << "\n";
  return 0;
}
