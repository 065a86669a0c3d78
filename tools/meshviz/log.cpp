#include "log.hpp"

#include <sstream>

namespace fires::meshviz {

void Log::add(Level level, const std::string& text) {
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::lock_guard lock(mutex_);
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) lines_.push_back({t, level, line});
  constexpr std::size_t kKeep = 5000;
  if (lines_.size() > kKeep) lines_.erase(lines_.begin(), lines_.begin() + static_cast<long>(lines_.size() - kKeep));
}

std::vector<Log::Line> Log::lines() const {
  std::lock_guard lock(mutex_);
  return lines_;
}

std::size_t Log::size() const {
  std::lock_guard lock(mutex_);
  return lines_.size();
}

std::string Log::text() const {
  std::lock_guard lock(mutex_);
  std::string s;
  for (const auto& l : lines_) s += l.text + "\n";
  return s;
}

void Log::clear() {
  std::lock_guard lock(mutex_);
  lines_.clear();
}

}  // namespace fires::meshviz
