// Internal: collecting OpenMesh's omerr/omlog messages while one of our calls runs.
#pragma once

#include <OpenMesh/Core/System/omstream.hh>

#include <iostream>
#include <mutex>
#include <sstream>
#include <string>

namespace fires::geometry::detail {

// OpenMesh reports reader problems on the global omerr/omlog streams. While one of our reads
// runs we collect them (to name the cause in our error sentence) instead of letting them spam
// stderr. The streams are process-global, hence the mutex.
inline std::mutex openmesh_stream_mutex;

class CaptureOpenMeshMessages {
 public:
  // The stream buffers are swapped (std::ostream::rdbuf) rather than the multiplexer targets
  // reconnected: OpenMesh's mostream::disconnect erases a target without deleting it, so
  // connect/disconnect per call leaked (found by LeakSanitizer).
  CaptureOpenMeshMessages() : lock_(openmesh_stream_mutex) {
    omerr().flush();
    omlog().flush();
    old_err_ = omerr().rdbuf(text_.rdbuf());
    old_log_ = omlog().rdbuf(text_.rdbuf());
  }
  ~CaptureOpenMeshMessages() {
    omerr().flush();
    omlog().flush();
    omerr().rdbuf(old_err_);
    omlog().rdbuf(old_log_);
  }
  CaptureOpenMeshMessages(const CaptureOpenMeshMessages&) = delete;
  CaptureOpenMeshMessages& operator=(const CaptureOpenMeshMessages&) = delete;

  // The first reader message, trimmed to one line, for an error sentence.
  std::string first_message() {
    omerr().flush();
    omlog().flush();
    std::istringstream in(text_.str());
    std::string line;
    while (std::getline(in, line)) {
      auto b = line.find_first_not_of(" \t\r");
      if (b == std::string::npos) continue;
      line = line.substr(b);
      while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\n')) line.pop_back();
      return line;
    }
    return {};
  }

 private:
  std::lock_guard<std::mutex> lock_;
  std::ostringstream text_;
  std::streambuf* old_err_ = nullptr;
  std::streambuf* old_log_ = nullptr;
};

}  // namespace fires::geometry::detail
