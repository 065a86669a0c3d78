// fires/vision/epipolar_match.hpp — left/right blob correspondences (thesis §4: "the projected
// led image points of both cameras are first matched and then triangulated"; "the pen
// orientation is estimated and used by the matching process to correctly order the image
// points on the camera plane").
//
// Every left/right pair is tested against the epipolar constraint in undistorted normalised
// coordinates: r = m_rᵀ E m_l with E = [T]×R. Its variance follows from the blob centroid
// covariances (propagated through the undistortion Jacobian, plus an isotropic floor for
// calibration error): var(r) = a_rᵀ Σ_r a_r + a_lᵀ Σ_l a_l with a_r, a_l the first two entries of
// E m_l and Eᵀ m_r, so χ² = r²/var(r) is a normalised epipolar distance. The symmetric distance to
// the two epipolar lines is reported in pixels. Pairs within both gates whose triangulated depth
// lies in [min_depth, max_depth] in both cameras are candidates — all of them: with a parallel
// rig every LED of a horizontal pen lies on one epipolar line, and the LED identifier resolves
// the ambiguity from the 3D distances.
//
// Ordering: given a pen direction prior (and a point near the pen), the pen's image direction in
// each camera is the projection of a short segment along it; blobs are ranked along it (rank 0 =
// nearest the tip). When both cameras see the same number of blobs, candidates whose left and
// right ranks differ pay `order_mismatch_cost`; the ranks are published either way.
#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "fires/vision/stereo_rig.hpp"

namespace fires::vision {

struct BlobObs {
  Eigen::Vector2d px = Eigen::Vector2d::Zero();
  /// Centroid covariance, px².
  Eigen::Matrix2d cov = Eigen::Matrix2d::Identity() * 0.0025;
};

struct MatcherParams {
  /// Gate on the symmetric epipolar distance, px.
  double max_epipolar_px = 2.0;
  /// Gate on the normalised epipolar distance χ² (1 dof).
  double chi2_gate = 25.0;
  /// Isotropic centroid noise floor added to every covariance (calibration error), px.
  double sigma_floor_px = 0.1;
  /// Accepted depth range in both cameras, m.
  double min_depth = 0.1;
  double max_depth = 3.0;
  /// Cost of a pair whose ranks along the pen differ (only with a prior and equal blob counts).
  double order_mismatch_cost = 4.0;
  /// Throws std::invalid_argument naming the first bad value.
  void validate() const;
};

/// What the matcher knows about the pen's pose before matching.
struct OrderPrior {
  /// Unit pen direction, tip → LEDs, world (left camera) frame.
  Eigen::Vector3d direction = Eigen::Vector3d::UnitY();
  /// A point near the pen (e.g. the last tip), world frame; used to project the direction.
  Eigen::Vector3d point = Eigen::Vector3d(0, 0, 0.5);
};

struct Match {
  int left = -1, right = -1;
  /// Symmetric distance to the two epipolar lines, px.
  double epipolar_px = 0;
  /// Normalised epipolar distance r²/var(r).
  double chi2 = 0;
  /// Rank along the pen in each image (0 = nearest the tip), −1 without a prior.
  int order_left = -1, order_right = -1;
  /// χ² plus the order cost: what the LED identifier adds to its labelling cost.
  double cost = 0;
  /// exp(−cost/2) ∈ (0, 1].
  double score = 0;
  /// Depth of the midpoint triangulation in the left camera, m.
  double depth = 0;
};

/// All candidate pairs, sorted by cost. Blobs that cannot be undistorted are skipped.
std::vector<Match> match(const StereoRig& g, const std::vector<BlobObs>& left, const std::vector<BlobObs>& right,
                         const MatcherParams& p, const std::optional<OrderPrior>& prior = std::nullopt);

/// Ranks of the points along `dir` (0 = smallest projection). Ties keep input order.
std::vector<int> rank_along(const std::vector<Eigen::Vector2d>& pts, const Eigen::Vector2d& dir);

/// The pen's image direction in a camera (unit, pixels) from a prior; std::nullopt when the
/// segment does not project (behind the camera) or is seen end-on (< 1e-6 px).
std::optional<Eigen::Vector2d> image_direction(const CameraModel& cam, const Eigen::Matrix3d& R,
                                               const Eigen::Vector3d& T, const OrderPrior& prior);

}  // namespace fires::vision
