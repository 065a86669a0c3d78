// Feeding a scene from another thread (live_scene.hpp): keep-last state, bounded events, counts.
#include <doctest/doctest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "fires/render/live_scene.hpp"

using namespace fires::render;

TEST_CASE("keep-last: a slow renderer sees the newest state and every replaced post is counted") {
  LiveScene live;
  Scene scene;
  std::atomic<bool> done{false};
  constexpr int kPosts = 5000;
  std::thread producer([&] {
    for (int i = 0; i < kPosts; ++i) {
      auto p = std::make_shared<PointSet>();
      p->positions.push_back({static_cast<float>(i), 0, 0});
      live.post_points("pose", p);
    }
    done = true;
  });
  std::size_t frames = 0;
  while (!done) {  // a renderer at ~500 fps
    live.apply(scene);
    ++frames;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  producer.join();
  live.apply(scene);
  const auto s = live.stats();
  CHECK(s.posted == kPosts);
  CHECK(s.posted == s.applied + s.replaced);
  REQUIRE(scene.points().count("pose"));
  CHECK(scene.points().at("pose").data->positions[0].x() == kPosts - 1);
  MESSAGE(frames << " frames applied " << s.applied << " of " << s.posted << " posts");
}

TEST_CASE("events: none lost while there is room, the overflow refused and counted, order kept") {
  LiveScene live(8);
  Scene scene;
  for (int i = 0; i < 10; ++i) {
    Polyline l;
    l.id = static_cast<std::uint64_t>(i);
    l.points = {{0, 0, 0}, {1, 0, 0}};
    CHECK(live.push_polyline("curves", l) == (i < 8));
  }
  live.apply(scene);
  auto s = live.stats();
  CHECK(s.events == 8);
  CHECK(s.events_dropped == 2);
  REQUIRE(scene.polylines().count("curves"));
  const auto& lines = scene.polylines().at("curves").data->lines;
  REQUIRE(lines.size() == 8);
  for (std::size_t i = 0; i < lines.size(); ++i) CHECK(lines[i].id == i);
  // Room again after the renderer drained the queue; appended after the first eight.
  Polyline l;
  l.id = 99;
  CHECK(live.push_polyline("curves", l));
  live.apply(scene);
  CHECK(scene.polylines().at("curves").data->lines.back().id == 99);
}

TEST_CASE("posting a null state removes the item; revisions advance only on change") {
  LiveScene live;
  Scene scene;
  live.post_mesh("surface", std::make_shared<MeshData>());
  CHECK(live.apply(scene) == 1);
  REQUIRE(scene.meshes().count("surface"));
  const auto r = scene.revision();
  CHECK(live.apply(scene) == 0);
  CHECK(scene.revision() == r);
  live.post_mesh("surface", nullptr);
  live.apply(scene);
  CHECK_FALSE(scene.meshes().count("surface"));
}
