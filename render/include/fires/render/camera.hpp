// fires/render/camera.hpp — the orbit camera of the viewers, its presets and mouse gestures,
// and the view/projection pair every draw and pick uses.
//
// Model (docs/rendering.md): the camera orbits a target point at a distance, at yaw ψ about the
// world up axis U and elevation θ ∈ [−π/2, π/2] above the plane ⟂ U. With B the "front" axis
// (⟂ U, pointing from the target toward a front viewer) and X = U × B the screen-right axis of
// the front view:
//   e (unit, target → eye) = cos θ · R_U(ψ) B + sin θ · U,   eye = target + distance · e,
//   right r = R_U(ψ) X,  up u = e × r,  looking along −e,
// R_U(ψ) the right-handed rotation by ψ about U. Defaults U = +Y, B = +Z (mesh files); the
// tracking world (OpenCV camera frame, y down) uses U = −Y, B = −Z.
// Presets: Free = the user's pose (initially the three-quarter view ψ = 0.5, θ = 0.35 rad: from
// the front-right, above; ψ = θ = 0 is the front view); Rotating = yaw turning
// at rotation_speed rad/s from the current pose; Top = θ = +π/2, ψ = 0 (looking down −U,
// screen-up = −B); Side = ψ = +π/2, θ = 0 (looking from +X toward −X, screen-right = −B).
// Presets and fit() frame a sphere around the scene — Scene::bounding_sphere(): centred on the
// bounding box, radius the largest distance of a point from that centre — in the smaller field of
// view: distance = radius / sin(min(fov_x, fov_y)/2). Projection: perspective, vertical field of view fov_y.
// Pixels: x right, y down from the top-left corner of the image; pixel (i, j) covers
// [i, i+1) × [j, j+1), so its centre is (i + 0.5, j + 0.5).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>

namespace fires::render {

/// A sphere around the scene: what fit() and the presets frame.
struct Sphere {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 1;
};

struct Bounds {
  Eigen::Vector3d lo{1, 1, 1}, hi{-1, -1, -1};  // empty until extended
  bool empty() const { return !(lo.x() <= hi.x() && lo.y() <= hi.y() && lo.z() <= hi.z()); }
  void extend(const Eigen::Vector3d& p);
  void extend(const Bounds& b);
  Eigen::Vector3d center() const { return empty() ? Eigen::Vector3d::Zero() : Eigen::Vector3d(0.5 * (lo + hi)); }
  /// Half the diagonal (1 for an empty box, so a camera always has a scale).
  double radius() const;
  /// The sphere through the corners.
  Sphere sphere() const { return {center(), radius()}; }
};

struct Ray {
  Eigen::Vector3d origin;
  Eigen::Vector3d direction;  ///< unit
};

/// Everything a draw or a pick needs to know about the view.
struct ViewParams {
  Eigen::Matrix4d view = Eigen::Matrix4d::Identity();        ///< world → eye (OpenGL: looking along −z)
  Eigen::Matrix4d projection = Eigen::Matrix4d::Identity();  ///< eye → clip
  int width = 1, height = 1;                                 ///< viewport in pixels
  Eigen::Vector3d eye = Eigen::Vector3d::Zero();

  /// Pixel coordinates (top-left origin) of a world point and its depth along the view
  /// direction (negative or zero behind the eye).
  Eigen::Vector3d project(const Eigen::Vector3d& world) const;
  /// The ray from the eye (its origin) through pixel coordinates (x, y).
  Ray ray(double x, double y) const;
};

enum class ViewPreset { Free, Rotating, Top, Side };
/// "free" | "rotating" | "top" | "side"; nullopt otherwise.
std::optional<ViewPreset> parse_view_preset(const std::string& name);
const char* to_string(ViewPreset preset);

/// OpenGL perspective matrix (fov_y radians, aspect = width/height).
Eigen::Matrix4d perspective(double fov_y, double aspect, double near_plane, double far_plane);
/// World → eye matrix for an eye looking along `forward` with `up` (both unit, orthogonal).
Eigen::Matrix4d look_along(const Eigen::Vector3d& eye, const Eigen::Vector3d& forward, const Eigen::Vector3d& up);

class Camera {
 public:
  /// `up` = U, `front` = B (made orthogonal to U and normalised).
  explicit Camera(const Eigen::Vector3d& up = Eigen::Vector3d::UnitY(),
                  const Eigen::Vector3d& front = Eigen::Vector3d::UnitZ());

  /// Aims at the sphere's centre and sets the distance at which it fills the smaller of the two
  /// fields of view of a viewport of this aspect (width/height); keeps ψ, θ.
  void fit(const Sphere& scene, double aspect = 1);
  /// Sets the preset's angles (Free: leaves the pose, stops rotating) and fits `scene`.
  void set_preset(ViewPreset preset, const Sphere& scene, double aspect = 1);
  ViewPreset preset() const { return preset_; }

  // Mouse gestures (pixel deltas, y down): left-drag rotates, right-drag zooms, middle-drag
  // pans, the wheel zooms. Any gesture leaves Top/Side/Rotating for Free.
  void rotate_drag(double dx, double dy);
  void zoom_drag(double dy);
  void pan_drag(double dx, double dy, int viewport_height);
  void wheel(double steps);
  /// Advances the Rotating preset by `seconds`.
  void advance(double seconds);

  /// Replaces the orbit by an explicit world → eye matrix (pen navigation); nullopt restores it.
  void set_view_override(const std::optional<Eigen::Matrix4d>& view) { override_ = view; }
  bool overridden() const { return override_.has_value(); }

  ViewParams view(int width, int height) const;

  // State.
  double yaw = 0.5;     ///< ψ, radians
  double pitch = 0.35;  ///< θ, radians, clamped to [−π/2, π/2]
  double distance = 3;  ///< target → eye
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  double fov_y = 0.7853981633974483;  ///< 45°
  double rotation_speed = 0.5;        ///< rad/s of the Rotating preset
  double scene_radius = 1;            ///< from the last fit: sets near/far planes and pan speed
  double rotate_speed = 0.01;         ///< rad per pixel of left-drag
  double zoom_speed = 0.01;           ///< log-distance per pixel of right-drag
  double wheel_speed = 0.1;           ///< log-distance per wheel step

  const Eigen::Vector3d& up_axis() const { return up_; }
  const Eigen::Vector3d& front_axis() const { return front_; }
  /// Unit vector target → eye for the current ψ, θ.
  Eigen::Vector3d eye_direction() const;
  Eigen::Vector3d right_direction() const;
  Eigen::Vector3d eye_position() const { return target + distance * eye_direction(); }

 private:
  Eigen::Vector3d up_, front_, right0_;
  ViewPreset preset_ = ViewPreset::Free;
  std::optional<Eigen::Matrix4d> override_;
};

}  // namespace fires::render
