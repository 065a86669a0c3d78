// fires/vision/triangulation.hpp — stereo triangulation of one point (thesis §4.1.1).
//
// Three methods on undistorted normalised image coordinates m_l = (u_l, v_l, 1),
// m_r = (u_r, v_r, 1) and the extrinsics X_r = R·X_l + T (C_r = −Rᵀ T):
//   DepthLeastSquares  eqs. 4.3–4.5: z_r m_r = R(z_l m_l − C_r) as A [z_r z_l]ᵀ = b, solved by the
//                      normal equations AᵀA z = Aᵀb; the point is z_l m_l (eq. 4.2, on the left ray).
//   Linear             eq. 4.6: rows u P³ − P¹, v P³ − P² of P_l = [I | 0], P_r = [R | T]; the
//                      homogeneous solution is the right singular vector of the smallest singular
//                      value (SVD).
//   Midpoint           eqs. 4.7–4.10: the middle of the shortest segment between the two rays.
// All three agree exactly on noise-free data; under noise they differ slightly (the tests
// compare them).
//
// triangulate() adds the pixel-level bookkeeping the node publishes: undistortion of the blob
// centroids, per-point RMS reprojection error over both cameras, and the position covariance
// propagated to first order from the centroid covariances (Σ_p = J diag(Σ_l, Σ_r) Jᵀ with J the
// central-difference Jacobian of the whole pixel → point map).
#pragma once

#include <optional>
#include <string_view>

#include <Eigen/Core>

#include "fires/vision/stereo_rig.hpp"

namespace fires::vision {

enum class TriangulationMethod { DepthLeastSquares, Linear, Midpoint };

/// "depth-ls" | "linear" | "midpoint" → TriangulationMethod; throws std::invalid_argument otherwise.
TriangulationMethod parse_triangulation_method(std::string_view name);
const char* triangulation_method_name(TriangulationMethod m);

/// The 3D point (world = left frame) seen at normalised coordinates ml (left) and mr (right).
/// std::nullopt when the rays are (numerically) parallel, i.e. the point is at infinity.
std::optional<Eigen::Vector3d> triangulate_normalised(TriangulationMethod method, const Eigen::Vector2d& ml,
                                                      const Eigen::Vector2d& mr, const Eigen::Matrix3d& R,
                                                      const Eigen::Vector3d& T);

/// One matched pair of blob centroids (pixels) with their covariances (px²).
struct PixelPair {
  Eigen::Vector2d left = Eigen::Vector2d::Zero();
  Eigen::Vector2d right = Eigen::Vector2d::Zero();
  Eigen::Matrix2d left_cov = Eigen::Matrix2d::Identity() * 0.0025;
  Eigen::Matrix2d right_cov = Eigen::Matrix2d::Identity() * 0.0025;
};

struct TriangulatedPoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  /// First-order covariance of position, m².
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  /// RMS over the two cameras of |reprojection − measured centroid|, px.
  double reprojection_error_px = 0;
  /// Depth of the point in the left and right camera, m.
  double depth_left = 0, depth_right = 0;
};

/// Undistorts both centroids, triangulates with `method`, and computes reprojection error and
/// covariance. std::nullopt when a centroid cannot be undistorted or the rays are parallel.
/// Points behind a camera are returned (negative depth) so the caller can reject them.
std::optional<TriangulatedPoint> triangulate(const StereoRig& g, TriangulationMethod method, const PixelPair& obs);

}  // namespace fires::vision
