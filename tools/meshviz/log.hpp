// meshviz's Log tab: timestamped lines, written from any thread.
#pragma once

#include <chrono>
#include <mutex>
#include <string>
#include <vector>

namespace fires::meshviz {

class Log {
 public:
  enum class Level { Info, Warning, Error };
  struct Line {
    double seconds;  ///< since the log was made
    Level level;
    std::string text;
  };
  /// Adds one line per line of `text`.
  void add(Level level, const std::string& text);
  void info(const std::string& text) { add(Level::Info, text); }
  void warning(const std::string& text) { add(Level::Warning, text); }
  void error(const std::string& text) { add(Level::Error, text); }
  std::vector<Line> lines() const;
  std::size_t size() const;
  /// Everything as one string (tests).
  std::string text() const;
  void clear();

 private:
  mutable std::mutex mutex_;
  std::vector<Line> lines_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace fires::meshviz
