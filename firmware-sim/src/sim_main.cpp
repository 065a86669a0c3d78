// fires-pen-sim: the smart pen's firmware on a pseudo-terminal (thesis App. B, docs/architecture.md §6).
//
// Stand-alone:  fires-pen-sim --link /tmp/pen.tty --log truth.jsonl [options]
// As a node:    fires-pen-sim --graph G.yaml --id pensim   (same options as params; publishes
//               GroundTruth for every IMU packet on `truth`)
#include <poll.h>
#include <signal.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <iostream>
#include <map>
#include <variant>

#include "fires/graph_file/run_node.hpp"
#include "fires/pen_sim/simulator.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/node.hpp"

using namespace fires;
using namespace fires::runtime;
using namespace fires::firmware_sim;
using namespace fires::motion;
using namespace fires::pen_sim;

namespace {

/// One option of the simulator, shared by the command line and the node parameters.
struct Opt {
  std::string name;  // parameter name; the CLI flag is --name with '_' → '-'
  ParamValue def;
  std::string help;
  std::function<void(SimConfig&, const ParamValue&)> set;
};

Eigen::Vector3d vec3(const ParamValue& v, const std::string& name) {
  const auto& l = std::get<std::vector<double>>(v);
  if (l.size() != 3) throw std::invalid_argument(name + " needs three numbers x,y,z");
  return {l[0], l[1], l[2]};
}

std::vector<Opt> options() {
  const ImuModelConfig imu;
  auto d = [](double x) { return ParamValue(x); };
  auto s = [](std::string x) { return ParamValue(std::move(x)); };
  auto l = [](std::vector<double> x) { return ParamValue(std::move(x)); };
  auto i = [](std::int64_t x) { return ParamValue(x); };
  auto v3 = [](const Eigen::Vector3d& x) { return ParamValue(std::vector<double>{x.x(), x.y(), x.z()}); };
#define DBL(field) [](SimConfig& c, const ParamValue& v) { c.field = std::get<double>(v); }
  return {
      {"motion", s("figure-eight"),
       "built-in motion (static, line, circle, figure-eight, strokes, spin, tour) or a .yaml/.csv trajectory",
       [](SimConfig& c, const ParamValue& v) { c.motion = std::get<std::string>(v); }},
      {"rate_hz", d(100), "IMU packets per simulated second", DBL(rate_hz)},
      {"clock_ppm", d(0), "crystal error of the pen's clock, ppm", DBL(clock_ppm)},
      {"time_scale", d(1), "simulated seconds per wall second (accelerates everything: rate, UART, timeouts, motion)",
       DBL(time_scale)},
      {"link", s(""), "create this symlink to the pty slave (re-pointed when the link reappears)",
       [](SimConfig& c, const ParamValue& v) { c.link = std::get<std::string>(v); }},
      {"log", s(""), "ground-truth log (JSON lines; written to a temp file and renamed at exit)",
       [](SimConfig& c, const ParamValue& v) { c.log_path = std::get<std::string>(v); }},
      {"duration", d(0), "simulated seconds until exit (0 = until stopped)", DBL(duration_s)},
      {"power_presses", l({0, 0.2}),
       "power-button presses as time,hold pairs (simulated s); [] = start off and stay off",
       [](SimConfig& c, const ParamValue& v) {
         const auto& x = std::get<std::vector<double>>(v);
         if (x.size() % 2) throw std::invalid_argument("power_presses needs time,hold pairs");
         c.power_presses.clear();
         for (std::size_t k = 0; k + 1 < x.size(); k += 2) c.power_presses.emplace_back(x[k], x[k + 1]);
       }},
      {"init_time", d(1.0), "initialisation time after power-on (green LED blinking fast), s", DBL(timing.init_s)},
      {"idle_timeout", d(120.0), "idle time-out (thesis: 2 minutes), s — shorten for tests",
       DBL(timing.idle_timeout_s)},
      {"long_press", d(5.0), "hold time of the power button that switches the pen off, s", DBL(timing.long_press_s)},
      {"drop_rate", d(0), "probability that a packet is lost", DBL(faults.drop_rate)},
      {"bit_flip_rate", d(0), "probability that a transmitted bit flips", DBL(faults.bit_flip_rate)},
      {"dup_rate", d(0), "probability that a transmitted byte is sent twice", DBL(faults.dup_rate)},
      {"bursts", i(0), "number of garbage bursts",
       [](SimConfig& c, const ParamValue& v) { c.faults.bursts = static_cast<int>(std::get<std::int64_t>(v)); }},
      {"burst_every", i(1000), "packets between bursts (burst k hits packet ≈ k·every)",
       [](SimConfig& c, const ParamValue& v) {
         if (std::get<std::int64_t>(v) < 4) throw std::invalid_argument("burst_every must be ≥ 4 packets");
         c.faults.burst_every = static_cast<std::uint64_t>(std::get<std::int64_t>(v));
       }},
      {"burst_min", i(8), "shortest burst, bytes",
       [](SimConfig& c, const ParamValue& v) { c.faults.burst_min = static_cast<int>(std::get<std::int64_t>(v)); }},
      {"burst_max", i(64), "longest burst, bytes",
       [](SimConfig& c, const ParamValue& v) { c.faults.burst_max = static_cast<int>(std::get<std::int64_t>(v)); }},
      {"jitter", d(0), "each packet leaves up to this late (uniform, simulated s; order kept)", DBL(faults.jitter_s)},
      {"seed", i(1), "seed of the faults and the sensor noise",
       [](SimConfig& c, const ParamValue& v) {
         c.faults.seed = static_cast<std::uint64_t>(std::get<std::int64_t>(v));
         c.imu.seed = c.faults.seed;
       }},
      {"disconnect_at", l({}), "simulated times at which the link drops (pty master closed)",
       [](SimConfig& c, const ParamValue& v) { c.disconnect_at = std::get<std::vector<double>>(v); }},
      {"reappear_after", d(1.0), "seconds until a dropped link reappears (a new pty)", DBL(reappear_after_s)},
      {"baud_limit", ParamValue(true), "pace the output at 230400 baud (in simulated time) like the pen's UART",
       [](SimConfig& c, const ParamValue& v) { c.baud_limit = std::get<bool>(v); }},
      {"accel_noise", d(imu.accel.noise_sd), "accelerometer noise, m/s² (1σ per axis)", DBL(imu.accel.noise_sd)},
      {"gyro_noise", d(imu.gyro.noise_sd), "gyroscope noise, rad/s", DBL(imu.gyro.noise_sd)},
      {"mag_noise", d(imu.mag.noise_sd), "magnetometer noise, T", DBL(imu.mag.noise_sd)},
      {"accel_bias", v3(imu.accel.bias), "accelerometer bias x,y,z, m/s² (pen axes)",
       [](SimConfig& c, const ParamValue& v) { c.imu.accel.bias = vec3(v, "accel_bias"); }},
      {"gyro_bias", v3(imu.gyro.bias), "gyroscope bias x,y,z, rad/s",
       [](SimConfig& c, const ParamValue& v) { c.imu.gyro.bias = vec3(v, "gyro_bias"); }},
      {"mag_bias", v3(imu.mag.bias), "magnetometer (hard-iron) bias x,y,z, T",
       [](SimConfig& c, const ParamValue& v) { c.imu.mag.bias = vec3(v, "mag_bias"); }},
      {"accel_axes", s("+x+y+z"), "accelerometer axes in pen axes (sensor i = ±pen a_i)",
       [](SimConfig& c, const ParamValue& v) { c.imu.accel.axes = AxisMap::parse(std::get<std::string>(v)); }},
      {"gyro_axes", s("+x+y+z"), "gyroscope axes",
       [](SimConfig& c, const ParamValue& v) { c.imu.gyro.axes = AxisMap::parse(std::get<std::string>(v)); }},
      {"mag_axes", s("+x+y+z"), "magnetometer axes",
       [](SimConfig& c, const ParamValue& v) { c.imu.mag.axes = AxisMap::parse(std::get<std::string>(v)); }},
      {"imu_position", v3(imu.imu_position), "sensor position in the pen frame x,y,z, m",
       [](SimConfig& c, const ParamValue& v) { c.imu.imu_position = vec3(v, "imu_position"); }},
      {"gravity", v3(imu.gravity), "gravity in the world (left camera) frame, m/s²",
       [](SimConfig& c, const ParamValue& v) { c.imu.gravity = vec3(v, "gravity"); }},
      {"earth_field", v3(imu.earth_field), "earth magnetic field in the world frame, T",
       [](SimConfig& c, const ParamValue& v) { c.imu.earth_field = vec3(v, "earth_field"); }},
      {"motion_origin_ns", i(0),
       "CLOCK_MONOTONIC ns of motion time 0 (0 = the graph start epoch as a node, the start stand-alone)",
       [](SimConfig& c, const ParamValue& v) { c.motion_origin_ns = std::get<std::int64_t>(v); }},
  };
#undef DBL
}

std::string flag_of(const std::string& name) {
  std::string f = "--" + name;
  for (auto& ch : f)
    if (ch == '_') ch = '-';
  return f;
}

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

int run_standalone(int argc, char** argv) {
  CLI::App app(
      "Emulates the smart pen's firmware (thesis App. B) on a pseudo-terminal: 22-byte IMU packets at 100 Hz from a\n"
      "scripted motion, button packets, the off/init/idle/streaming state machine, fault injection, and a "
      "ground-truth\n"
      "log of every packet. Connect with the pen driver (fires-pen-driver, param device = the printed pty or --link).\n"
      "Also runs as a graph node: fires-pen-sim --graph G.yaml --id ID (the options below are its params).",
      "fires-pen-sim");
  const auto opts = options();
  std::map<std::string, std::string> values;
  for (const auto& o : opts) {
    auto* opt = app.add_option(flag_of(o.name), values[o.name], o.help + " [default " + format_param(o.def) + "]");
    switch (type_of(o.def)) {
      case ParamType::DoubleList: opt->type_name("X,Y,..."); break;
      case ParamType::Double: opt->type_name("NUM"); break;
      case ParamType::Int: opt->type_name("INT"); break;
      case ParamType::Bool: opt->type_name("true|false"); break;
      default: opt->type_name("TEXT"); break;
    }
  }
  bool json = false;
  app.add_flag("--json", json, "print a JSON summary as the last line of stdout");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::ParseError& e) {
    std::cerr << "fires-pen-sim: " << e.what() << " (try --help)\n";
    return 2;
  }
  SimConfig cfg;
  try {
    for (const auto& o : opts) {
      const std::string& text = values[o.name];
      if (app.count(flag_of(o.name)) == 0) continue;
      ParamValue v;
      const auto bad = [&] {
        return std::invalid_argument(flag_of(o.name) + ": '" + text + "' is not a valid " + to_string(type_of(o.def)));
      };
      try {
        std::size_t used = 0;
        switch (type_of(o.def)) {
          case ParamType::Double:
            v = std::stod(text, &used);
            if (used != text.size()) throw bad();
            break;
          case ParamType::Int:
            v = static_cast<std::int64_t>(std::stoll(text, &used));
            if (used != text.size()) throw bad();
            break;
          case ParamType::Bool:
            if (text == "true" || text == "1" || text == "on")
              v = true;
            else if (text == "false" || text == "0" || text == "off")
              v = false;
            else
              throw bad();
            break;
          case ParamType::String: v = text; break;
          case ParamType::DoubleList: {
            std::vector<double> list;
            std::stringstream ss(text);
            for (std::string item; std::getline(ss, item, ',');) {
              if (item.empty()) continue;
              list.push_back(std::stod(item, &used));
              if (used != item.size()) throw bad();
            }
            v = list;
            break;
          }
          default: v = text; break;
        }
      } catch (const std::logic_error&) {
        throw bad();
      }
      o.set(cfg, v);
    }
  } catch (const std::invalid_argument& e) {
    std::cerr << "fires-pen-sim: " << e.what() << "\n";
    return 2;
  }

