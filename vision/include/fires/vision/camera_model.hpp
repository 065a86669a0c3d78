// fires/vision/camera_model.hpp — one calibrated camera: pinhole intrinsics, OpenCV's radial +
// tangential distortion (k1, k2, p1, p2, k3) and the pose of the camera in the world.
//
// Conventions (docs/architecture.md §4): world = the left camera frame (x right, y down, z forward), metres.
// Pixel coordinates have their origin at the centre of the top-left pixel (OpenCV), so pixel
// (u, v) covers [u − ½, u + ½] × [v − ½, v + ½]. Extrinsics follow OpenCV: a world point X is
// x_cam = R·X + t in this camera's frame (for the right camera of a calibrated pair, R and t are
// stereoCalibrate's R and T).
//
// The distortion model is exactly OpenCV's (cv::projectPoints with a 5-coefficient vector):
//   r² = x² + y²,  s = 1 + k1 r² + k2 r⁴ + k3 r⁶
//   x_d = x s + 2 p1 x y + p2 (r² + 2x²),   y_d = y s + p1 (r² + 2y²) + 2 p2 x y
//   u = fx x_d + cx,  v = fy y_d + cy
// so a rig rendered with this model and calibrated with OpenCV round-trips.
//
//   CameraModel cam = CameraModel::from_hfov("left", 640, 480, 60 * M_PI / 180, {-0.05});
//   auto px = cam.project({0.01, 0.02, 0.5});      // std::optional<Eigen::Vector2d>
//   Eigen::Vector3d d = cam.ray({320, 240});        // unit world direction through a pixel
#pragma once

#include <optional>
#include <string>

#include <Eigen/Core>

namespace fires::vision {

/// OpenCV's 5-coefficient distortion (k1, k2, p1, p2, k3).
struct Distortion {
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;
  bool is_zero() const { return k1 == 0 && k2 == 0 && p1 == 0 && p2 == 0 && k3 == 0; }
};

struct Intrinsics {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  Distortion dist;
  Eigen::Matrix3d K() const;
};

class CameraModel {
 public:
  std::string name;
  Intrinsics intr;
  /// World → camera rotation.
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  /// World → camera translation (x_cam = R·X + t), m.
  Eigen::Vector3d t = Eigen::Vector3d::Zero();

  /// A camera at the world origin looking down +z with fx = fy = (width/2)/tan(hfov/2) and the
  /// principal point at the image centre ((width−1)/2, (height−1)/2).
  /// Throws std::invalid_argument for a non-positive size or an hfov outside (0, π).
  static CameraModel from_hfov(std::string name, int width, int height, double hfov_rad, Distortion d = {});

  /// Throws std::invalid_argument naming the problem when the model is unusable (size ≤ 0,
  /// focal lengths ≤ 0 or non-finite, R not a rotation).
  void validate() const;

  /// Optical centre in the world frame.
  Eigen::Vector3d centre() const { return -R.transpose() * t; }
  Eigen::Vector3d to_camera(const Eigen::Vector3d& world) const { return R * world + t; }
  Eigen::Vector3d to_world(const Eigen::Vector3d& cam) const { return R.transpose() * (cam - t); }

  /// Ideal normalised coordinates (x/z, y/z) → distorted normalised coordinates.
  Eigen::Vector2d distort(const Eigen::Vector2d& xn) const;
  /// Inverse of distort() by Gauss–Newton (converges to < 1e-12 inside the image for the
  /// distortions of real lenses); returns the best estimate when it does not converge.
  Eigen::Vector2d undistort(const Eigen::Vector2d& xd) const;
  Eigen::Vector2d normalized_to_pixel(const Eigen::Vector2d& xd) const {
    return {intr.fx * xd.x() + intr.cx, intr.fy * xd.y() + intr.cy};
  }
  Eigen::Vector2d pixel_to_normalized(const Eigen::Vector2d& px) const {
    return {(px.x() - intr.cx) / intr.fx, (px.y() - intr.cy) / intr.fy};
  }

  /// Pixel of a point given in this camera's frame (z > 0 assumed), distortion included.
  Eigen::Vector2d project_camera(const Eigen::Vector3d& cam) const;
  /// Pixel of a world point, distortion included; nullopt when the point is not in front of the
  /// camera (z ≤ min_depth, metres).
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& world, double min_depth = 1e-3) const;
  /// ∂pixel/∂world at a world point in front of the camera (analytic, distortion included).
  Eigen::Matrix<double, 2, 3> project_jacobian(const Eigen::Vector3d& world) const;
  /// Undistorted pixel (what an ideal pinhole with the same K would see).
  Eigen::Vector2d undistort_pixel(const Eigen::Vector2d& px) const {
    return normalized_to_pixel(undistort(pixel_to_normalized(px)));
  }
  /// Unit world direction of the ray through a (distorted) pixel.
  Eigen::Vector3d ray(const Eigen::Vector2d& px) const;
  /// True when the pixel lies inside the image shrunk by `margin` pixels.
  bool in_image(const Eigen::Vector2d& px, double margin = 0) const {
    return px.x() >= -0.5 + margin && px.y() >= -0.5 + margin && px.x() <= intr.width - 0.5 - margin &&
           px.y() <= intr.height - 0.5 - margin;
  }
  /// K·[R | t] (the distortion-free projection matrix).
  Eigen::Matrix<double, 3, 4> projection_matrix() const;
};

}  // namespace fires::vision
