// `fires launch`: starts, watches and stops the nodes of one host (see launcher.hpp).
#include "fires/launch/launcher.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <deque>
#include <map>
#include <memory>

#include <nlohmann/json.hpp>
#include <zmq.hpp>

#include "fires/graph_file/graph_file.hpp"
#include "fires/launch/describe.hpp"
#include "fires/launch/process.hpp"
#include "fires/launch/recorder_node.hpp"
#include "fires/msgs/messages.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/event_loop.hpp"
#include "fires/runtime/wire.hpp"

namespace fs = std::filesystem;

namespace fires::launch {
namespace {

std::string clock_prefix() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  tm t{};
  localtime_r(&ts.tv_sec, &t);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%02d:%02d:%02d.%03ld", t.tm_hour, t.tm_min, t.tm_sec, ts.tv_nsec / 1'000'000);
  return buf;
}

constexpr int kExitBadUsage = 2;
// The launch's own exit code when it stopped but had to SIGKILL a node at the end of the stop
// budget (docs/runtime.md): the node's last output (a final frame, a file's last commit) may be
// incomplete, so the launch must not look like a success.
constexpr int kExitKilledAtStop = 3;

enum class ChildState { Running, RestartPending, Finished, Failed };

struct Child {
  const graph_file::NodeSpec* spec = nullptr;
  std::unique_ptr<Subprocess> proc;
  ChildState state = ChildState::Running;
  int restarts = 0;                     // over the whole launch (the summary's count)
  std::deque<std::int64_t> restart_ns;  // restarts within the node's restart_window
  std::int64_t spawn_ns = 0;
  std::int64_t last_hb_ns = 0;
  std::int64_t restart_at_ns = 0;
  bool ready = false;
  bool health_killed = false;
  bool said_bye = false;               // its final heartbeat (sent just before "bye") is in `stats`
  double killed_at_stop_after_s = -1;  // >= 0: SIGKILLed this long after the stop began
  int last_status = 0;
  std::string out_buf, err_buf;
  std::vector<std::uint8_t> stats;  // latest verified Stats buffer
  std::ofstream log;
};

class Launcher {
 public:
  Launcher(const LaunchOptions& o, graph_file::GraphSpec g) : opts_(o), g_(std::move(g)) {}

