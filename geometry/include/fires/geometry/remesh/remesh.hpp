// fires/geometry/remesh/remesh.hpp — adaptive remeshing (thesis §2.2.2): STEP 0 connectivity
// regularization alternating with mesh regularization (AR or LF, regularization.hpp).
//
// Methods:
//   Adaptive  STEP 0 towards the curvature-driven target length (sizing.hpp), then AR;
//   Uniform   STEP 0 towards a constant target length, then LF (Botsch–Kobbelt 2004);
//   AR, LF    the regularization alone (no connectivity change), as in Table 2.3, but with the
//             vertices re-projected onto the input surface after every step.
// Every moved vertex is re-projected onto the input surface (onto the part of it between the
// same feature curves), so the shape does not drift; sharp features (features.hpp) are kept:
// corners (and pinned polyline vertices, optionally) never move, the other feature vertices
// slide along the input's polylines and stay on them.
//
// STEP 0, one pass per iteration (targets l_i per vertex, l_e = min(l_a, l_b) per edge):
//   1. split every edge longer than 4/3 l_e at its midpoint;
//   2. collapse edges shorter than 4/5 l_e, unless the collapse would create an edge longer than
//      4/3 l_e (so a collapse never undoes a split: no split/collapse cycles), flip or collapse a
//      face, turn a face normal by more than 60°, remove a corner or pinned vertex, or move a
//      feature vertex off its polyline;
//   3. flip edges that reduce Σ (valence − target)² over their four vertices (target 6 inside,
//      4 on the boundary), never feature edges, only where the two faces' normals differ by at
//      most `flip_normal_deg` before and after ("the flip tool is applied only when the
//      deviation in curvature normals is acceptable", §2.2.3), and never creating a flipped face.
// Chord check (Adaptive, `chord_check`): after the relax pass of iterations 3 and 6 every
// edge's midpoint is projected onto the input (a feature edge's onto its polyline); where it
// lies more than 1.2 ε away,
// the sizing field around the edge (on the input's faces nearest its midpoint and its two ends)
// falls to l · sqrt(1.2 ε / d), d the distance (a chord's deviation grows as its length squared),
// and is graded again (sizing.hpp). The curvature-driven target is a prediction; this measures
// the error where the prediction was wrong (tight ridges, hooves, creases of a coarse input) and
// only ever lowers the target, so it cannot make splits and collapses cycle. With it, no
// collapse may leave a feature chord more than 1.2 ε from its polyline either.
// Termination: the split sweep visits a finite list of edges (at most 8 sweeps), each collapse
// removes a vertex, each flip strictly lowers the integer Σ (valence − target)², the quality pass
// (below) only performs operations that remove a vertex or strictly raise the smallest angle of
// the faces they touch, and the iterations stop at the cap or as soon as STEP 0 changes nothing
// and the relative change of Var(A) (eq. 2.49) is below `tolerance` — the §2.2.2 test, whose
// printed "While ΔVar(A) < 1e-6" is read as "until" (docs/thesis-readings.md "Remeshing").
//
// Quality pass (after the iterations, Adaptive and Uniform): faces with an angle below
// `quality_angle_deg` are improved by flipping the edge opposite a large angle, collapsing one of
// their edges (shortest first; an edge up to twice its target may result), moving a free vertex
// to the centroid of its ring (or the mean of the apexes that make its faces equilateral), or
// sliding a feature vertex along its polyline between its feature neighbours; each accepted only
// if it raises the smallest angle of the affected faces. Then (`valence_pass`) two rounds of
// valence flips that keep every angle of the two faces above min(its old value, 23.5°), each
// followed by the vertex moves alone, and a last quality pass on the faces below 25°: the
// quality flips trade valence 6 for angles, and these rounds win most of it back. Every operation
// there removes a vertex, strictly lowers Σ (valence − target)², or strictly raises the smallest
// angle of the faces it touches, and every round count is capped, so the passes end.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "fires/geometry/mesh.hpp"
#include "fires/geometry/remesh/regularization.hpp"

