// fires/runtime/control_link.hpp — a process's side of the launcher's control protocol: "ready"
// once its connections are up, "hb" heartbeats carrying a Stats buffer, "bye" with the exit code;
// the launcher sends "start" (with the graph's start time) and "stop". Nodes use it through the
// runtime; `fires record`, which joins a launch as a node, uses it directly.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <zmq.hpp>

namespace fires::runtime {

class ControlLink {
 public:
  /// Connects to the launcher's control endpoint as `node_id`.
  ControlLink(const std::string& endpoint, const std::string& node_id);
  zmq::socket_t& socket() { return socket_; }
  /// Sends KIND or KIND + DATA without blocking; a gone or slow launcher drops it (heartbeats are
  /// best effort).
  void send(const char* kind, const std::uint8_t* data = nullptr, std::size_t size = 0);

  struct Command {
    std::string kind;
    /// The last extra frame ("" when none): start's graph start time, CLOCK_MONOTONIC ns.
    std::string arg;
  };
  /// Commands pending, without blocking.
  std::vector<Command> receive();

 private:
  zmq::socket_t socket_;
};

}  // namespace fires::runtime