  int run() {
    const std::string host_label = opts_.host.empty() ? "default" : opts_.host;
    ns_dir_ = runtime::namespace_dir(g_.ns);
    std::error_code ec;
    fs::create_directories(ns_dir_, ec);
    if (ec) return fail(2, "cannot create the run directory " + ns_dir_ + ": " + ec.message());
    // One launcher per (namespace, host): a second one would steal the first one's endpoints.
    const std::string lock_path = ns_dir_ + "/launch." + host_label + ".lock";
    lock_fd_ = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (lock_fd_ < 0 || ::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
      std::string other;
      std::ifstream(lock_path) >> other;
      return fail(2, "graph '" + g_.name + "' is already running in namespace '" + g_.ns + "'" +
                         (opts_.host.empty() ? "" : " for host '" + opts_.host + "'") +
                         (other.empty() ? "" : " (launcher pid " + other + ")") + "; stop it or pass --namespace NAME");
    }
    (void)!::ftruncate(lock_fd_, 0);
    const std::string pid = std::to_string(::getpid()) + "\n";
    (void)!::write(lock_fd_, pid.data(), pid.size());

    // The resolved graph (absolute executables, --set values, derived types) for nodes and taps.
    resolved_path_ = ns_dir_ + "/graph.yaml";
    {
      const std::string tmp = resolved_path_ + ".tmp." + std::to_string(::getpid());
      std::ofstream f(tmp);
      f << graph_file::to_yaml(g_);
      f.close();
      if (!f) return fail(1, "cannot write " + resolved_path_);
      fs::rename(tmp, resolved_path_, ec);
      if (ec) return fail(1, "cannot write " + resolved_path_ + ": " + ec.message());
    }

    control_ = std::make_unique<zmq::socket_t>(runtime::context(), zmq::socket_type::router);
    control_->set(zmq::sockopt::router_handover, 1);
    control_->set(zmq::sockopt::linger, 0);
    control_endpoint_ = graph_file::control_endpoint(g_, opts_.host);
    try {
      control_->bind(control_endpoint_);
    } catch (const zmq::error_t& e) {
      return fail(1, "cannot bind the control endpoint " + control_endpoint_ + ": " + e.what());
    }

    try {
      runtime::StopSignals::install();
    } catch (const std::system_error& e) {
      return fail(1, std::string("pipe: ") + e.what());
    }
    loop_.on_stop_signal([this] {
      say("interrupted; stopping the graph");
      stopping_ = true;
    });
    // Each round below reads the control socket and every child's output anyway: the watches
    // only wake the loop.
    loop_.watch_socket(*control_, {});

    if (!opts_.log_dir.empty()) fs::create_directories(opts_.log_dir, ec);
    for (const auto& n : g_.nodes) {
      if (n.host != opts_.host) continue;
      auto c = std::make_unique<Child>();
      c->spec = &n;
      if (!opts_.log_dir.empty()) c->log.open(opts_.log_dir + "/" + n.id + ".log", std::ios::app);
      children_.push_back(std::move(c));
    }
    if (children_.empty())
      return fail(2, "no node of graph '" + g_.name + "' is placed on " +
                         (opts_.host.empty() ? std::string("the default host") : "host '" + opts_.host + "'"));

    say("launching graph '" + g_.name + "' (" + std::to_string(children_.size()) + " node(s), namespace '" + g_.ns +
        "'" + (opts_.host.empty() ? "" : ", host '" + opts_.host + "'") + ")");
    launch_ns_ = runtime::now_ns();
    for (auto& c : children_) spawn(*c);
    loop();
    shutdown();
    summary();
    ::unlink(lock_path.c_str());
    return exit_code_;
  }

 private:
  int fail(int code, const std::string& msg) {
    std::cerr << "fires launch: " << msg << "\n";
    return code;
  }

  void say(const std::string& line) { std::cout << clock_prefix() << " [fires] " << line << std::endl; }

  void print_child_line(Child& c, const std::string& line) {
    const std::string text = clock_prefix() + " [" + c.spec->id + "] " + line;
    // Flushed per line: a node's lines must reach a pipe (a test, a tool, `tee`) when they happen.
    std::cout << text << std::endl;
    if (c.log.is_open()) c.log << text << std::endl;
  }

  void spawn(Child& c) {
    SpawnOptions so;
    so.argv = {c.spec->executable};
    so.argv.insert(so.argv.end(), c.spec->args.begin(), c.spec->args.end());
    for (const char* a : {"--graph", resolved_path_.c_str(), "--id", c.spec->id.c_str(), "--namespace", g_.ns.c_str(),
                          "--control", control_endpoint_.c_str()})
      so.argv.push_back(a);
    so.env = c.spec->env;
    so.env["FIRES_LAUNCHED"] = "1";
    so.env["FIRES_NODE_ID"] = c.spec->id;
    // How often this node was restarted: a node keeping a file of its own (the curve recorder)
    // goes on in it after a restart instead of starting it over.
    so.env["FIRES_RESTART"] = std::to_string(c.restarts);
    try {
      c.proc = std::make_unique<Subprocess>(so);
    } catch (const std::exception& e) {
      say("cannot start " + c.spec->id + ": " + e.what());
      c.state = ChildState::Failed;
      exit_code_ = 1;
      return;
    }
    c.state = ChildState::Running;
    c.spawn_ns = runtime::now_ns();
    c.last_hb_ns = 0;
    c.ready = false;
    c.health_killed = false;
    c.said_bye = false;
    say("started " + c.spec->id + " (pid " + std::to_string(c.proc->pid()) + ")" +
        (c.restarts ? " — restart " + std::to_string(c.restarts) : ""));
  }

