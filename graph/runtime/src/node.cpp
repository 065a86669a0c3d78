// The node runtime: sockets, readiness, heartbeats, statistics on the event loop (see node.hpp).
#include "fires/runtime/node.hpp"

#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>

#include "fires/msgs/schema.hpp"
#include "fires/runtime/buffer_pool.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/control_link.hpp"
#include "fires/runtime/endpoints.hpp"
#include "fires/runtime/event_loop.hpp"
#include "fires/runtime/log.hpp"
#include "fires/runtime/stats.hpp"
#include "fires/runtime/wire.hpp"

namespace fires::runtime {

namespace {
constexpr std::size_t kLargeMessage = 64 * 1024;
constexpr int kQueueBatch = 256;
// A stop by signal or launcher stops the whole graph: its ends of stream wait only this long for
// subscribers (the launcher kills what is left after the graph's stop_timeout anyway).
constexpr double kStopDrainS = 0.25;
// After the launcher announced an upstream's final count, a silent input ends after this long.
constexpr double kAnnouncedEndQuietS = 1.0;
}  // namespace

namespace detail {
struct OutputPort {
  std::string name;
  std::string type;
  std::unique_ptr<runtime::TopicPublisher> pub;
  flatbuffers::FlatBufferBuilder fbb{1024};
  /// Buffers of this output's large messages, back from ZeroMQ once sent (buffer_pool.hpp).
  std::shared_ptr<BufferPool> pool = BufferPool::create();
  TrafficCounter traffic;
  bool internal = false;
};

void publish_builder(OutputPort& port, flatbuffers::FlatBufferBuilder& fbb, std::int64_t source_ns) {
  const std::size_t size = fbb.GetSize();
  if (size >= kLargeMessage) {
    // Hand the builder's buffer to ZeroMQ without copying; give the port a fresh builder sized
    // for the next message of this stream, drawing from the port's pool (a recycled block: no
    // page faults per frame).
    zmq::message_t msg = message_from_builder(fbb);
    port.fbb = flatbuffers::FlatBufferBuilder(size + size / 8 + 1024, BufferPool::allocator(port.pool), true);
    port.pub->send(std::move(msg), source_ns);
  } else {
    port.pub->send_copy(fbb.GetBufferPointer(), size, source_ns);
  }
  port.traffic.messages = port.pub->messages;
  port.traffic.bytes = port.pub->bytes;
  port.traffic.drops = port.pub->drops;
}

void publish_bytes(OutputPort& port, const std::uint8_t* data, std::size_t size, std::int64_t source_ns) {
  port.pub->send_copy(data, size, source_ns);
  port.traffic.messages = port.pub->messages;
  port.traffic.bytes = port.pub->bytes;
  port.traffic.drops = port.pub->drops;
}

std::size_t port_subscribers(const OutputPort& port) { return port.pub->attached_count(); }

flatbuffers::FlatBufferBuilder& port_builder(OutputPort& port) { return port.fbb; }
std::uint64_t port_next_seq(const OutputPort& port) { return port.pub->next_seq(); }
}  // namespace detail

struct InputPort {
  std::string name;
  InputConfig spec;
  std::string type;
  std::unique_ptr<runtime::TopicSubscriber> sub;
  std::function<void(const MessageInfo&)> handler;
  TrafficCounter traffic;
  RollingSamples latency{2048};
  RollingSamples processing{2048};
  RollingSamples transport{2048};
  std::int64_t last_rx_ns = 0;
  bool timeout_reported = false;
  std::uint64_t replaced = 0;  // keep_last drops
  std::deque<runtime::Event> pending;
};

struct Node::Impl {
  NodeConfig cfg;
  NodeInterface iface;
  Params params;
  NodeOptions opts;
  std::shared_ptr<spdlog::logger> logger;
  std::uint64_t instance = runtime::random_instance();
  std::int64_t created_ns = now_ns();
  std::int64_t start_ns = 0;
  std::int64_t graph_start_ns = 0;

  std::vector<std::unique_ptr<detail::OutputPort>> outputs;
  std::vector<std::unique_ptr<InputPort>> inputs;
  detail::OutputPort* stats_port = nullptr;
  detail::OutputPort* diag_port = nullptr;
  std::unique_ptr<ControlLink> control;

