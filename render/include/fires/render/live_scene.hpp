// fires/render/live_scene.hpp — feeding a Scene from other threads without ever blocking them.
//
// A producer (a node's receive thread) posts state — meshes, polylines, points, pen glyphs,
// frames — and events; the render thread applies whatever is pending once per frame.
//  - State is keep-last per item name: posting replaces what the renderer has not taken yet,
//    and the replaced value is counted (`replaced`), never queued. A slow renderer therefore
//    shows the newest state and costs the producer one mutex-protected pointer swap.
//  - Events (finished curves appended to a polyline set) go through a bounded queue: none is
//    lost while there is room; when it is full the new event is refused and counted (`dropped`).
// Posting never waits for the render thread (the lock is held only for the swap), and data is
// handed over as shared_ptr<const T>, so nothing large is copied under the lock.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "fires/render/scene.hpp"

namespace fires::render {

/// One keep-last slot.
template <class T>
class KeepLast {
 public:
  void post(T value) {
    std::lock_guard lock(mutex_);
    if (value_) ++replaced_;
    value_ = std::move(value);
    ++posted_;
  }
  std::optional<T> take() {
    std::lock_guard lock(mutex_);
    std::optional<T> out = std::move(value_);
    value_.reset();
    return out;
  }
  std::uint64_t posted() const {
    std::lock_guard lock(mutex_);
    return posted_;
  }
  std::uint64_t replaced() const {
    std::lock_guard lock(mutex_);
    return replaced_;
  }

 private:
  mutable std::mutex mutex_;
  std::optional<T> value_;
  std::uint64_t posted_ = 0, replaced_ = 0;
};

/// A bounded FIFO that refuses (and counts) what does not fit.
template <class T>
class BoundedQueue {
 public:
  explicit BoundedQueue(std::size_t capacity) : capacity_(capacity) {}
  bool push(T value) {
    std::lock_guard lock(mutex_);
    if (items_.size() >= capacity_) {
      ++dropped_;
      return false;
    }
    items_.push_back(std::move(value));
    ++pushed_;
    return true;
  }
  std::vector<T> drain() {
    std::lock_guard lock(mutex_);
    std::vector<T> out(std::make_move_iterator(items_.begin()), std::make_move_iterator(items_.end()));
    items_.clear();
    return out;
  }
  std::size_t capacity() const { return capacity_; }
  std::uint64_t pushed() const {
    std::lock_guard lock(mutex_);
    return pushed_;
  }
  std::uint64_t dropped() const {
    std::lock_guard lock(mutex_);
    return dropped_;
  }

 private:
  mutable std::mutex mutex_;
  std::size_t capacity_;
  std::deque<T> items_;
  std::uint64_t pushed_ = 0, dropped_ = 0;
};

class LiveScene {
 public:
  explicit LiveScene(std::size_t event_capacity = 1024) : events_(event_capacity) {}

  // State (keep-last per name). A null pointer removes the item.
  void post_mesh(const std::string& name, std::shared_ptr<const MeshData> mesh);
  void post_polylines(const std::string& name, std::shared_ptr<const PolylineSet> lines);
  void post_points(const std::string& name, std::shared_ptr<const PointSet> points);
  void post_pen(const std::string& name, std::shared_ptr<const PenGlyph> pen);
  void post_frame(const std::string& name, std::shared_ptr<const FrameImage> frame);
  // Event: append one polyline to the set `name` (bounded queue). False when it was dropped.
  bool push_polyline(const std::string& name, Polyline line);

  /// Render thread: installs every pending state and event into `scene`; returns how many
  /// items changed.
  std::size_t apply(Scene& scene);

  struct Stats {
    std::uint64_t posted = 0;          ///< state posts
    std::uint64_t replaced = 0;        ///< state posts overwritten before the renderer took them
    std::uint64_t applied = 0;         ///< state posts the renderer installed
    std::uint64_t events = 0;          ///< events queued
    std::uint64_t events_dropped = 0;  ///< events refused because the queue was full
  };
  Stats stats() const;

 private:
  using State =
      std::variant<std::shared_ptr<const MeshData>, std::shared_ptr<const PolylineSet>, std::shared_ptr<const PointSet>,
                   std::shared_ptr<const PenGlyph>, std::shared_ptr<const FrameImage>>;
  void post(const std::string& name, State state, bool remove);

  mutable std::mutex mutex_;
  struct Pending {
    State state;
    bool remove = false;
  };
  std::map<std::string, Pending> pending_;
  std::uint64_t posted_ = 0, replaced_ = 0, applied_ = 0;
  BoundedQueue<std::pair<std::string, Polyline>> events_;
};

}  // namespace fires::render