  Child* find(const std::string& id) {
    for (auto& c : children_)
      if (c->spec->id == id) return c.get();
    return nullptr;
  }

  void send(Child& c, const char* kind, const std::string& arg = {}) {
    try {
      control_->send(zmq::buffer(c.spec->id), zmq::send_flags::sndmore | zmq::send_flags::dontwait);
      if (arg.empty()) {
        control_->send(zmq::buffer(kind, std::strlen(kind)), zmq::send_flags::dontwait);
      } else {
        control_->send(zmq::buffer(kind, std::strlen(kind)), zmq::send_flags::sndmore | zmq::send_flags::dontwait);
        control_->send(zmq::buffer(arg), zmq::send_flags::dontwait);
      }
    } catch (const zmq::error_t&) {
    }
  }

  /// "start" carries the graph's common start time (the epoch of simulated motion).
  void send_start(Child& c) { send(c, "start", std::to_string(started_ns_)); }

  void handle_control() {
    for (;;) {
      zmq::message_t idm;
      if (!control_->recv(idm, zmq::recv_flags::dontwait)) return;
      std::vector<zmq::message_t> parts;
      bool more = idm.more();
      while (more) {
        zmq::message_t m;
        (void)control_->recv(m, zmq::recv_flags::none);
        more = m.more();
        parts.push_back(std::move(m));
      }
      Child* c = find(idm.to_string());
      if (!c || parts.empty()) continue;
      const std::string kind = parts[0].to_string();
      if (kind != "hb" && kind != "bye" && c->state != ChildState::Running) continue;
      if (kind == "bye") {
        c->said_bye = true;
      } else if (kind == "hb") {
        c->last_hb_ns = runtime::now_ns();
        if (parts.size() == 2) {
          const auto* p = static_cast<const std::uint8_t*>(parts[1].data());
          std::vector<std::uint8_t> buf(p, p + parts[1].size());
          if (msgs::verify<msgs::Stats>(buf.data(), buf.size())) c->stats = std::move(buf);
        }
      } else if (kind == "ready") {
        c->ready = true;
        c->last_hb_ns = runtime::now_ns();
        if (graph_started_) {
          send_start(*c);
        } else {
          bool all = true;
          for (auto& x : children_) all &= x->state != ChildState::Running || x->ready;
          if (all) {
            graph_started_ = true;
            started_ns_ = runtime::now_ns();
            say("graph ready in " + fmt_s(runtime::ns_to_s(started_ns_ - launch_ns_)) + " s; starting sources");
            for (auto& x : children_)
              if (x->state == ChildState::Running) send_start(*x);
          }
        }
      }
    }
  }

  static std::string fmt_s(double s) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f", s);
    return buf;
  }

  void pump_output(Child& c, bool final = false) {
    if (!c.proc) return;
    auto pump = [&](int fd, std::string& buf, bool is_out) {
      if (fd < 0) return;
      const bool open = read_available(fd, buf);
      std::size_t pos;
      while ((pos = buf.find('\n')) != std::string::npos) {
        print_child_line(c, buf.substr(0, pos));
        buf.erase(0, pos + 1);
      }
      if (!open || final) {
        if (!buf.empty()) print_child_line(c, buf);
        buf.clear();
        if (!open) is_out ? c.proc->close_stdout() : c.proc->close_stderr();
      }
    };
    pump(c.proc->stdout_fd(), c.out_buf, true);
    pump(c.proc->stderr_fd(), c.err_buf, false);
  }

