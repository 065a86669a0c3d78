#include "fires/render/live_scene.hpp"

namespace fires::render {

void LiveScene::post(const std::string& name, State state, bool remove) {
  std::lock_guard lock(mutex_);
  auto [it, inserted] = pending_.try_emplace(name);
  if (!inserted) ++replaced_;
  it->second.state = std::move(state);
  it->second.remove = remove;
  ++posted_;
}

void LiveScene::post_mesh(const std::string& name, std::shared_ptr<const MeshData> mesh) {
  const bool remove = !mesh;
  post(name, std::move(mesh), remove);
}
void LiveScene::post_polylines(const std::string& name, std::shared_ptr<const PolylineSet> lines) {
  const bool remove = !lines;
  post(name, std::move(lines), remove);
}
void LiveScene::post_points(const std::string& name, std::shared_ptr<const PointSet> points) {
  const bool remove = !points;
  post(name, std::move(points), remove);
}
void LiveScene::post_pen(const std::string& name, std::shared_ptr<const PenGlyph> pen) {
  const bool remove = !pen;
  post(name, std::move(pen), remove);
}
void LiveScene::post_frame(const std::string& name, std::shared_ptr<const FrameImage> frame) {
  const bool remove = !frame;
  post(name, std::move(frame), remove);
}

bool LiveScene::push_polyline(const std::string& name, Polyline line) { return events_.push({name, std::move(line)}); }

std::size_t LiveScene::apply(Scene& scene) {
  std::map<std::string, Pending> taken;
  {
    std::lock_guard lock(mutex_);
    taken.swap(pending_);
    applied_ += taken.size();
  }
  std::size_t changed = 0;
  for (auto& [name, p] : taken) {
    ++changed;
    if (p.remove) {
      scene.remove(name);
      continue;
    }
    std::visit(
        [&](auto& data) {
          using T = std::decay_t<decltype(data)>;
          if constexpr (std::is_same_v<T, std::shared_ptr<const MeshData>>) scene.set_mesh(name, std::move(data));
          if constexpr (std::is_same_v<T, std::shared_ptr<const PolylineSet>>)
            scene.set_polylines(name, std::move(data));
          if constexpr (std::is_same_v<T, std::shared_ptr<const PointSet>>) scene.set_points(name, std::move(data));
          if constexpr (std::is_same_v<T, std::shared_ptr<const PenGlyph>>) scene.set_pen(name, std::move(data));
          if constexpr (std::is_same_v<T, std::shared_ptr<const FrameImage>>) scene.set_frame(name, std::move(data));
        },
        p.state);
  }
  std::map<std::string, std::vector<Polyline>> appended;  // one copy of each set per frame
  for (auto& [name, line] : events_.drain()) appended[name].push_back(std::move(line));
  for (auto& [name, lines] : appended) {
    changed += lines.size();
    scene.append_polylines(name, std::move(lines));
  }
  return changed;
}

LiveScene::Stats LiveScene::stats() const {
  Stats s;
  {
    std::lock_guard lock(mutex_);
    s.posted = posted_;
    s.replaced = replaced_;
    s.applied = applied_;
  }
  s.events = events_.pushed();
  s.events_dropped = events_.dropped();
  return s;
}

}  // namespace fires::render
