// Names of the runtime's endpoints (see endpoints.hpp).
#include "fires/runtime/endpoints.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>

namespace fires::runtime {

std::string run_dir() {
  if (const char* d = std::getenv("FIRES_RUN_DIR"); d && *d) return d;
  if (const char* d = std::getenv("XDG_RUNTIME_DIR"); d && *d) return std::string(d) + "/fires";
  return "/tmp/fires-" + std::to_string(::getuid());
}

std::string namespace_dir(const std::string& ns) { return run_dir() + "/" + ns; }

Endpoint ipc_output_endpoint(const std::string& ns, const std::string& node, const std::string& output) {
  const std::string ep = "ipc://" + namespace_dir(ns) + "/" + node + "." + output;
  return {ep, ep};
}

Endpoint tcp_endpoint(const std::string& bind_address, const std::string& address, int port) {
  return {"tcp://" + bind_address + ":" + std::to_string(port), "tcp://" + address + ":" + std::to_string(port)};
}

std::string control_endpoint(const std::string& ns, const std::string& host) {
  return "ipc://" + namespace_dir(ns) + "/control." + (host.empty() ? "default" : host);
}

bool make_endpoint_dir(const std::string& endpoint) {
  if (!endpoint.starts_with("ipc://")) return true;
  const auto dir = std::filesystem::path(endpoint.substr(6)).parent_path();
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  return !ec;
}

}  // namespace fires::runtime