  void on_exit(Child& c) {
    pump_output(c, true);
    const int st = c.proc->status();
    c.last_status = st;
    const std::string why = c.health_killed ? "was killed by the health check (no heartbeat for " +
                                                  fmt_s(c.spec->health_check_timeout_s) + " s)"
                                            : describe_status(st);
    if (stopping_) {
      c.state = ChildState::Finished;
      return;
    }
    const bool clean = !c.health_killed && WIFEXITED(st) && WEXITSTATUS(st) == 0;
    // Exit code 2 is a node's "bad parameter / bad usage" (docs/runtime.md): a restart would fail
    // the same way, so it is never restarted, whatever the policy.
    const bool bad_usage = !c.health_killed && WIFEXITED(st) && WEXITSTATUS(st) == kExitBadUsage;
    const auto policy = c.spec->restart_policy;
    const bool wants_restart = !bad_usage && (policy == graph_file::RestartPolicy::Always ||
                                              (policy == graph_file::RestartPolicy::OnFailure && !clean));
    if (clean && !wants_restart) {
      say(c.spec->id + " finished (exit code 0)");
      c.state = ChildState::Finished;
      announce_end(c);
      return;
    }
    // The limit is a rate: only the restarts of the last restart_window count, for the limit and
    // for the backoff, so a long run survives occasional faults and a crash loop still gives up.
    const auto now = runtime::now_ns();
    const auto window = runtime::s_to_ns(c.spec->restart_window_s);
    while (!c.restart_ns.empty() && now - c.restart_ns.front() > window) c.restart_ns.pop_front();
    const int recent = static_cast<int>(c.restart_ns.size());
    if (wants_restart && recent < c.spec->max_restarts) {
      const double delay = std::min(c.spec->restart_delay_max_s, c.spec->restart_delay_s * std::pow(2.0, recent));
      ++c.restarts;
      c.restart_ns.push_back(now);
      c.state = ChildState::RestartPending;
      c.restart_at_ns = now + runtime::s_to_ns(delay);
      say(c.spec->id + " " + why + "; restarting in " + fmt_s(delay) + " s (restart " + std::to_string(recent + 1) +
          " of " + std::to_string(c.spec->max_restarts) + " within " + fmt_s(c.spec->restart_window_s) + " s)");
      return;
    }
    c.state = ChildState::Failed;
    failed_for_good_ = true;
    exit_code_ = 1;
    if (bad_usage)
      say(c.spec->id + " " + why + " (bad parameter or usage: it would fail the same way again); not restarting it");
    else if (wants_restart)
      say("giving up on " + c.spec->id + " after " + std::to_string(recent) + " restart(s) within " +
          fmt_s(c.spec->restart_window_s) + " s: it " + why);
    else
      say(c.spec->id + " " + why + " (restart_policy: " + graph_file::to_string(policy) + ")");
    if (c.spec->critical) {
      say(c.spec->id + " is critical; stopping the graph");
      stopping_ = true;
    }
  }

  // A node that finished normally has sent the end of each stream and waited for its subscribers
  // to read it, up to the graph's drain_timeout. One that did not (too far behind, or the end never
  // reached it) learns here how many messages the stream had, so its input ends by itself with the
  // missing ones counted (docs/runtime.md). The counts come from the node's final heartbeat.
  void announce_end(Child& c, double max_wait_s = 0.3) {
    // The final heartbeat and "bye" may still be in flight.
    const auto until = runtime::now_ns() + runtime::s_to_ns(max_wait_s);
    for (;;) {
      handle_control();
      if (c.said_bye || runtime::now_ns() >= until) break;
      ::usleep(5000);
    }
    if (c.stats.empty()) return;
    const auto* s = flatbuffers::GetRoot<msgs::Stats>(c.stats.data());
    if (!s->topics()) return;
    char instance[17];
    std::snprintf(instance, sizeof instance, "%016llx", static_cast<unsigned long long>(s->instance()));
    for (const auto* t : *s->topics()) {
      if (t->direction() != msgs::TopicDirection::Output || !t->topic()) continue;
      const std::string topic = t->topic()->str();
      const std::string arg = topic + " " + instance + " " + std::to_string(t->messages());
      for (auto& other : children_) {
        if (other->state != ChildState::Running || !other->proc) continue;
        for (const auto& in : other->spec->inputs)
          if (in.from == topic) {
            send(*other, "upstream_ended", arg);
            break;
          }
      }
    }
  }

