// fires/runtime/endpoints.hpp — where the runtime's sockets live: the run directory and the
// names of ipc and tcp endpoints. graph_file::output_endpoint decides which one an output gets.
#pragma once

#include <string>

namespace fires::runtime {

/// Root of runtime files: $FIRES_RUN_DIR, else $XDG_RUNTIME_DIR/fires, else /tmp/fires-UID.
std::string run_dir();
/// Directory of one running namespace (a graph instance).
std::string namespace_dir(const std::string& ns);

/// A socket address as bound by its owner and as connected to by its peers.
struct Endpoint {
  std::string bind;
  std::string connect;
};

/// "ipc://NAMESPACE_DIR/NODE.OUTPUT".
Endpoint ipc_output_endpoint(const std::string& ns, const std::string& node, const std::string& output);
/// "tcp://BIND:PORT" bound, "tcp://ADDRESS:PORT" connected.
Endpoint tcp_endpoint(const std::string& bind_address, const std::string& address, int port);
/// The launcher's control endpoint of one host ("" = the default host) in namespace `ns`.
std::string control_endpoint(const std::string& ns, const std::string& host);

/// Creates the directory an ipc:// endpoint lives in (nothing for other transports). Returns
/// false when it cannot be created.
bool make_endpoint_dir(const std::string& endpoint);

}  // namespace fires::runtime
