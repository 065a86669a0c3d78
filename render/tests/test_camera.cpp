// The orbit camera: presets, fit, gestures, projection and rays (camera.hpp).
#include <doctest/doctest.h>

#include <cmath>

#include "fires/render/camera.hpp"

using namespace fires::render;
using Eigen::Vector3d;

namespace {
const Sphere kScene{{1, 2, 3}, 2};

Vector3d pixel(const ViewParams& v, const Vector3d& p) { return v.project(p); }
}  // namespace

TEST_CASE("front view: the target is at the centre, +Y up, +X right, the eye on +Z") {
  Camera c;
  CHECK(c.yaw == 0.5);  // the initial three-quarter view
  CHECK(c.pitch == 0.35);
  c.yaw = c.pitch = 0;
  c.fit(kScene, 640.0 / 480.0);
  const ViewParams v = c.view(640, 480);
  CHECK((v.eye - (kScene.center + c.distance * Vector3d::UnitZ())).norm() < 1e-12);
  const Vector3d centre = pixel(v, kScene.center);
  CHECK(centre.x() == doctest::Approx(320));
  CHECK(centre.y() == doctest::Approx(240));
  CHECK(centre.z() == doctest::Approx(c.distance));
  CHECK(pixel(v, kScene.center + 0.1 * Vector3d::UnitY()).y() < 240);
  CHECK(pixel(v, kScene.center + 0.1 * Vector3d::UnitX()).x() > 320);
}

TEST_CASE("fit: the sphere fills the smaller field of view") {
  Camera c;
  c.fit(kScene, 2.0);  // wide: the vertical field of view is the smaller
  CHECK(c.distance == doctest::Approx(2 / std::sin(0.5 * c.fov_y)));
  c.fit(kScene, 0.5);  // tall: the horizontal one
  const double fov_x = 2 * std::atan(0.5 * std::tan(0.5 * c.fov_y));
  CHECK(c.distance == doctest::Approx(2 / std::sin(0.5 * fov_x)));
  // Tangent rays of the sphere reach the image border: a point on the sphere's rim
  // perpendicular to the view is inside the frame.
  const ViewParams v = c.view(200, 400);
  const Vector3d rim = pixel(v, kScene.center + 2 * Vector3d::UnitX());
  CHECK(rim.x() < 200);
  CHECK(rim.x() > 180);
}

TEST_CASE("presets: top looks down -U with -B up on screen; side looks from +X with -B to the right") {
  Camera c;
  c.set_preset(ViewPreset::Top, kScene);
  ViewParams v = c.view(400, 400);
  CHECK((v.eye - (kScene.center + c.distance * Vector3d::UnitY())).norm() < 1e-9);
  CHECK(pixel(v, kScene.center + 0.1 * Vector3d::UnitZ()).y() > 200);  // +B toward the bottom
  CHECK(pixel(v, kScene.center + 0.1 * Vector3d::UnitX()).x() > 200);
  c.set_preset(ViewPreset::Side, kScene);
  v = c.view(400, 400);
  CHECK((v.eye - (kScene.center + c.distance * Vector3d::UnitX())).norm() < 1e-9);
  CHECK(pixel(v, kScene.center - 0.1 * Vector3d::UnitZ()).x() > 200);
  CHECK(pixel(v, kScene.center + 0.1 * Vector3d::UnitY()).y() < 200);
  // The tracking world: U = −Y, B = −Z; front view looks along +Z with +X right, −Y up.
  Camera world(-Vector3d::UnitY(), -Vector3d::UnitZ());
  world.yaw = world.pitch = 0;
  world.fit(kScene);
  v = world.view(400, 400);
  CHECK(pixel(v, kScene.center + 0.1 * Vector3d::UnitX()).x() > 200);
  CHECK(pixel(v, kScene.center - 0.1 * Vector3d::UnitY()).y() < 200);
  CHECK(v.eye.z() < kScene.center.z());
}

TEST_CASE("gestures: drags rotate, zoom and pan; the pan follows the mouse exactly; rotating turns") {
  Camera c;
  c.yaw = 0;
  c.fit(kScene);
  c.set_preset(ViewPreset::Top, kScene);
  c.rotate_drag(10, -5);
  CHECK(c.preset() == ViewPreset::Free);
  CHECK(c.yaw == doctest::Approx(-10 * c.rotate_speed));
  CHECK(c.pitch <= 0.5 * M_PI);
  c.rotate_drag(0, 1e6);
  CHECK(c.pitch == doctest::Approx(0.5 * M_PI));  // clamped
  const double d = c.distance;
  c.zoom_drag(20);
  CHECK(c.distance == doctest::Approx(d * std::exp(20 * c.zoom_speed)));
  c.wheel(2);
  CHECK(c.distance == doctest::Approx(d * std::exp(20 * c.zoom_speed - 2 * c.wheel_speed)));
  Camera p;
  p.yaw = 0.3;
  p.pitch = 0.2;
  p.fit(kScene);
  const Vector3d before = p.target;
  const ViewParams v0 = p.view(300, 300);
  p.pan_drag(10, -4, 300);
  const Vector3d moved = p.view(300, 300).project(before);
  const Vector3d was = v0.project(before);
  CHECK(moved.x() - was.x() == doctest::Approx(10).epsilon(1e-9));
  CHECK(moved.y() - was.y() == doctest::Approx(-4).epsilon(1e-9));
  Camera r;
  r.yaw = 0;
  r.set_preset(ViewPreset::Rotating, kScene);
  r.advance(2);
  CHECK(r.yaw == doctest::Approx(2 * r.rotation_speed));
  r.set_preset(ViewPreset::Free, kScene);
  r.advance(2);
  CHECK(r.yaw == doctest::Approx(2 * r.rotation_speed));
  CHECK(parse_view_preset("side") == ViewPreset::Side);
  CHECK_FALSE(parse_view_preset("front"));
}

TEST_CASE("the ray through a projected point passes through it; an override replaces the orbit") {
  Camera c;
  c.yaw = -0.7;
  c.pitch = 0.4;
  c.fit(kScene, 1.5);
  const ViewParams v = c.view(600, 400);
  for (const Vector3d& p : {Vector3d(1.5, 2.2, 2.1), Vector3d(0, 0, 3), Vector3d(2.5, 3, 4)}) {
    const Vector3d px = v.project(p);
    const Ray ray = v.ray(px.x(), px.y());
    const Vector3d closest = ray.origin + (p - ray.origin).dot(ray.direction) * ray.direction;
    CHECK((closest - p).norm() < 1e-9);
    CHECK((ray.origin - v.eye).norm() < 1e-12);
  }
  const Eigen::Matrix4d m = look_along({0, 0, 5}, {0, 0, -1}, {0, 1, 0});
  c.set_view_override(m);
  const ViewParams o = c.view(100, 100);
  CHECK((o.view - m).norm() < 1e-15);
  CHECK((o.eye - Vector3d(0, 0, 5)).norm() < 1e-12);
}
