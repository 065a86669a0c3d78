// The launcher's control protocol, node side (see control_link.hpp).
#include "fires/runtime/control_link.hpp"

#include <cstring>

#include "fires/runtime/wire.hpp"

namespace fires::runtime {

ControlLink::ControlLink(const std::string& endpoint, const std::string& node_id)
    : socket_(context(), zmq::socket_type::dealer) {
  socket_.set(zmq::sockopt::routing_id, node_id);
  socket_.set(zmq::sockopt::linger, 200);
  socket_.set(zmq::sockopt::sndhwm, 100);
  socket_.connect(endpoint);
}

void ControlLink::send(const char* kind, const std::uint8_t* data, std::size_t size) {
  try {
    if (data) {
      socket_.send(zmq::buffer(kind, std::strlen(kind)), zmq::send_flags::sndmore | zmq::send_flags::dontwait);
      socket_.send(zmq::buffer(data, size), zmq::send_flags::dontwait);
    } else {
      socket_.send(zmq::buffer(kind, std::strlen(kind)), zmq::send_flags::dontwait);
    }
  } catch (const zmq::error_t&) {
    // The launcher is gone or slow; heartbeats are best effort.
  }
}

std::vector<ControlLink::Command> ControlLink::receive() {
  std::vector<Command> out;
  for (;;) {
    zmq::message_t m;
    if (!socket_.recv(m, zmq::recv_flags::dontwait)) break;
    Command c{m.to_string(), {}};
    while (m.more()) {
      if (!socket_.recv(m, zmq::recv_flags::dontwait)) break;
      c.arg = m.to_string();
    }
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace fires::runtime
