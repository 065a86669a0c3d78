// Paths, temporary directories and files for tests (see fires/test/support.hpp).
#include "fires/test/support.hpp"

#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace fs = std::filesystem;

namespace fires::test {

// CTest sets these; the compiled-in defaults let a test binary run by hand too.
std::string bin(const std::string& name) {
  const char* d = std::getenv("FIRES_BIN_DIR");
  if (!d) {
    ::setenv("FIRES_BIN_DIR", FIRES_DEFAULT_BIN_DIR, 1);  // children resolve node executables here
    d = FIRES_DEFAULT_BIN_DIR;
  }
  return std::string(d) + "/" + name;
}

std::string source(const std::string& rel) {
  const char* d = std::getenv("FIRES_SOURCE_DIR");
  return std::string(d ? d : FIRES_DEFAULT_SOURCE_DIR) + "/" + rel;
}

std::string shared_dir() {
  const char* d = std::getenv("FIRES_SHARED_DIR");
  if (!d) d = FIRES_DEFAULT_SHARED_DIR;
  if (!d || !*d || !fs::exists(std::string(d) + "/meshes")) return {};
  return d;
}

TempDir::TempDir() {
  std::string tmpl = (fs::temp_directory_path() / "fires-test-XXXXXX").string();
  if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
  path_ = tmpl;
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

std::string unique_namespace(const std::string& stem) {
  static TempDir run_dir;  // lives for the whole test process
  static std::atomic<int> counter{0};
  ::setenv("FIRES_RUN_DIR", run_dir.path().c_str(), 1);
  return stem + std::to_string(::getpid()) + "_" + std::to_string(counter++);
}

std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
  if (!f) throw std::runtime_error("cannot write " + path);
}

std::size_t count_entries(const std::string& dir) {
  std::size_t n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) (void)entry, ++n;
  return n;
}

nlohmann::json last_json_line(const std::string& output) {
  std::size_t end = output.size();
  while (end > 0) {
    const std::size_t newline = output.rfind('\n', end - 1);
    const std::size_t begin = newline == std::string::npos ? 0 : newline + 1;
    if (begin < end && output[begin] == '{') return nlohmann::json::parse(output.substr(begin, end - begin));
    if (newline == std::string::npos) break;
    end = newline;
  }
  throw std::runtime_error("no JSON line in the output:\n" + output);
}

}  // namespace fires::test