  void supervise() {
    const auto now = runtime::now_ns();
    for (auto& cp : children_) {
      Child& c = *cp;
      if (c.state == ChildState::Running && c.proc && !c.proc->running()) on_exit(c);
      if (c.state == ChildState::RestartPending && !stopping_ && now >= c.restart_at_ns) spawn(c);
      if (c.state == ChildState::Running && c.spec->health_check_timeout_s > 0 && !c.health_killed) {
        // Before its first heartbeat a node gets the startup timeout to load and connect.
        const auto since = c.last_hb_ns ? c.last_hb_ns : c.spawn_ns;
        const double limit = c.last_hb_ns ? c.spec->health_check_timeout_s
                                          : std::max(c.spec->health_check_timeout_s, g_.startup_timeout_s);
        if (runtime::ns_to_s(now - since) > limit) {
          say(c.spec->id + ": no heartbeat for " + fmt_s(runtime::ns_to_s(now - since)) + " s; killing it (pid " +
              std::to_string(c.proc->pid()) + ")");
          c.health_killed = true;
          c.proc->signal(SIGKILL);
        }
      }
    }
    if (!graph_started_ && !stopping_ && runtime::ns_to_s(now - launch_ns_) > g_.startup_timeout_s) {
      say("the graph did not become ready within " + fmt_s(g_.startup_timeout_s) + " s:");
      for (auto& c : children_) {
        if (c->ready || c->state != ChildState::Running) continue;
        std::string state = "no heartbeat yet";
        if (!c->stats.empty()) state = flatbuffers::GetRoot<msgs::Stats>(c->stats.data())->state()->str();
        say("  " + c->spec->id + ": " + state);
      }
      exit_code_ = 1;
      stopping_ = true;
    }
    if (opts_.duration_s > 0 && graph_started_ && !stopping_ &&
        runtime::ns_to_s(now - started_ns_) >= opts_.duration_s) {
      say("duration of " + fmt_s(opts_.duration_s) + " s reached; stopping");
      stopping_ = true;
    }
    bool any_alive = false;
    for (auto& c : children_) any_alive |= c->state == ChildState::Running || c->state == ChildState::RestartPending;
    if (!any_alive) done_ = true;
  }

  // The children's output pipes open and close as they are spawned and exit.
  void watch_child_output() {
    for (int fd : watched_fds_) loop_.unwatch_fd(fd);
    watched_fds_.clear();
    for (auto& c : children_) {
      if (!c->proc) continue;
      for (int fd : {c->proc->stdout_fd(), c->proc->stderr_fd()})
        if (fd >= 0) {
          loop_.watch_fd(fd, POLLIN, {});
          watched_fds_.push_back(fd);
        }
    }
  }

  void loop() {
    while (!done_ && !stopping_) {
      watch_child_output();
      loop_.run_once(0.02);
      handle_control();
      for (auto& c : children_) pump_output(*c);
      supervise();
    }
  }

  static bool is_recorder(const Child& c) { return !c.spec->args.empty() && c.spec->args[0] == "record"; }

  bool alive(const Child& c) const { return c.state == ChildState::Running && c.proc; }