namespace fires::geometry {

enum class RemeshMethod { Adaptive, Uniform, AR, LF };
/// "adaptive" | "uniform" | "ar" | "lf"; throws std::invalid_argument otherwise.
RemeshMethod parse_remesh_method(const std::string& name);
const char* to_string(RemeshMethod m);

struct RemeshOptions {
  RemeshMethod method = RemeshMethod::Adaptive;
  int iterations = 0;  ///< 0: 10 for Adaptive/Uniform, 20 for AR/LF
  // How fine (at most one of the three; none: `error_fraction` of the bounding-box diagonal):
  /// Uniform: the target; Adaptive: as many vertices as a uniform mesh of this edge length,
  /// distributed by curvature.
  double edge_length = 0;
  std::size_t vertices = 0;         ///< the vertex budget (predicted from the sizing field)
  double error = 0;                 ///< Adaptive: ε, the approximation bound (mesh units); Uniform: l(κ95, ε)
  double error_fraction = 1e-3;     ///< default ε as a fraction of the bounding-box diagonal
  double min_length_factor = 1.0;   ///< l_min = factor · ε
  double max_length_factor = 50.0;  ///< l_max = factor · ε
  double gradation = 0.3;           ///< sizing.hpp
  double feature_angle_deg = 44.0;  ///< dihedral angle of a sharp edge (features.hpp)
  /// Negative (default): only the corners of the feature polylines are fixed, the other feature
  /// vertices slide along the input's polylines. ≥ 0: also pin the polyline vertices a
  /// Douglas–Peucker simplification at this fraction of the diagonal keeps (features.hpp), so
  /// that the output's feature edges stay within it of the input's polylines too.
  double pin_tolerance_fraction = -1.0;
  /// AR/LF parameters (`method` and `iterations` are set by the remesher). In the STEP 0 loop AR
  /// uses the umbrella weights (ArWeights::Uniform): with the cotangent weights of eq. 1.18 its
  /// tangential part vanishes wherever the sigmoid weights are equal, and the triangles it leaves
  /// are worse (docs/thesis-readings.md "Remeshing").
  RegularizationOptions regularization = [] {
    RegularizationOptions r;
    r.weights = ArWeights::Uniform;
    return r;
  }();
  double flip_normal_deg = 45.0;  ///< largest angle between the face normals at a flipped edge
  double tolerance = 1e-6;        ///< relative ΔVar(A) of the stop test
  bool quality_pass = true;
  double quality_angle_deg = 30.0;
  bool valence_pass = true;  ///< the valence rounds after the quality pass (see above)
  bool chord_check = true;   ///< Adaptive: the chord check (see above)
  std::function<void(const std::string& stage, int done, int total)> progress;
  /// Called with the working mesh (compact) after every pass: "split", "collapse", "flip",
  /// "relax", "quality". For viewers that show the progress, and for tests.
  std::function<void(const std::string& pass, const TriMesh& mesh)> observer;
  /// Asked at every pass boundary (after the feature detection and sizing, after each split,
  /// collapse, flip and relax pass, before each quality round; AR/LF: after each iteration).
  /// True stops the run there: the mesh is the last finished pass's (compact, manifold, no
  /// flipped face), the report says "cancelled". For interactive callers (meshviz's Cancel).
  std::function<bool()> cancel;
};

struct RemeshIteration {
  std::size_t splits = 0, collapses = 0, flips = 0, vertices = 0;
  double area_variance = 0;  ///< Var(A), eq. 2.49, after the iteration
};

struct RemeshReport {
  RemeshMethod method = RemeshMethod::Adaptive;
  int iterations = 0;
  bool converged = false;                            ///< stopped by the test, not the cap
  bool cancelled = false;                            ///< stopped by RemeshOptions::cancel
  std::string stop;                                  ///< "converged" | "iteration cap" | "cancelled"
  double error = 0, min_length = 0, max_length = 0;  ///< the sizing actually used (mesh units)
  double predicted_vertices = 0;
  std::size_t sharp_edges = 0, boundary_edges = 0, corners = 0, pinned = 0;
  std::vector<RemeshIteration> history;
  std::size_t quality_flips = 0, quality_collapses = 0, quality_moves = 0;
  std::size_t valence_flips = 0;      ///< flips of the valence rounds after the quality pass
  std::size_t reverted_vertices = 0;  ///< moves put back because a face would flip
  double seconds = 0;
};

/// Remeshes a compact, manifold triangle mesh in place (the result is compact too). Throws
/// std::invalid_argument for a mesh without faces, a non-compact mesh, more than one size
/// option, or invalid values; SolverError if an AR area solve fails.
RemeshReport remesh(TriMesh& mesh, const RemeshOptions& options = {});

}  // namespace fires::geometry
