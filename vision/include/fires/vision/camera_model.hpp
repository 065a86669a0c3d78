// fires/vision/camera_model.hpp — one calibrated camera: pinhole intrinsics with OpenCV's radial +
// tangential distortion (k1, k2, p1, p2, k3), the conversions between pixels and normalised
// coordinates with their Jacobians, and — separately — where a camera sits in the world (Pose).
//
// Conventions (docs/architecture.md §4): world = the left camera frame (x right, y down, z forward),
// metres. Pixel coordinates have their origin at the centre of the top-left pixel (OpenCV), so pixel
// (u, v) covers [u − ½, u + ½] × [v − ½, v + ½]. A Pose follows OpenCV: a world point X is
// x_cam = R·X + t in the camera's frame (for the right camera of a calibrated pair, R and t are
// stereoCalibrate's R and T).
//
// Coordinates: "ideal" normalised x = (X/Z, Y/Z) of a camera-frame point; "distorted" normalised
// x_d = distort(x); pixel = A·x_d + (cx, cy) with A = [fx skew; 0 fy]. The distortion is exactly
// OpenCV's (cv::projectPoints with a 5-coefficient vector):
//   r² = x² + y²,  s = 1 + k1 r² + k2 r⁴ + k3 r⁶
//   x_d = x s + 2 p1 x y + p2 (r² + 2x²),   y_d = y s + p1 (r² + 2y²) + 2 p2 x y
// so a rig rendered with this model and calibrated with OpenCV round-trips.
//
//   CameraModel cam = CameraModel::from_hfov("left", 640, 480, 60 * M_PI / 180, {-0.05});
//   auto px = cam.project({0.01, 0.02, 0.5});   // camera-frame point → std::optional pixel
//   auto xn = cam.undistort(*px);               // pixel → ideal normalised, ≈ (0.02, 0.04)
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

/// World → camera rigid motion: x_cam = R·X + t.
struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();

  Eigen::Vector3d to_camera(const Eigen::Vector3d& world) const { return R * world + t; }
  Eigen::Vector3d to_world(const Eigen::Vector3d& cam) const { return R.transpose() * (cam - t); }
  /// Optical centre in the world frame, −Rᵀ t.
  Eigen::Vector3d centre() const { return -R.transpose() * t; }
  /// Throws std::invalid_argument "WHO: problem" when R is not a rotation or an entry is not finite.
  void validate(const std::string& who) const;
};

class CameraModel {
 public:
  std::string name;
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  /// K(0, 1); OpenCV's calibration keeps it 0.
  double skew = 0;
  Distortion dist;

  /// fx = fy = (width/2)/tan(hfov/2), principal point at the image centre ((width−1)/2,
  /// (height−1)/2). Throws std::invalid_argument for a non-positive size or an hfov outside (0, π).
  static CameraModel from_hfov(std::string name, int width, int height, double hfov_rad, Distortion d = {});
  /// From a camera matrix [fx s cx; 0 fy cy; 0 0 1]. Throws std::invalid_argument "camera 'NAME': ..."
  /// when K does not have that form; validate() checks the rest.
  static CameraModel from_K(std::string name, const Eigen::Matrix3d& K, const Distortion& d, int width, int height);

  Eigen::Matrix3d K() const;
  /// Throws std::invalid_argument "camera 'NAME': problem" when the model is unusable (size ≤ 0,
  /// focal lengths ≤ 0 or an entry not finite).
  void validate() const;

  /// Ideal → distorted normalised coordinates (OpenCV's model) and its Jacobian ∂x_d/∂x.
  Eigen::Vector2d distort(const Eigen::Vector2d& xn) const;
  Eigen::Matrix2d distort_jacobian(const Eigen::Vector2d& xn) const;
  /// Distorted normalised → pixel, and back.
  Eigen::Vector2d distorted_to_pixel(const Eigen::Vector2d& xd) const;
  Eigen::Vector2d pixel_to_distorted(const Eigen::Vector2d& px) const;
  /// Ideal normalised → pixel (distortion included).
  Eigen::Vector2d normalised_to_pixel(const Eigen::Vector2d& xn) const { return distorted_to_pixel(distort(xn)); }

  /// Pixel → ideal normalised coordinates: Newton iterations on distort() until the residual is
  /// below 1e-13 (normalised units). std::nullopt when they do not converge, or converge beyond
  /// the fold of the distortion polynomial (where it stops being monotonic: a mathematical
  /// artefact, not the ray the pixel saw) — a pixel far outside the image of a strong lens.
  std::optional<Eigen::Vector2d> undistort(const Eigen::Vector2d& px) const;
  /// ∂(ideal normalised)/∂(pixel) at the ideal point xn.
  Eigen::Matrix2d undistort_jacobian(const Eigen::Vector2d& xn) const;
  /// The pixel an ideal pinhole with the same K would see; std::nullopt as for undistort().
  std::optional<Eigen::Vector2d> undistort_pixel(const Eigen::Vector2d& px) const;

  /// Pixel of a camera-frame point (distortion included); std::nullopt when it is not finite or
  /// not in front of the camera (z ≤ min_depth, metres).
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_cam, double min_depth = 1e-9) const;
  /// ∂pixel/∂p_cam at a camera-frame point in front of the camera (analytic, distortion included);
  /// for a world point multiply by the pose's R.
  Eigen::Matrix<double, 2, 3> project_jacobian(const Eigen::Vector3d& p_cam) const;
  /// Unit camera-frame direction of the ray through a (distorted) pixel; std::nullopt as for
  /// undistort().
  std::optional<Eigen::Vector3d> ray(const Eigen::Vector2d& px) const;
  /// True when the pixel lies inside the image shrunk by `margin` pixels.
  bool in_image(const Eigen::Vector2d& px, double margin = 0) const {
    return px.x() >= -0.5 + margin && px.y() >= -0.5 + margin && px.x() <= width - 0.5 - margin &&
           px.y() <= height - 0.5 - margin;
  }
  /// K·[R | t] (the distortion-free projection matrix of the camera at `pose`).
  Eigen::Matrix<double, 3, 4> projection_matrix(const Pose& pose = {}) const;
};

}  // namespace fires::vision
