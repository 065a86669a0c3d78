// Navigation by the pen (§3.2): a scripted pose gives the expected view matrix (pen_navigation.hpp).
#include <doctest/doctest.h>

#include <cmath>

#include "fires/render/camera.hpp"
#include "fires/render/pen_navigation.hpp"

using namespace fires::render;
using Eigen::Matrix4d;
using Eigen::Vector3d;

namespace {
// The documented rule, written out independently of the library: rows r, u, −f and −R·eye.
Matrix4d expected_view(const Vector3d& eye, const Vector3d& f, const Vector3d& u) {
  const Vector3d r = f.cross(u);
  Matrix4d m = Matrix4d::Identity();
  m.block<1, 3>(0, 0) = r.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -r.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}
}  // namespace

TEST_CASE("a scripted pen pose gives the expected view matrix: eye at the tip, looking along -direction") {
  PenNavigator nav;  // world up −Y (the tracking world), no back-off
  const Vector3d tip(0.1, -0.05, 0.55);
  const Vector3d direction = Vector3d(0.2, -0.6, -0.3);  // tip → LEDs: the pen held tip-forward, tilted
  const Matrix4d view = nav.update(tip, direction, 1'000'000'000);
  const Vector3d f = -direction.normalized();
  const Vector3d U(0, -1, 0);
  const Vector3d u = (U - U.dot(f) * f).normalized();
  CHECK((view - expected_view(tip, f, u)).cwiseAbs().maxCoeff() < 1e-12);
  // Consequences a user sees: the tip is at the image centre, and "up" on screen is world −Y.
  const Eigen::Vector4d tip_eye = view * Eigen::Vector4d(0.1, -0.05, 0.55, 1);
  CHECK(tip_eye.head<3>().norm() < 1e-12);
  const Eigen::Vector4d ahead = view * (tip + 0.2 * f).homogeneous();
  CHECK(ahead.z() == doctest::Approx(-0.2));
  CHECK(std::abs(ahead.x()) < 1e-12);
  CHECK(nav.up().dot(U) > 0);
}

TEST_CASE("the up-vector rule: world up while not parallel, else the previous up, else the least aligned axis") {
  const Vector3d U(0, -1, 0);
  // Pen pointing straight down the world's up axis.
  const Vector3d f(0, -1, 0);
  const Vector3d first = navigation_up(f, U, std::nullopt);
  CHECK(std::abs(first.dot(f)) < 1e-12);
  CHECK(std::abs(first.norm() - 1) < 1e-12);
  CHECK((first - Vector3d(1, 0, 0)).norm() < 1e-12);  // x is the first least-aligned axis
  const Vector3d previous = Vector3d(0.1, 0, 1).normalized();
  const Vector3d kept = navigation_up(f, U, previous);
  CHECK((kept - Vector3d(0.1, 0, 1).normalized()).norm() < 1e-12);
  // |U·f| = 0.96 > 0.95: not U.
  const Vector3d steep = Vector3d(0.28, -0.96, 0).normalized();
  const Vector3d up_steep = navigation_up(steep, U, Vector3d(0, 0, 1));
  CHECK(std::abs(up_steep.z() - 1) < 1e-12);
  // |U·f| = 0.6: U made orthogonal.
  const Vector3d mild = Vector3d(0.8, -0.6, 0);
  const Vector3d up_mild = navigation_up(mild, U, Vector3d(0, 0, 1));
  CHECK((up_mild - (U - U.dot(mild) * mild).normalized()).norm() < 1e-12);
}

TEST_CASE("smoothing: a step of the tip is followed with gain 1 - exp(-dt/tau); behind backs the eye up") {
  PenNavigationOptions o;
  o.time_constant = 0.1;
  o.behind = 0.05;
  PenNavigator nav(o);
  const Vector3d d(0, 0, -1);  // tip points along +z
  nav.update({0, 0, 0}, d, 0);
  CHECK((nav.eye() - Vector3d(0, 0, -0.05)).norm() < 1e-12);
  nav.update({1, 0, 0}, d, 100'000'000);  // dt = tau
  const double gain = 1 - std::exp(-1.0);
  CHECK((nav.eye() - Vector3d(gain, 0, -0.05)).norm() < 1e-12);
  // A zero direction keeps the view.
  const Matrix4d before = nav.view();
  nav.update({5, 5, 5}, Vector3d::Zero(), 200'000'000);
  CHECK((nav.view() - before).norm() == 0);
  // Without smoothing the pose is taken as it is.
  PenNavigationOptions raw;
  raw.time_constant = 0;
  PenNavigator r(raw);
  r.update({0, 0, 0}, d, 0);
  r.update({1, 2, 3}, Vector3d(1, 0, 0), 1);
  CHECK((r.eye() - Vector3d(1, 2, 3)).norm() < 1e-15);
  CHECK((r.forward() - Vector3d(-1, 0, 0)).norm() < 1e-15);
}