  // One budget for the whole stop: the graph's stop_timeout (1.5 s) from the moment it began, so a
  // SIGINT stops everything within 2 s, recorded or not (docs/runtime.md). The other nodes stop
  // first (stop + SIGTERM): their ends of stream and final counts go out as they stop. Recorders
  // (`fires record` nodes) stop last — once the others are gone, at the latest after a third of the
  // budget (a node's own stop drains for 0.25 s) — and are told how much of it is left: they wait
  // for the ends still missing only within it, and what has not come by then is counted as unknown.
  // At the budget's end whatever still runs is killed, and the summary and the exit code
  // (kExitKilledAtStop) say so.
  void shutdown() {
    const auto t0 = runtime::now_ns();
    const auto budget = runtime::s_to_ns(g_.stop_timeout_s);
    const auto deadline = t0 + budget;
    for (auto& c : children_)
      if (!is_recorder(*c) && alive(*c) && c->proc->running()) {
        send(*c, "stop");
        c->proc->signal(SIGTERM);
      }
    wait_stopped(false, t0 + budget / 3, deadline);
    const auto now = runtime::now_ns();
    const std::string left = fmt_s(std::max(0.0, runtime::ns_to_s(deadline - now)));
    for (auto& c : children_)
      if (is_recorder(*c) && alive(*c) && c->proc->running()) {
        send(*c, "stop", left);
        c->proc->signal(SIGTERM);
      }
    wait_stopped(true, deadline, deadline);
    // Every kill at once, then the reaping: a stopped (SIGSTOP) or hung node dies at SIGKILL at once.
    std::vector<Child*> killed;
    for (auto& c : children_) {
      if (!alive(*c)) continue;
      c->killed_at_stop_after_s = runtime::ns_to_s(runtime::now_ns() - t0);
      say(c->spec->id + " did not stop within " + fmt_s(g_.stop_timeout_s) + " s; killing it");
      c->proc->signal(SIGKILL);
      killed.push_back(c.get());
    }
    const auto reap_until = runtime::now_ns() + 1'000'000'000;  // one second for all, not per node
    for (Child* c : killed) {
      c->proc->wait_for(std::max(0.0, runtime::ns_to_s(reap_until - runtime::now_ns())));
      on_exit(*c);
      if (exit_code_ == 0) exit_code_ = kExitKilledAtStop;
    }
    // Reap anything a node left in its process group.
    for (auto& c : children_)
      if (c->proc && c->proc->pid() > 0) ::kill(-c->proc->pid(), SIGKILL);
  }

  // Serves the stopping nodes (output, control, the final counts of those that exit cleanly) until
  // none of them runs — the non-recorders only, or all with `all` — or `until`.
  void wait_stopped(bool all, std::int64_t until, std::int64_t deadline) {
    for (;;) {
      bool running = false;
      handle_control();  // the "bye" and final heartbeats announce_end needs
      for (auto& c : children_) {
        if (!alive(*c)) continue;
        pump_output(*c);
        if (c->proc->running()) {
          running |= all || !is_recorder(*c);
          continue;
        }
        on_exit(*c);
        if (WIFEXITED(c->last_status) && WEXITSTATUS(c->last_status) == 0)
          announce_end(*c, std::clamp(runtime::ns_to_s(deadline - runtime::now_ns()), 0.0, 0.3));
      }
      if (!running || runtime::now_ns() >= until) return;
      ::usleep(5000);
    }
  }

  void summary() {
    nlohmann::json nodes = nlohmann::json::array(), topics = nlohmann::json::array();
    std::cout << clock_prefix() << " [fires] summary:\n";
    char line[256];
    std::snprintf(line, sizeof line, "  %-28s %-3s %10s %9s %7s %8s %10s %10s\n", "topic", "dir", "messages", "rate_hz",
                  "drops", "rejected", "lat_p50_ms", "lat_p99_ms");
    std::cout << line;
    for (auto& c : children_) {
      nodes.push_back({{"id", c->spec->id},
                       {"restarts", c->restarts},
                       {"exit_code", c->proc ? exit_code_of(c->last_status) : -1},
                       {"state", c->state == ChildState::Failed   ? "failed"
                                 : c->killed_at_stop_after_s >= 0 ? "killed at stop"
                                                                  : "finished"},
                       {"pid", c->proc ? c->proc->pid() : -1}});
      if (c->killed_at_stop_after_s >= 0) nodes.back()["killed_after_s"] = c->killed_at_stop_after_s;
      if (c->stats.empty()) continue;
      const auto* s = flatbuffers::GetRoot<msgs::Stats>(c->stats.data());
      if (!s->topics()) continue;
      for (const auto* t : *s->topics()) {
        const bool in = t->direction() == msgs::TopicDirection::Input;
        const std::string name = in ? c->spec->id + "/" + t->name()->str() : t->topic()->str();
        std::snprintf(line, sizeof line, "  %-28s %-3s %10llu %9.1f %7llu %8llu %10.3f %10.3f\n", name.c_str(),
                      in ? "in" : "out", static_cast<unsigned long long>(t->messages()), t->rate_hz(),
                      static_cast<unsigned long long>(t->drops()), static_cast<unsigned long long>(t->rejected()),
                      t->latency_p50_s() * 1e3, t->latency_p99_s() * 1e3);
        std::cout << line;
        topics.push_back({{"node", c->spec->id},
                          {"name", t->name()->str()},
                          {"topic", t->topic()->str()},
                          {"direction", in ? "in" : "out"},
                          {"messages", t->messages()},
                          {"drops", t->drops()},
                          {"rejected", t->rejected()},
                          {"latency_p50_s", t->latency_p50_s()},
                          {"latency_p99_s", t->latency_p99_s()}});
      }
    }
    for (auto& c : children_)
      if (c->killed_at_stop_after_s >= 0)
        std::cout << clock_prefix() << " [fires] " << c->spec->id << " killed after " << fmt_s(g_.stop_timeout_s)
                  << " s at stop: its last output may be incomplete\n";
    if (opts_.json)
      std::cout << nlohmann::json{{"graph", g_.name},
                                  {"namespace", g_.ns},
                                  {"exit_code", exit_code_},
                                  {"nodes", nodes},
                                  {"topics", topics}}
                       .dump()
                << std::endl;
    std::cout.flush();
  }

