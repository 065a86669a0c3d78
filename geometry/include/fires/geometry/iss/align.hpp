// fires/geometry/iss/align.hpp — the alignment procedure (thesis §5.3, Fig. 5.8).
//
// After the object or the cameras moved, the person selects a curve C_ref of the network and
// draws it again on the moved object (C_obj). The rigid motion M that takes C_ref onto C_obj is
// applied to the whole network.
//   1. PCA frames F = [p1 p2 p3 c̄] of both point sets (covariance eigenvectors, centroid);
//      M = F_obj · F_ref⁻¹ for each of the 8 sign choices of the axes. Four of the eight are
//      reflections (det = −1), which a rigid motion cannot be: they are rejected (counted in
//      the result), the four proper rotations are kept (docs/thesis-readings.md).
//   2. Each candidate's score is the mean squared distance of the C_obj points from the
//      polyline C′_ref = M C_ref (closest points: the two curves are sampled differently); the
//      least is the PCA result (the thesis stops here).
//   3. ICP refines every remaining candidate: closest points of C′_ref, then a Gauss–Newton step
//      on the residuals across the reference curve (point-to-line ICP, which does not stall when
//      the curves slide along each other), a step kept only when the score falls; when
//      PCA is degenerate (two eigenvalues within 20 % of each other, e.g. a nearly round curve)
//      the candidates rotated about the distinct axis in 30° steps are scored and the best four
//      refined too. The least final score wins; ICP never ends worse than its start, so never
//      worse than PCA.
// Rejected (kAlign) when the final RMS distance exceeds tol.align_max_rms (not the same curve),
// the objective curve has too few points, or the reference curve is unknown (kNothingSelected).
#pragma once

#include <Eigen/Geometry>

#include <array>

#include "fires/geometry/iss/curve_geometry.hpp"
#include "fires/geometry/iss/rejection.hpp"
#include "fires/geometry/iss/tolerances.hpp"
#include "fires/geometry/polyline_mesh.hpp"

namespace fires::geometry::iss {

struct AlignResult {
  PolylineMesh mesh;
  /// The motion applied to the network (reference -> objective).
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
  /// PCA alone: the best proper candidate, its sign case (0: +++, 1: +−−, 2: −+−, 3: −−+ on the
  /// objective's axes) and motion, and every proper candidate's RMS distance.
  Eigen::Isometry3d pca_motion = Eigen::Isometry3d::Identity();
  int pca_sign_case = 0;
  std::array<double, 4> pca_candidate_rms{0, 0, 0, 0};
  double pca_rms = 0.0;
  /// Reflection candidates rejected (always 4 of the 8).
  int reflections_rejected = 0;
  /// After ICP: RMS distance of C_obj from C′_ref, the start it came from (0..3: a PCA case; 4+:
  /// a rotated start of a degenerate PCA) and its iterations.
  double rms = 0.0;
  int icp_start = 0;
  int icp_iterations = 0;
  /// Two PCA eigenvalues within 20 %: the axes are ill-defined and rotated starts were tried.
  bool degenerate = false;
};

struct AlignOptions {
  /// ICP iterations per start (each start stops earlier when an iteration gains less than
  /// 1e-4 of the score); the best start then runs up to 30 times as many.
  int max_icp_iterations = 10;
  /// The best start's ICP stops when the mean squared distance falls by less than this fraction.
  double icp_relative_tolerance = 1e-10;
  /// At most this many objective points enter each ICP iteration (evenly strided).
  std::size_t max_icp_points = 240;
};

/// Aligns the network so that curve `reference` lands on `objective` (points in the new frame).
AlignResult align_network(const PolylineMesh& mesh, CurveId reference, const Points& objective,
                          const IssTolerances& tol, const AlignOptions& options = {});

/// The rigid motion (rotation + translation) minimising Σ |M a_i − b_i|² (Kabsch, det = +1).
Eigen::Isometry3d kabsch(const Points& a, const Points& b);

}  // namespace fires::geometry::iss
