// fires/test/support.hpp — what every test may need: the build's binaries, the source tree and
// the shared data (../shared), fresh temporary directories, files, and a run directory of its own.
// Tests that start processes add fires/test/process.hpp.
#pragma once

#include <string>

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

}  // namespace fires::test