  LaunchOptions opts_;
  graph_file::GraphSpec g_;
  std::string ns_dir_, resolved_path_, control_endpoint_;
  int lock_fd_ = -1;
  std::unique_ptr<zmq::socket_t> control_;
  runtime::EventLoop loop_;
  std::vector<int> watched_fds_;
  std::vector<std::unique_ptr<Child>> children_;
  std::int64_t launch_ns_ = 0, started_ns_ = 0;
  bool graph_started_ = false, stopping_ = false, done_ = false, failed_for_good_ = false;
  int exit_code_ = 0;
};

}  // namespace

int launch(const LaunchOptions& opts) {
  graph_file::Diagnostics diag;
  graph_file::GraphSpec g = graph_file::load_graph(opts.graph_path, diag);
  if (diag.ok()) {
    graph_file::Diagnostics edits;
    for (const auto& s : opts.sets)
      if (!graph_file::apply_set(g, s, edits)) break;
    for (const auto& r : opts.replaces)
      if (edits.ok() && !graph_file::apply_replace(g, r, edits)) break;
    if (!edits.ok()) {
      std::cerr << "fires launch: " << edits.summary() << "\n";
      return 2;
    }
    graph_file::ValidateOptions vo;
    vo.describe = describe_executable;
    graph_file::validate_graph(g, diag, vo);
  }
  if (!diag.ok()) {
    std::cerr << diag.format() << "fires launch: " << opts.graph_path << " has " << diag.problems.size()
              << " problem(s); nothing was started\n";
    return 2;
  }
  if (!opts.host.empty() && !g.hosts.count(opts.host)) {
    std::cerr << "fires launch: --host '" << opts.host << "' is not declared under 'hosts:' in " << opts.graph_path
              << "\n";
    return 2;
  }
  g.ns = opts.ns.empty() ? g.name : opts.ns;
  if (!opts.record.empty()) {
    launch::RecorderNodeOptions ro;
    ro.output = opts.record;
    ro.topics = opts.record_topics;
    ro.host = opts.host;
    ro.overwrite = opts.record_overwrite;
    if (auto err = launch::add_recorder_node(g, ro); !err.empty()) {
      std::cerr << "fires launch: " << err << "\n";
      return 2;
    }
  } else if (!opts.record_topics.empty()) {
    std::cerr << "fires launch: --record-topic needs --record FILE.db\n";
    return 2;
  }
  int result = 0;
  {
    Launcher l(opts, std::move(g));
    result = l.run();
  }
  return result;
}

}  // namespace fires::launch
