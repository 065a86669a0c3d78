// fires/geometry/coons_patch.hpp — the bilinearly blended Coons patch of an n-sided face and its
// quad-face Q′ (thesis §6.1, §6.1.2), with the closest-parameter search of §5.2.2.
//
// Hole creation (§5.2.2) builds the patch of the face a hole lies in and generates polylines
// along its parameter lines; triquadrification (§6.1) uses the same Q′ and patch to generate the
// new polylines of a split face. Both go through quad_face().
//
// Patch (§6.1.2, unnumbered):
//   x(u,v) = (1−u)·x(0,v) + u·x(1,v) + (1−v)·x(u,0) + v·x(u,1)
//            − [(1−u)(1−v)·x(0,0) + (1−u)v·x(0,1) + u(1−v)·x(1,0) + uv·x(1,1)]
// with the four boundary curves x(u,0) "bottom", x(1,v) "right", x(u,1) "top", x(0,v) "left",
// each a piecewise-linear Polyline on [0, 1] (the polyline formula of §6.1.2 with the division by
// t_{j+1} − t_j the thesis omits, docs/thesis-readings.md "Polyline parametrisation").
#pragma once

#include <Eigen/Core>

#include <array>
#include <vector>

#include "fires/geometry/polyline_mesh.hpp"

namespace fires::geometry {

struct ClosestParametersOptions {
  /// The start is the nearest point of a (grid+1)² regular grid of parameters (§5.2.2).
  int grid = 16;
  int max_iterations = 60;
  /// Stop when a step moves (u, v) by less than this.
  double step_tolerance = 1e-13;
};

class CoonsPatch {
 public:
  CoonsPatch() = default;
  /// bottom = x(u,0) runs from corner x(0,0) to x(1,0); right = x(1,v) from x(1,0) to x(1,1);
  /// top = x(u,1) from x(0,1) to x(1,1); left = x(0,v) from x(0,0) to x(0,1). A side may be a
  /// single point repeated (the degenerate side of a triangle). Throws std::invalid_argument when
  /// a side has fewer than two points or its parameters do not match, or when the sides do not
  /// meet at the four corners (within 1e-9 of the patch size).
  CoonsPatch(Polyline bottom, Polyline right, Polyline top, Polyline left);

  /// x(u, v); u, v are clamped to [0, 1].
  Eigen::Vector3d evaluate(double u, double v) const;
  /// ∂x/∂u and ∂x/∂v. On a polyline vertex the derivative of the segment that follows is used
  /// (the one before at parameter 1).
  Eigen::Vector3d du(double u, double v) const;
  Eigen::Vector3d dv(double u, double v) const;
  /// ∂²x/∂u∂v (∂²x/∂u² and ∂²x/∂v² vanish between polyline vertices).
  Eigen::Vector3d duv(double u, double v) const;
  /// Side k: 0 bottom, 1 right, 2 top, 3 left.
  const Polyline& side(int k) const { return sides_.at(static_cast<std::size_t>(k)); }

  /// Parameters (u, v) ∈ [0,1]² of the point of the patch nearest to `p`, by the hybrid Newton
  /// method of §5.2.2 on (x − p)·x_u = 0, (x − p)·x_v = 0: Newton steps on the 2×2 system with
  /// the full Hessian, damped towards gradient steps (Levenberg–Marquardt) whenever a step would
  /// not decrease |x − p|², projected onto the parameter square (so a point beyond the patch gets
  /// the parameters of its projection on the patch's border). Start: the grid search above.
  Eigen::Vector2d closest_parameters(const Eigen::Vector3d& p, const ClosestParametersOptions& options = {}) const;
  /// Same, starting from `start` instead of a grid search (for a sequence of nearby points).
  Eigen::Vector2d closest_parameters_from(const Eigen::Vector3d& p, Eigen::Vector2d start,
                                          const ClosestParametersOptions& options = {}) const;

  /// `n_points` ≥ 2 points x(a + s (b − a)), s = 0, 1/(n−1), ..., 1: a polyline along the straight
  /// parameter segment from a to b (Fig. 6.1 b).
  std::vector<Eigen::Vector3d> sample_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                              std::size_t n_points) const;

 private:
  std::array<Polyline, 4> sides_;
  Eigen::Vector3d c00_, c10_, c01_, c11_;
};

/// The polyline through a chain of directed point sequences (each entry's first point equals the
/// previous entry's last), with parameters that give each piece the share of [0, 1] of its arc
/// length and keep each piece's own parametrisation inside its share. `piece_params` may be empty
/// (chord length inside every piece) or hold one parameter vector per piece. Returns the joined
/// polyline; `piece_starts`, when given, receives the parameter where each piece starts.
Polyline join_polylines(const std::vector<std::vector<Eigen::Vector3d>>& pieces,
                        const std::vector<std::vector<double>>& piece_params = {},
                        std::vector<double>* piece_starts = nullptr);

/// Internal angle at each vertex of face f, in the order of face_vertices(f): the angle between
/// the directions from the vertex to the points at `tangent_fraction` of the arc length of its
/// incoming and outgoing polylines (chords, not the first segments, so that sampling noise at the
/// vertex does not decide), in [0, π].
std::vector<double> face_internal_angles(const PolylineMesh& mesh, FaceIndex f, double tangent_fraction = 0.1);

/// Q′ of a face (§6.1): the quad whose corners are the four face vertices with the smallest
/// internal angle (ties broken by the order of the face's vertices), its sides the chains of
/// consecutive polylines between corners, and the Coons patch on them. A quad is its own Q′. A
/// triangle gets a degenerate fourth side: a single point at its vertex with the largest
/// internal angle (the convention of §6.2 for triangles).
struct QuadFace {
  FaceIndex face = kNoIndex;
  /// Positions in face_vertices(face) of corners x(0,0), x(1,0), x(1,1), x(0,1), in the face's
  /// walking order; for a triangle two consecutive entries are equal (the degenerate side).
  std::array<std::size_t, 4> corners = {0, 0, 0, 0};
  /// (u, v) of every face vertex, in the order of face_vertices(face): corners at the corners of
  /// the unit square, other vertices at their arc-length fraction along their side.
  std::vector<Eigen::Vector2d> vertex_params;
  CoonsPatch patch;
};

/// Builds Q′ and its patch for face f. The walking direction of the face gives the orientation:
/// bottom = corner 0 → 1, right = 1 → 2, top = 3 → 2, left = 0 → 3 (top and left run against the
/// walk). Throws std::invalid_argument for a face with fewer than three edges.
QuadFace quad_face(const PolylineMesh& mesh, FaceIndex f, double tangent_fraction = 0.1);

}  // namespace fires::geometry
