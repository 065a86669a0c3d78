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
  CaptureOpenMeshMessages() : lock_(openmesh_stream_mutex) {
    // omlog/omout default to std::clog/std::cout, omerr to std::cerr; detach whichever is
    // connected and remember it so the destructor restores exactly that.
    err_cerr_ = omerr().disconnect(std::cerr);
    log_clog_ = omlog().disconnect(std::clog);
    log_cerr_ = omlog().disconnect(std::cerr);
    log_cout_ = omlog().disconnect(std::cout);
    omerr().connect(text_);
    omlog().connect(text_);
  }
  ~CaptureOpenMeshMessages() {
    omerr().flush();
    omlog().flush();
    omerr().disconnect(text_);
    omlog().disconnect(text_);
    if (err_cerr_) omerr().connect(std::cerr);
    if (log_clog_) omlog().connect(std::clog);
    if (log_cerr_) omlog().connect(std::cerr);
    if (log_cout_) omlog().connect(std::cout);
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
  bool err_cerr_ = false, log_clog_ = false, log_cerr_ = false, log_cout_ = false;
};

}  // namespace fires::geometry::detail
