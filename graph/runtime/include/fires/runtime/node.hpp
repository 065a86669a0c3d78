// fires/runtime/node.hpp — the node runtime every FIRES process links.
//
// A node declares its interface (NodeInterface), then `graph_file::run_node`
// (fires/graph_file/run_node.hpp) loads its entry from the graph, connects its inputs, binds its
// outputs and runs a single-threaded event loop: input callbacks, timers, watched file
// descriptors, heartbeats and statistics all run on that one thread, so a callback that hangs
// stops the heartbeats and the launcher's health check sees it.
//
//   int main(int argc, char** argv) {
//     fires::runtime::NodeInterface iface("relay", "Forwards counters");
//     iface.input<fires::msgs::Counter>("in", "counters").output<fires::msgs::Counter>("out", "...");
//     return fires::graph_file::run_node(argc, argv, iface, [](fires::runtime::Node& node) {
//       auto out = node.output<fires::msgs::Counter>("out");
//       node.on_message<fires::msgs::Counter>("in", [out](const auto& m) mutable {
//         auto& b = out.builder();
//         out.publish(fires::msgs::CreateCounter(b, m->value() + 1), m.info.source_ns);
//       });
//     });
//   }
//
// Lifecycle: ready (every input greeted by its publisher, every output has every subscriber
// the graph wires to it) → the launcher sends start when the whole graph is ready → on_start
// callbacks run (sources begin emitting there) → ... → stop (signal, launcher, node.stop() or
// all inputs ended) → on_stop callbacks → end-of-stream on every output, and after a normal
// finish a wait (up to the graph's drain_timeout) until every subscriber has read it
// (docs/runtime.md) → exit code.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include <spdlog/spdlog.h>

#include "fires/msgs/messages.hpp"
#include "fires/runtime/interface.hpp"
#include "fires/runtime/node_config.hpp"

namespace fires::runtime {

/// Metadata of a received message (valid during the callback).
struct MessageInfo {
  std::string_view input;
  std::string_view topic;
  std::string_view origin;
  std::uint64_t seq = 0;
  std::int64_t source_ns = 0;
  std::int64_t publish_ns = 0;
  std::int64_t receive_ns = 0;
  const std::uint8_t* payload = nullptr;
  std::size_t payload_size = 0;
};

/// A received, verified message of type T (valid during the callback).
template <msgs::Message T>
struct Message {
  const T& msg;
  const MessageInfo& info;
  const T* operator->() const { return &msg; }
};

class Node;
namespace detail {
struct OutputPort;
void publish_builder(OutputPort& port, flatbuffers::FlatBufferBuilder& fbb, std::int64_t source_ns);
flatbuffers::FlatBufferBuilder& port_builder(OutputPort& port);
std::uint64_t port_next_seq(const OutputPort& port);
void publish_bytes(OutputPort& port, const std::uint8_t* data, std::size_t size, std::int64_t source_ns);
std::size_t port_subscribers(const OutputPort& port);
}  // namespace detail

/// Typed handle of an output; cheap to copy, valid while the Node lives.
template <msgs::Message T>
class Output {
 public:
  Output() = default;
  /// The output's builder, cleared; build the payload in it, then publish(root, ...).
  flatbuffers::FlatBufferBuilder& builder() {
    auto& b = detail::port_builder(*port_);
    b.Clear();
    return b;
  }
  /// Finishes the builder with `root` and publishes it. source_ns: capture time of the oldest
  /// sensor data this message derives from (docs/architecture.md §4).
  void publish(flatbuffers::Offset<T> root, std::int64_t source_ns) {
    auto& b = detail::port_builder(*port_);
    b.Finish(root);
    detail::publish_builder(*port_, b, source_ns);
  }
  /// Object-API convenience: packs and publishes.
  void publish(const typename T::NativeTableType& obj, std::int64_t source_ns) {
    auto& b = builder();
    publish(T::Pack(b, &obj), source_ns);
  }
  std::uint64_t next_seq() const { return detail::port_next_seq(*port_); }
  explicit operator bool() const { return port_ != nullptr; }

 private:
  friend class Node;
  explicit Output(detail::OutputPort* p) : port_(p) {}
  detail::OutputPort* port_ = nullptr;
};

/// Untyped handle of an output, for nodes that forward payloads they did not build (`fires
/// replay`). Cheap to copy, valid while the Node lives.
class RawOutput {
 public:
  RawOutput() = default;
  /// Publishes a finished FlatBuffer of type(). Precondition: the caller verified the bytes
  /// as that type (receivers verify again and drop what fails).
  void publish(const std::uint8_t* data, std::size_t size, std::int64_t source_ns) {
    detail::publish_bytes(*port_, data, size, source_ns);
  }
  /// Fully qualified message type of the output.
  const std::string& type() const { return type_; }
  std::uint64_t next_seq() const { return detail::port_next_seq(*port_); }
  /// Subscribers attached now (expected by the graph or not, e.g. taps and recorders).
  std::size_t subscribers() const { return detail::port_subscribers(*port_); }
  explicit operator bool() const { return port_ != nullptr; }

