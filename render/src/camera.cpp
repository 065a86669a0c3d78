#include "fires/render/camera.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fires::render {

void Bounds::extend(const Eigen::Vector3d& p) {
  if (!p.allFinite()) return;
  if (empty()) {
    lo = hi = p;
    return;
  }
  lo = lo.cwiseMin(p);
  hi = hi.cwiseMax(p);
}

void Bounds::extend(const Bounds& b) {
  if (b.empty()) return;
  extend(b.lo);
  extend(b.hi);
}

double Bounds::radius() const {
  if (empty()) return 1;
  const double r = 0.5 * (hi - lo).norm();
  return r > 0 ? r : 1e-3 * std::max(1.0, lo.cwiseAbs().maxCoeff());  // a single point still has a scale
}

Eigen::Vector3d ViewParams::project(const Eigen::Vector3d& world) const {
  const Eigen::Vector4d eye_space = view * world.homogeneous();
  const Eigen::Vector4d clip = projection * eye_space;
  const double w = clip.w();
  const double x_ndc = clip.x() / w, y_ndc = clip.y() / w;
  return {(x_ndc + 1) * 0.5 * width, (1 - y_ndc) * 0.5 * height, -eye_space.z()};
}

Ray ViewParams::ray(double x, double y) const {
  const double x_ndc = 2 * x / width - 1, y_ndc = 1 - 2 * y / height;
  const Eigen::Matrix4d inverse = (projection * view).inverse();
  const Eigen::Vector4d a = inverse * Eigen::Vector4d(x_ndc, y_ndc, -1, 1);
  const Eigen::Vector4d b = inverse * Eigen::Vector4d(x_ndc, y_ndc, 1, 1);
  const Eigen::Vector3d p_near = a.head<3>() / a.w(), p_far = b.head<3>() / b.w();
  return {eye, (p_far - p_near).normalized()};  // a perspective ray passes through the eye
}

std::optional<ViewPreset> parse_view_preset(const std::string& name) {
  if (name == "free") return ViewPreset::Free;
  if (name == "rotating") return ViewPreset::Rotating;
  if (name == "top") return ViewPreset::Top;
  if (name == "side") return ViewPreset::Side;
  return std::nullopt;
}

const char* to_string(ViewPreset preset) {
  switch (preset) {
    case ViewPreset::Free: return "free";
    case ViewPreset::Rotating: return "rotating";
    case ViewPreset::Top: return "top";
    case ViewPreset::Side: return "side";
  }
  return "?";
}

Eigen::Matrix4d perspective(double fov_y, double aspect, double n, double f) {
  const double t = 1.0 / std::tan(0.5 * fov_y);
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = t / aspect;
  p(1, 1) = t;
  p(2, 2) = (f + n) / (n - f);
  p(2, 3) = 2 * f * n / (n - f);
  p(3, 2) = -1;
  return p;
}

Eigen::Matrix4d look_along(const Eigen::Vector3d& eye, const Eigen::Vector3d& forward, const Eigen::Vector3d& up) {
  const Eigen::Vector3d z = -forward;  // eye space looks along −z
  const Eigen::Vector3d x = up.cross(z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix4d v = Eigen::Matrix4d::Identity();
  v.block<1, 3>(0, 0) = x.transpose();
  v.block<1, 3>(1, 0) = y.transpose();
  v.block<1, 3>(2, 0) = z.transpose();
  v(0, 3) = -x.dot(eye);
  v(1, 3) = -y.dot(eye);
  v(2, 3) = -z.dot(eye);
  return v;
}

Camera::Camera(const Eigen::Vector3d& up, const Eigen::Vector3d& front) {
  if (!(up.norm() > 0)) throw std::invalid_argument("the camera's up axis must be non-zero");
  up_ = up.normalized();
  front_ = front - front.dot(up_) * up_;
  if (!(front_.norm() > 1e-9)) throw std::invalid_argument("the camera's front axis must not be parallel to up");
  front_.normalize();
  right0_ = up_.cross(front_);
}

Eigen::Vector3d Camera::eye_direction() const {
  const Eigen::AngleAxisd turn(yaw, up_);
  return std::cos(pitch) * (turn * front_) + std::sin(pitch) * up_;
}

Eigen::Vector3d Camera::right_direction() const { return Eigen::AngleAxisd(yaw, up_) * right0_; }

void Camera::fit(const Sphere& scene, double aspect) {
  target = scene.center;
  scene_radius = scene.radius > 0 ? scene.radius : 1;
  const double fov_x = 2 * std::atan(std::max(aspect, 1e-3) * std::tan(0.5 * fov_y));
  distance = scene_radius / std::sin(0.5 * std::min(fov_y, fov_x));
}

void Camera::set_preset(ViewPreset p, const Sphere& scene, double aspect) {
  preset_ = p;
  switch (p) {
    case ViewPreset::Free:
    case ViewPreset::Rotating: break;
    case ViewPreset::Top:
      yaw = 0;
      pitch = 0.5 * M_PI;
      break;
    case ViewPreset::Side:
      yaw = 0.5 * M_PI;
      pitch = 0;
      break;
  }
  fit(scene, aspect);
}

void Camera::rotate_drag(double dx, double dy) {
  preset_ = ViewPreset::Free;
  yaw -= dx * rotate_speed;
  pitch = std::clamp(pitch + dy * rotate_speed, -0.5 * M_PI, 0.5 * M_PI);
}

void Camera::zoom_drag(double dy) {
  if (preset_ != ViewPreset::Rotating) preset_ = ViewPreset::Free;
  distance *= std::exp(dy * zoom_speed);
}

void Camera::pan_drag(double dx, double dy, int viewport_height) {
  if (preset_ != ViewPreset::Rotating) preset_ = ViewPreset::Free;
  const double metres_per_pixel = 2 * distance * std::tan(0.5 * fov_y) / std::max(1, viewport_height);
  const Eigen::Vector3d e = eye_direction(), r = right_direction(), u = e.cross(r);
  target += (-dx * r + dy * u) * metres_per_pixel;
}

void Camera::wheel(double steps) { distance *= std::exp(-steps * wheel_speed); }

void Camera::advance(double seconds) {
  if (preset_ == ViewPreset::Rotating) yaw += rotation_speed * seconds;
}

ViewParams Camera::view(int width, int height) const {
  ViewParams v;
  v.width = std::max(1, width);
  v.height = std::max(1, height);
  const double aspect = static_cast<double>(v.width) / v.height;
  Eigen::Vector3d eye;
  if (override_) {
    v.view = *override_;
    const Eigen::Matrix3d r = override_->block<3, 3>(0, 0);
    eye = -r.transpose() * override_->block<3, 1>(0, 3);
  } else {
    const Eigen::Vector3d e = eye_direction(), r = right_direction(), u = e.cross(r);
    eye = target + distance * e;
    v.view = look_along(eye, -e, u);
  }
  v.eye = eye;
  // Near/far from the scene's sphere as seen from the eye; the ratio stays ≤ 1000 so a
  // 24-bit depth buffer resolves the surface.
  const double to_center = (eye - target).norm();
  const double far_plane = to_center + 2 * scene_radius;
  const double near_plane = std::max(to_center - 2 * scene_radius, far_plane * 1e-3);
  v.projection = perspective(fov_y, aspect, near_plane, far_plane);
  return v;
}

}  // namespace fires::render