  int watched = -1;
  Simulator::Hooks hooks;
  hooks.fd_opened = [&](int fd) { watched = fd; };
  hooks.fd_closed = [&](int) { watched = -1; };
  hooks.info = [](const std::string& line) {
    if (line.rfind("pty ", 0) == 0)
      std::cout << line << std::endl;  // the path scripts read
    else
      std::cerr << "fires-pen-sim: " << line << "\n";
  };
  std::unique_ptr<Simulator> sim;
  try {
    sim = std::make_unique<Simulator>(cfg, hooks);
  } catch (const std::invalid_argument& e) {
    std::cerr << "fires-pen-sim: " << e.what() << "\n";
    return 2;
  }
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);
  try {
    sim->start(now_ns());
    while (!sim->finished() && !g_stop) {
      const std::int64_t now = now_ns();
      const std::int64_t wake = sim->next_wake_ns();
      const int timeout_ms =
          wake <= now ? 0 : static_cast<int>(std::min<std::int64_t>((wake - now + 999'999) / 1'000'000, 100));
      pollfd p{watched, POLLIN, 0};
      const int r = ::poll(&p, watched >= 0 ? 1 : 0, timeout_ms);
      if (r > 0 && watched >= 0 && p.revents) sim->on_readable(now_ns());
      sim->service(now_ns());
    }
    sim->finish(now_ns(), g_stop ? "stopped" : "duration reached");
  } catch (const std::exception& e) {
    std::cerr << "fires-pen-sim: " << e.what() << "\n";
    return 1;
  }
  if (json) std::cout << sim->summary_json() << std::endl;
  return 0;
}

int run_as_node(int argc, char** argv) {
  NodeInterface iface("pen_sim",
                      "simulated smart pen on a pty (App. B firmware, IMU model, faults); publishes ground truth");
  iface.output<msgs::GroundTruth>(
      "truth", "true pen state of every IMU packet (time_ns = sample instant, frame_index = sample number)");
  const auto opts = options();
  for (const auto& o : opts) {
    std::visit([&](const auto& v) { iface.param(o.name, v, o.help); }, o.def);
  }
  return graph_file::run_node(argc, argv, iface, [&opts](Node& node) {
    SimConfig cfg;
    for (const auto& o : opts) {
      ParamValue v = node.params().values().at(o.name);
      o.set(cfg, v);
    }
    auto out = node.output<msgs::GroundTruth>("truth");
    // Owned by the node's callbacks below; the simulator's own hooks use the raw pointer, so
    // nothing refers to itself.
    auto sim = std::make_shared<std::unique_ptr<Simulator>>();
    std::unique_ptr<Simulator>* holder = sim.get();
    Simulator::Hooks hooks;
    hooks.fd_opened = [&node, holder](int fd) {
      node.watch_fd(fd, POLLIN, [holder](short) {
        if (*holder) (*holder)->on_readable(now_ns());
      });
    };
    hooks.fd_closed = [&node](int fd) { node.unwatch_fd(fd); };
    hooks.info = [&node](const std::string& line) { node.log().info("{}", line); };
    hooks.imu_packet = [out](const ImuRecord& r) mutable {
      msgs::GroundTruthT g;
      g.time_ns = r.sample_ns;
      g.frame_index = r.n;
      g.camera_id = "imu";
      g.tip = std::make_unique<msgs::Vec3>(r.state.tip.x(), r.state.tip.y(), r.state.tip.z());
      g.orientation = std::make_unique<msgs::Quat>(r.state.orientation.w(), r.state.orientation.x(),
                                                   r.state.orientation.y(), r.state.orientation.z());
      g.velocity = std::make_unique<msgs::Vec3>(r.state.velocity.x(), r.state.velocity.y(), r.state.velocity.z());
      g.angular_velocity = std::make_unique<msgs::Vec3>(r.state.angular_velocity.x(), r.state.angular_velocity.y(),
                                                        r.state.angular_velocity.z());
      for (const auto& led : r.state.leds()) g.leds.emplace_back(led.x(), led.y(), led.z());
      g.drawing = (r.state.buttons & 1) != 0;
      out.publish(g, r.sample_ns);
    };
    *sim = std::make_unique<Simulator>(cfg, hooks);  // throws std::invalid_argument → exit 2
    // A one-shot timer re-armed at the simulator's next wake-up (at most 0.1 s ahead).
    auto arm = std::make_shared<std::function<void()>>();
    std::weak_ptr<std::function<void()>> weak_arm = arm;
    *arm = [&node, holder, weak_arm]() {
      auto& s = **holder;
      if (s.finished()) {
        node.stop(0);
        return;
      }
      const std::int64_t delay = std::max<std::int64_t>(0, s.next_wake_ns() - now_ns());
      node.after(std::min(0.1, static_cast<double>(delay) * 1e-9), [holder, weak_arm]() {
        (*holder)->service(now_ns());
        if (auto a = weak_arm.lock()) (*a)();
      });
    };
    node.on_start([&node, sim, arm]() {
      (*sim)->start(now_ns(), node.graph_start_ns());  // motion time 0 = the graph's common epoch
      (*arm)();
    });
    node.on_stop([sim]() {
      if (*sim && !(*sim)->finished()) (*sim)->finish(now_ns(), "stopped");
    });
  });
}

}  // namespace

int main(int argc, char** argv) {
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--graph" || a == "--describe") return run_as_node(argc, argv);
  }
  return run_standalone(argc, argv);
}