 private:
  friend class Node;
  RawOutput(detail::OutputPort* p, std::string type) : port_(p), type_(std::move(type)) {}
  detail::OutputPort* port_ = nullptr;
  std::string type_;
};

/// Runtime options not in the graph file (from the command line).
struct NodeOptions {
  /// Launcher control endpoint; empty = standalone (the node starts itself once ready).
  std::string control_endpoint;
  std::string log_level = "info";
};

class Node {
 public:
  /// Binds the outputs and connects the inputs of `cfg` (graph_file::node_config makes it from a
  /// graph file). Throws std::invalid_argument when `cfg` names a port `iface` does not declare or
  /// lacks the implicit _stats/_diag outputs, std::runtime_error when an endpoint cannot be bound.
  Node(const NodeConfig& cfg, const NodeInterface& iface, const NodeOptions& opts = {});
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  const std::string& id() const;
  const Params& params() const;
  template <class T>
  T param(const std::string& name) const {
    return params().get<T>(name);
  }
  spdlog::logger& log();

  /// Handle of a declared output. Throws std::logic_error for an undeclared name or wrong T.
  template <msgs::Message T>
  Output<T> output(const std::string& name) {
    return Output<T>(find_output(name, msgs::type_name<T>()));
  }
  /// Untyped handle of a declared output (its type is the declared one). Throws
  /// std::logic_error for an undeclared name.
  RawOutput raw_output(const std::string& name);

  /// Registers the callback of a declared input. Messages are verified as T before the call.
  /// Throws std::logic_error for an undeclared input or wrong T.
  template <msgs::Message T>
  void on_message(const std::string& input, std::function<void(const Message<T>&)> cb) {
    set_input_handler(input, msgs::type_name<T>(), &msgs::verify<T>, [cb = std::move(cb)](const MessageInfo& info) {
      cb(Message<T>{*flatbuffers::GetRoot<T>(info.payload), info});
    });
  }
  /// True when the graph wires this input.
  bool input_connected(const std::string& input) const;

  void on_start(std::function<void()> cb);
  void on_stop(std::function<void()> cb);
  /// Called when every wired input has ended; default: stop(0).
  void on_inputs_closed(std::function<void()> cb);
  void on_upstream_restart(std::function<void(const std::string& input, const std::string& publisher)> cb);
  void on_input_timeout(std::function<void(const std::string& input, double silent_s)> cb);

  /// Periodic timer on the monotonic clock (absolute deadlines, no drift). Returns its id.
  int every(double period_s, std::function<void()> cb);
  /// One-shot timer.
  int after(double delay_s, std::function<void()> cb);
  void cancel(int timer_id);
  /// Calls cb(revents) when fd is ready for `events` (POLLIN/POLLOUT).
  void watch_fd(int fd, short events, std::function<void(short)> cb);
  void unwatch_fd(int fd);

  /// Logs and publishes a Diagnostic on the node's _diag output.
  void diagnostic(msgs::Severity severity, const std::string& code, const std::string& text,
                  const std::string& subject = {});

  /// Ends the event loop after the current callback (from the loop thread).
  void stop(int exit_code = 0);
  /// Thread-safe stop request (tests, signal handlers).
  void request_stop(int exit_code = 0);
  bool started() const;
  bool stopping() const;
  /// CLOCK_MONOTONIC ns at which the whole graph started (the launcher's readiness barrier;
  /// the same value in every node of one launch, restarted nodes included). Simulators use it as
  /// the common epoch of scripted motion. 0 before start; a standalone node uses its own start.
  std::int64_t graph_start_ns() const;

  /// Runs the event loop until stopped; returns the exit code. On return the node's inputs have
  /// left their topics (TopicSubscriber::detach), as a process's exit would close them.
  int run();

  struct Impl;  // opaque: sockets, timers, state

 private:
  detail::OutputPort* find_output(const std::string& name, std::string_view type);
  void set_input_handler(const std::string& input, std::string_view type,
                         bool (*verify)(const std::uint8_t*, std::size_t),
                         std::function<void(const MessageInfo&)> handler);
  std::unique_ptr<Impl> impl_;
};

}  // namespace fires::runtime
