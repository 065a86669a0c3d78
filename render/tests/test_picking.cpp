// Picking by ray cast (picking.hpp): the vertex under a pixel, and the curve near a pixel.
#include <doctest/doctest.h>

#include <cmath>

#include "fires/geometry/primitives.hpp"
#include "fires/render/mesh_fields.hpp"
#include "fires/render/picking.hpp"

using namespace fires::render;
using Eigen::Vector3d;

TEST_CASE("the ray through the projected pixel of a visible vertex picks that vertex") {
  const MeshData sphere = mesh_data(fires::geometry::make_icosphere(3));
  const MeshRayCaster caster(sphere);
  CHECK(caster.triangle_count() == 1280);
  Camera c;
  c.yaw = 0.4;
  c.pitch = 0.3;
  c.fit(sphere.bounding_sphere(), 1.5);
  const ViewParams v = c.view(900, 600);
  int tested = 0;
  for (std::uint32_t i = 0; i < sphere.positions.size(); ++i) {
    const Vector3d p = sphere.positions[i].cast<double>();
    if (p.normalized().dot((v.eye - p).normalized()) < 0.3) continue;  // clearly facing the eye
    const Vector3d px = v.project(p);
    const auto hit = caster.intersect(v.ray(px.x(), px.y()));
    REQUIRE(hit);
    CHECK(hit->vertex == i);
    CHECK((hit->point - p).norm() < 1e-6);
    ++tested;
  }
  CHECK(tested > 100);                         // of 642 vertices, those facing the eye clearly
  CHECK_FALSE(caster.intersect(v.ray(2, 2)));  // a corner of the image: background
}

TEST_CASE("picking a quad mesh reports the polygon and one of its corners") {
  MeshData m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0}, {2, 1, 0}};
  m.add_face({0, 1, 2, 3});
  m.add_face({1, 4, 5, 2});
  const MeshRayCaster caster(m);
  const auto hit = caster.intersect({{1.8, 0.9, 1}, {0, 0, -1}});
  REQUIRE(hit);
  CHECK(hit->polygon == 1);
  CHECK(hit->vertex == 5);
  CHECK(hit->distance == doctest::Approx(1));
  CHECK_FALSE(caster.intersect({{1.8, 0.9, 1}, {0, 0, 1}}));        // pointing away
  CHECK_FALSE(caster.intersect({{1.8, 0.9, 1}, {0, 0, -1}}, 0.5));  // beyond max distance
}

TEST_CASE("curve picking: the curve passing nearest to the pixel, within the tolerance") {
  Scene scene;
  auto set = std::make_shared<PolylineSet>();
  set->lines.push_back({11, {{-1, 0, 0}, {1, 0, 0}}, {}, false});
  set->lines.push_back({12, {{-1, 0.5f, 0}, {1, 0.5f, 0}}, {}, false});
  scene.set_polylines("network", set);
  Camera c;
  c.yaw = c.pitch = 0;  // the front view: the curves run along the image's x axis
  c.fit(scene.bounding_sphere());
  const ViewParams v = c.view(400, 400);
  const Vector3d on_first = v.project({0.2, 0.05, 0});
  auto pick = pick_curve(scene, v, on_first.x(), on_first.y(), 20);
  REQUIRE(pick);
  CHECK(pick->id == 11);
  CHECK(pick->set == "network");
  CHECK(pick->point.x() == doctest::Approx(0.2).epsilon(0.01));
  const Vector3d far = v.project({0.2, 0.25, 0});
  CHECK_FALSE(pick_curve(scene, v, far.x(), far.y(), 3));
}
