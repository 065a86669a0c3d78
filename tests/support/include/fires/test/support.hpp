// fires/test/support.hpp — what every test may need: the build's binaries, the source tree and
// the shared data (../shared), fresh temporary directories, files, and a run directory of its own.
// Tests that start processes add fires/test/process.hpp.
#pragma once

#include <cstddef>
#include <string>

#include <nlohmann/json.hpp>

namespace fires::test {

/// build/bin/NAME (from FIRES_BIN_DIR, set by CTest).
std::string bin(const std::string& name);
/// Path inside the source tree.
std::string source(const std::string& rel);
/// ../shared directory with the real meshes, or "" when absent.
std::string shared_dir();

/// A fresh directory removed at scope exit.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string operator/(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

/// Gives this test process its own FIRES_RUN_DIR (so parallel tests never share endpoints)
/// and returns a namespace name unique within it.
std::string unique_namespace(const std::string& stem = "t");

std::string read_file(const std::string& path);
void write_file(const std::string& path, const std::string& text);
/// Number of entries in a directory (to prove a failed tool left no output or temporary file).
std::size_t count_entries(const std::string& dir);

/// The JSON summary a tool prints with --json: the last line of `output` that starts with '{'
/// (stderr may be merged into `output`, so the last line overall can be a log line).
/// Throws std::runtime_error when there is none, nlohmann::json::parse_error when it is malformed.
nlohmann::json last_json_line(const std::string& output);

}  // namespace fires::test