  EventLoop loop;
  std::atomic<int> requested_exit{-1};

  bool ready_reported = false;
  bool started = false;
  bool stopping = false;
  /// The stop came from a signal, the launcher or request_stop (not from the node's own work).
  bool stop_requested = false;
  int announced_end_timer = 0;
  int exit_code = 0;
  std::int64_t last_wait_log = 0;

  std::vector<std::function<void()>> start_cbs, stop_cbs;
  std::function<void()> inputs_closed_cb;
  std::function<void(const std::string&, const std::string&)> restart_cb;
  std::function<void(const std::string&, double)> timeout_cb;
  RateLimiter limiter;

  InputPort* find_input(const std::string& n) {
    for (auto& i : inputs)
      if (i->name == n) return i.get();
    return nullptr;
  }

  void stop(int code) {
    if (!stopping) exit_code = code;
    stopping = true;
  }
  void diagnostic(msgs::Severity severity, const std::string& code, const std::string& text,
                  const std::string& subject);
  /// Watches the control socket, the outputs (subscriptions) and the inputs, in that order.
  void watch_sockets();
  std::string readiness(bool* ready) const;
  void report_readiness();
  void send_control(const char* kind, const std::uint8_t* data = nullptr, std::size_t size = 0);
  void handle_control();
  void build_stats(flatbuffers::FlatBufferBuilder& b);
  void heartbeat();
  void publish_stats();
  void check_input_timeouts();
  void start(std::int64_t graph_start);
  void dispatch(InputPort& in, runtime::Event& ev);
  /// Accounting, diagnostics and control events; true when `ev` is data to dispatch.
  bool handle_event(InputPort& in, runtime::Event& ev);
  void drain_input(InputPort& in);
  /// While finishing: reads and discards an input, so its end of stream is still acknowledged
  /// (two nodes finishing together on a cycle must not wait for each other).
  void discard_input(InputPort& in);
  /// The launcher's "upstream_ended TOPIC INSTANCE MESSAGES" (see TopicSubscriber::expect_end).
  void upstream_ended(const std::string& arg);
  void end_streams();
  void finish();
};

// ---- construction -------------------------------------------------------------------------

Node::Node(const NodeConfig& cfg, const NodeInterface& iface, const NodeOptions& opts)
    : impl_(std::make_unique<Impl>()) {
  auto& s = *impl_;
  s.cfg = cfg;
  s.iface = iface;
  s.opts = opts;
  s.params = cfg.params;
  const std::string& id = cfg.id;
  s.logger = make_logger(id, opts.log_level);
  for (const auto& o : cfg.outputs) {
    const bool internal = o.name == kStatsOutput || o.name == kDiagOutput;
    if (!internal && !iface.find_output(o.name))
      throw std::invalid_argument("node '" + id + "': this executable has no output '" + o.name + "'");
    auto port = std::make_unique<detail::OutputPort>();
    port->name = o.name;
    port->type = o.type;
    port->internal = internal;
    make_endpoint_dir(o.endpoint);
    try {
      port->pub = std::make_unique<runtime::TopicPublisher>(id + "/" + o.name, o.endpoint, o.type, id, s.instance,
                                                            o.subscribers, o.hwm > 0 ? o.hwm : 1000);
    } catch (const zmq::error_t& e) {
      throw std::runtime_error("node '" + id + "': cannot bind output '" + o.name + "' at " + o.endpoint + ": " +
                               e.what());
    }
    if (o.name == kStatsOutput) s.stats_port = port.get();
    if (o.name == kDiagOutput) s.diag_port = port.get();
    s.outputs.push_back(std::move(port));
  }
  if (!s.stats_port || !s.diag_port)
    throw std::invalid_argument("node '" + id + "': the configuration lacks the _stats or _diag output");
  for (const auto& in : cfg.inputs) {
    if (!iface.find_input(in.name))
      throw std::invalid_argument("node '" + id + "': this executable has no input '" + in.name + "'");
    auto port = std::make_unique<InputPort>();
    port->name = in.name;
    port->spec = in;
    port->type = in.type;
    const int hwm = in.policy == QueuePolicy::Queue ? in.depth : 1000;
    port->sub = std::make_unique<runtime::TopicSubscriber>(in.topic, in.endpoint, in.type, id + "/" + in.name, hwm);
    s.inputs.push_back(std::move(port));
  }
  if (!opts.control_endpoint.empty()) s.control = std::make_unique<ControlLink>(opts.control_endpoint, id);
  s.watch_sockets();
}

Node::~Node() = default;

const std::string& Node::id() const { return impl_->cfg.id; }
const Params& Node::params() const { return impl_->params; }
spdlog::logger& Node::log() { return *impl_->logger; }
bool Node::started() const { return impl_->started; }
bool Node::stopping() const { return impl_->stopping; }
std::int64_t Node::graph_start_ns() const { return impl_->graph_start_ns; }

detail::OutputPort* Node::find_output(const std::string& name, std::string_view type) {
  for (auto& o : impl_->outputs)
    if (o->name == name && !o->internal) {
      if (o->type != type)
        throw std::logic_error("output '" + name + "' carries " + o->type + ", not " + std::string(type));
      return o.get();
    }
  throw std::logic_error("node '" + id() + "' has no output '" + name + "'");
}

RawOutput Node::raw_output(const std::string& name) {
  for (auto& o : impl_->outputs)
    if (o->name == name && !o->internal) return RawOutput(o.get(), o->type);
  throw std::logic_error("node '" + id() + "' has no output '" + name + "'");
}

void Node::set_input_handler(const std::string& input, std::string_view type,
                             bool (*verify)(const std::uint8_t*, std::size_t),
                             std::function<void(const MessageInfo&)> handler) {
  const auto* decl = impl_->iface.find_input(input);
  if (!decl) throw std::logic_error("node '" + id() + "' declares no input '" + input + "'");
  if (decl->type != type)
    throw std::logic_error("input '" + input + "' is declared as " + decl->type + ", not " + std::string(type));
  if (auto* port = impl_->find_input(input)) {
    port->handler = std::move(handler);
    port->sub->set_verifier(verify);
  }
}

bool Node::input_connected(const std::string& input) const {
  for (const auto& i : impl_->inputs)
    if (i->name == input) return true;
  return false;
}

void Node::on_start(std::function<void()> cb) { impl_->start_cbs.push_back(std::move(cb)); }
void Node::on_stop(std::function<void()> cb) { impl_->stop_cbs.push_back(std::move(cb)); }
void Node::on_inputs_closed(std::function<void()> cb) { impl_->inputs_closed_cb = std::move(cb); }
void Node::on_upstream_restart(std::function<void(const std::string&, const std::string&)> cb) {
  impl_->restart_cb = std::move(cb);
}
void Node::on_input_timeout(std::function<void(const std::string&, double)> cb) { impl_->timeout_cb = std::move(cb); }

// Every user callback is wrapped in the node's stop check: once stopping, none of them runs.
int Node::every(double period_s, std::function<void()> cb) {
  return impl_->loop.every(period_s, [s = impl_.get(), cb = std::move(cb)] {
    if (!s->stopping) cb();
  });
}

int Node::after(double delay_s, std::function<void()> cb) {
  return impl_->loop.after(delay_s, [s = impl_.get(), cb = std::move(cb)] {
    if (!s->stopping) cb();
  });
}

void Node::cancel(int timer_id) { impl_->loop.cancel(timer_id); }

void Node::watch_fd(int fd, short events, std::function<void(short)> cb) {
  impl_->loop.watch_fd(fd, events, [s = impl_.get(), cb = std::move(cb)](short revents) {
    if (!s->stopping) cb(revents);
  });
}

void Node::unwatch_fd(int fd) { impl_->loop.unwatch_fd(fd); }

void Node::stop(int exit_code) { impl_->stop(exit_code); }

void Node::request_stop(int exit_code) {
  impl_->requested_exit = exit_code;
  impl_->loop.wake();
}

void Node::diagnostic(msgs::Severity severity, const std::string& code, const std::string& text,
                      const std::string& subject) {
  impl_->diagnostic(severity, code, text, subject);
}

void Node::Impl::diagnostic(msgs::Severity severity, const std::string& code, const std::string& text,
                            const std::string& subject) {
  switch (severity) {
    case msgs::Severity::Debug: logger->debug("{}", text); break;
    case msgs::Severity::Info: logger->info("{}", text); break;
    case msgs::Severity::Warning: logger->warn("{}", text); break;
    default: logger->error("{}", text); break;
  }
  auto& b = diag_port->fbb;
  b.Clear();
  b.Finish(msgs::CreateDiagnosticDirect(b, severity, code.c_str(), text.c_str(), subject.c_str()));
  detail::publish_builder(*diag_port, b, now_ns());
}

// ---- running ------------------------------------------------------------------------------

void Node::Impl::watch_sockets() {
  if (control) loop.watch_socket(control->socket(), [this](short) { handle_control(); });
  for (auto& o : outputs) loop.watch_socket(o->pub->socket(), [p = o.get()](short) { p->pub->handle_subscriptions(); });
  for (auto& in : inputs)
    loop.watch_socket(in->sub->socket(), [this, p = in.get()](short) {
      if (!stopping)
        drain_input(*p);
      else
        discard_input(*p);
    });
}

std::string Node::Impl::readiness(bool* ready) const {
  std::string waiting;
  for (const auto& in : inputs)
    if (!in->sub->welcomed())
      waiting += (waiting.empty() ? "" : "; ") + ("input '" + in->name + "' not connected to " + in->spec.topic);
  for (const auto& o : outputs)
    if (!o->internal && !o->pub->all_expected_attached()) {
      std::string m;
      for (const auto& x : o->pub->missing()) m += (m.empty() ? "" : ", ") + x;
      waiting += (waiting.empty() ? "" : "; ") + ("output '" + o->name + "' waiting for " + m);
    }
  *ready = waiting.empty();
  return waiting;
}

// Readiness is reported once; a standalone node (no launcher) starts itself.
void Node::Impl::report_readiness() {
  if (ready_reported) return;
  bool ready = false;
  const std::string waiting = readiness(&ready);
  if (ready) {
    ready_reported = true;
    send_control("ready");
    if (!control) start(0);
  } else if (!control && now_ns() - created_ns > 3'000'000'000 && now_ns() - last_wait_log > 3'000'000'000) {
    last_wait_log = now_ns();
    logger->info("waiting: {}", waiting);
  }
}

void Node::Impl::send_control(const char* kind, const std::uint8_t* data, std::size_t size) {
  if (control) control->send(kind, data, size);
}

void Node::Impl::handle_control() {
  for (const auto& c : control->receive()) {
    if (c.kind == "start") {
      start(std::strtoll(c.arg.c_str(), nullptr, 10));
    } else if (c.kind == "stop") {
      stop_requested = true;
      stop(0);
    } else if (c.kind == "upstream_ended") {
      upstream_ended(c.arg);
    }
  }
}

void Node::Impl::upstream_ended(const std::string& arg) {
  std::istringstream is(arg);
  std::string topic, instance_hex;
  std::uint64_t total = 0;
  if (!(is >> topic >> instance_hex >> total)) {
    logger->warn("ignoring a malformed upstream_ended notice from the launcher: '{}'", arg);
    return;
  }
  const auto instance = std::strtoull(instance_hex.c_str(), nullptr, 16);
  bool any = false;
  for (auto& in : inputs)
    if (in->spec.topic == topic && !(in->sub->ended() && in->sub->publisher_instance() == instance)) {
      logger->debug("input '{}': {} finished after {} message(s)", in->name, topic, total);
      in->sub->expect_end(instance, total, kAnnouncedEndQuietS);
      any = true;
    }
  // A silent socket never wakes the loop: look at such inputs a few times a second.
  if (any && !announced_end_timer)
    announced_end_timer = loop.every(0.1, [this] {
      if (stopping) return;
      for (auto& in : inputs)
        if (in->sub->end_expected()) drain_input(*in);
    });
}

void Node::Impl::build_stats(flatbuffers::FlatBufferBuilder& b) {
  const auto now = now_ns();
  std::vector<flatbuffers::Offset<msgs::TopicStats>> topics;
  for (auto& o : outputs) {
    if (o->internal) continue;
    o->traffic.snapshot(now);
    const auto topic = b.CreateString(o->pub->topic());
    topics.push_back(msgs::CreateTopicStats(
        b, b.CreateString(o->name), topic, msgs::TopicDirection::Output, b.CreateString(o->type), o->pub->messages,
        o->pub->bytes, o->pub->drops, 0, o->traffic.rate_hz, o->traffic.bandwidth_bps, 0, 0, 0, 0, 0,
        static_cast<std::uint32_t>(o->pub->attached_count()), static_cast<std::uint32_t>(o->pub->expected_count()), 0));
  }
  for (auto& in : inputs) {
    auto& sub = *in->sub;
    in->traffic.messages = sub.messages;
    in->traffic.bytes = sub.bytes;
    in->traffic.snapshot(now);
    topics.push_back(msgs::CreateTopicStats(
        b, b.CreateString(in->name), b.CreateString(in->spec.topic), msgs::TopicDirection::Input,
        b.CreateString(in->type), sub.messages, sub.bytes, sub.drops + in->replaced, sub.rejected, in->traffic.rate_hz,
        in->traffic.bandwidth_bps, in->latency.percentile(0.5), in->latency.percentile(0.99), in->latency.max(),
        in->processing.percentile(0.5), in->processing.percentile(0.99), sub.welcomed() ? 1u : 0u, 1u, sub.restarts,
        in->transport.percentile(0.5), in->transport.percentile(0.99)));
  }
  bool ready = false;
  std::string state = stopping ? "stopping" : started ? "running" : readiness(&ready);
  if (!started && ready) state = "ready";
  b.Finish(msgs::CreateStats(b, b.CreateString(cfg.id), static_cast<int>(::getpid()), instance,
                             ns_to_s(now - created_ns), b.CreateString(state), b.CreateVector(topics), graph_start_ns));
}

// Heartbeats carry the node's statistics to the launcher's health check.
void Node::Impl::heartbeat() {
  flatbuffers::FlatBufferBuilder b(1024);
  build_stats(b);
  send_control("hb", b.GetBufferPointer(), b.GetSize());
}

void Node::Impl::publish_stats() {
  auto& b = stats_port->fbb;
  b.Clear();
  build_stats(b);
  detail::publish_builder(*stats_port, b, now_ns());
}

void Node::Impl::check_input_timeouts() {
  if (!started) return;
  const auto now = now_ns();
  for (auto& in : inputs) {
    if (in->spec.timeout_s <= 0 || in->timeout_reported || in->sub->ended()) continue;
    const auto since = std::max(in->last_rx_ns, start_ns);
    const double silent = ns_to_s(now - since);
    if (silent < in->spec.timeout_s) continue;
    in->timeout_reported = true;
    diagnostic(
        msgs::Severity::Warning, "input_timeout",
        "input '" + in->name + "': no message from " + in->spec.topic + " for " + fmt::format("{:.2f}", silent) + " s",
        in->name);
    if (timeout_cb) timeout_cb(in->name, silent);
  }
}

void Node::Impl::start(std::int64_t graph_start) {
  if (started) return;
  started = true;
  start_ns = now_ns();
  graph_start_ns = graph_start > 0 ? graph_start : start_ns;
  for (auto& cb : start_cbs) cb();
}

void Node::Impl::dispatch(InputPort& in, runtime::Event& ev) {
  const auto& rx = *ev.data;
  const auto* env = rx.envelope;
  MessageInfo info;
  info.input = in.name;
  info.topic = rx.topic;
  info.origin = env->origin()->string_view();
  info.seq = env->seq();
  info.source_ns = env->source_ns();
  info.publish_ns = env->publish_ns();
  info.receive_ns = rx.receive_ns;
  info.payload = rx.payload;
  info.payload_size = rx.payload_size;
  if (info.source_ns > 0) in.latency.add(ns_to_s(rx.receive_ns - info.source_ns));
  if (info.publish_ns > 0) in.transport.add(ns_to_s(rx.receive_ns - info.publish_ns));
  in.last_rx_ns = rx.receive_ns;
  in.timeout_reported = false;
  if (!in.handler) return;
  const auto t0 = now_ns();
  try {
    in.handler(info);
  } catch (const std::exception& e) {
    logger->error("input '{}': the message handler failed: {}", in.name, e.what());
    stop(1);
  }
  in.processing.add(ns_to_s(now_ns() - t0));
}

bool Node::Impl::handle_event(InputPort& in, runtime::Event& ev) {
  const auto now = now_ns();
  if (ev.upstream_restarted) {
    diagnostic(msgs::Severity::Warning, "upstream_restarted",
               "input '" + in.name + "': upstream " + in.spec.topic + " restarted", in.name);
    if (restart_cb) restart_cb(in.name, in.spec.publisher);
  }
  if (ev.gap > 0 && limiter.allow("gap/" + in.name, now))
    diagnostic(msgs::Severity::Warning, "messages_lost",
               "input '" + in.name + "': " + std::to_string(ev.gap) + " message(s) from " + in.spec.topic +
                   " lost (sequence gap; " + std::to_string(in.sub->drops) + " in total)",
               in.name);
  switch (ev.kind) {
    case runtime::EventKind::Data: return true;
    case runtime::EventKind::Welcome: logger->debug("input '{}' connected to {}", in.name, in.spec.topic); break;
    case runtime::EventKind::EndOfStream: {
      if (ev.announced)
        logger->info(
            "input '{}': {} finished after {} message(s) without its end of stream reaching this node; "
            "the input ends here",
            in.name, in.spec.topic, ev.publisher_seq);
      else
        logger->info("input '{}': end of stream from {}", in.name, in.spec.topic);
      bool all = true;
      for (const auto& i : inputs) all &= i->sub->ended();
      if (all) {
        if (inputs_closed_cb)
          inputs_closed_cb();
        else
          stop(0);
      }
      break;
    }
    case runtime::EventKind::Rejected: {
      std::uint64_t suppressed = 0;
      if (limiter.allow("reject/" + in.name, now, &suppressed))
        diagnostic(msgs::Severity::Warning, "message_rejected",
                   "input '" + in.name + "': dropped a message: " + ev.reason +
                       (suppressed ? " (" + std::to_string(suppressed) + " more rejected in the last second)" : "") +
                       "; " + std::to_string(in.sub->rejected) + " rejected in total",
                   in.name);
      break;
    }
  }
  return false;
}

void Node::Impl::drain_input(InputPort& in) {
  if (in.spec.policy == QueuePolicy::KeepLast) {
    // Only data is replaced; a control event (end of stream...) first flushes what is kept, so
    // nothing kept is lost behind it.
    const std::size_t depth = static_cast<std::size_t>(in.spec.depth);
    auto flush = [&] {
      while (!in.pending.empty() && !stopping) {
        auto ev = std::move(in.pending.front());
        in.pending.pop_front();
        dispatch(in, ev);
      }
    };
    while (auto ev = in.sub->receive()) {
      if (ev->kind != runtime::EventKind::Data) {
        flush();
        handle_event(in, *ev);
        continue;
      }
      handle_event(in, *ev);
      in.pending.push_back(std::move(*ev));
      if (in.pending.size() > depth) {
        in.pending.pop_front();
        ++in.replaced;
      }
    }
    flush();
  } else {
    for (int i = 0; i < kQueueBatch && !stopping; ++i) {
      auto ev = in.sub->receive();
      if (!ev) break;
      if (handle_event(in, *ev)) dispatch(in, *ev);
    }
  }
}

void Node::Impl::discard_input(InputPort& in) {
  for (int i = 0; i < kQueueBatch; ++i)
    if (!in.sub->receive()) break;
}

// The end of every stream, then the wait until every subscriber has read it (docs/runtime.md): a
// normal finish waits up to the graph's drain_timeout, a requested stop only kStopDrainS. The loop
// keeps serving control (a stop shortens the wait), signals and subscriptions, and heartbeats.
void Node::Impl::end_streams() {
  std::vector<detail::OutputPort*> open;
  for (auto& o : outputs)
    if (!o->internal) open.push_back(o.get());
  if (open.empty()) return;
  std::vector<char> sent(open.size(), 0);
  const auto t0 = now_ns();
  auto next_hb = t0 + s_to_ns(cfg.heartbeat_interval_s);
  // Repeats of an end not yet acknowledged, 10 ms apart at first, then up to 0.5 s (ZeroMQ drops
  // it silently for a subscriber whose queue overflowed; TopicPublisher::send_end_of_stream).
  std::vector<std::int64_t> next_send(open.size(), t0), interval(open.size(), 10'000'000);
  for (;;) {
    bool done = true;
    const auto now_send = now_ns();
    for (std::size_t i = 0; i < open.size(); ++i) {
      auto& pub = *open[i]->pub;
      pub.handle_subscriptions();
      if ((!sent[i] || pub.unacknowledged() > 0) && now_send >= next_send[i]) {
        const bool ok = pub.send_end_of_stream();
        sent[i] = sent[i] || ok;
        if (ok) interval[i] = std::min<std::int64_t>(interval[i] * 2, 500'000'000);
        next_send[i] = now_send + (ok ? interval[i] : 2'000'000);
      }
      done = done && sent[i] && pub.unacknowledged() == 0;
    }
    if (done) return;
    const auto now = now_ns();
    const double limit = stop_requested ? std::min(kStopDrainS, cfg.drain_timeout_s) : cfg.drain_timeout_s;
    if (now - t0 >= s_to_ns(limit)) break;
    if (now >= next_hb) {
      heartbeat();
      next_hb = now + s_to_ns(cfg.heartbeat_interval_s);
    }
    loop.run_once(0.005);
  }
  const double waited = ns_to_s(now_ns() - t0);
  for (std::size_t i = 0; i < open.size(); ++i) {
    auto& pub = *open[i]->pub;
    if (sent[i] && pub.unacknowledged() == 0) continue;
    const std::string what =
        sent[i] ? std::to_string(pub.unacknowledged()) + " subscriber(s) had not read the end of stream"
                : std::string("a subscriber's queue stayed full, so the end of stream was not sent");
    (stop_requested ? logger->debug("output '{}': {} after {:.2f} s", open[i]->name, what, waited)
                    : logger->warn("output '{}': {} after {:.2f} s (drain_timeout); they count what they miss once "
                                   "the launcher tells them this node's final count",
                                   open[i]->name, what, waited));
    pub.set_linger(0);  // what is still queued is counted as lost downstream
  }
}

// Stop callbacks, end of stream on every output, the final statistics and "bye" to the launcher,
// then the inputs detach.
void Node::Impl::finish() {
  for (auto& cb : stop_cbs) {
    try {
      cb();
    } catch (const std::exception& e) {
      logger->error("stop handler failed: {}", e.what());
      exit_code = 1;
    }
  }
  if (exit_code == 0 && cfg.end_streams_on_exit) end_streams();
  heartbeat();  // so the launcher's summary counts every message
  const std::string code = std::to_string(exit_code);
  send_control("bye", reinterpret_cast<const std::uint8_t*>(code.data()), code.size());
  // From here on no input is read. A process would exit and close its sockets; a Node that lives
  // on (nodes on threads in one process) leaves its topics instead, so a publisher still draining
  // does not wait its whole drain_timeout for an end this node will never read.
  for (auto& in : inputs) in->sub->detach();
}

int Node::run() {
  auto& s = *impl_;
  // The first heartbeat goes out at once: from here on the launcher's health check applies
  // (before it, the node gets the startup timeout to load and connect).
  s.heartbeat();
  every(s.cfg.heartbeat_interval_s, [&s] { s.heartbeat(); });
  every(s.cfg.stats_interval_s, [&s] { s.publish_stats(); });
  bool any_timeout = false;
  for (const auto& in : s.inputs) any_timeout |= in->spec.timeout_s > 0;
  if (any_timeout) every(0.05, [&s] { s.check_input_timeouts(); });
  s.loop.on_wake([&s] {
    if (const int code = s.requested_exit.load(); code >= 0) {
      s.stop_requested = true;
      s.stop(code);
    }
  });
  s.loop.on_stop_signal([&s] {
    s.logger->debug("signal received, stopping");
    s.stop_requested = true;
    s.stop(0);
  });

  s.logger->debug("node {} up (pid {}), {} input(s), {} output(s)", s.cfg.id, ::getpid(), s.inputs.size(),
                  s.outputs.size() - 2);
  while (!s.stopping) {
    s.report_readiness();
    // A standalone node starts inside report_readiness; its start callbacks may have stopped it,
    // and the wait below would then last until the next timer (a heartbeat: 0.25 s).
    if (s.stopping) break;
    // A bounded wait keeps readiness logging alive even when nothing happens.
    s.loop.run_once(s.ready_reported ? -1 : 0.2);
  }
  s.finish();
  return s.exit_code;
}

}  // namespace fires::runtime
