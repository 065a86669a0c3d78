// fires/geometry/reconstruction/quad_laplacian.hpp — the cotangent Laplacian, vertex areas,
// normals and mean curvature (eqs. 1.18, 1.19, 1.28) on a mesh of quads and triangles.
//
// The thesis computes curvature normals on the quad meshes of §6.4 "with a local triangulation
// suitably built around the vertex itself" (§6.4.1). Ours (docs/thesis-readings.md,
// "Reconstruction"): each quad (a, b, c, d) is split by its Delaunay diagonal — a-c when the
// angles at b and d sum to less than those at a and c, else b-d — blended linearly between the two
// splits within ±10° of a tie (a rectangle gets both with weight ½), so the operator is continuous
// in the positions; QuadTriangulation::BothDiagonals always weighs both splits ½. A triangle is
// itself. Every quad is triangulated once for all its vertices, so L̄ is symmetric and, as a
// positive sum of triangle stiffness matrices, negative semi-definite.
//
//   L̄_ij = Σ over the triangles containing edge ij of (weight · cot of the angle opposite ij)
//   (eq. 1.18, the guarded cotangents of laplacian.hpp), L̄_ii = −Σ_j L̄_ij;
//   A_i = the circumcentric (Voronoi) dual area of i over the same weighted triangles, or Meyer's
//   mixed area where the circumcentric one is less than half of it (obtuse neighbourhoods); on
//   meshes inscribed in a sphere the circumcentric area makes the cotangent H exact (0.1 % on the
//   16n octant meshes, where Meyer's obtuse rule is 37 % off at valence-3 vertices);
//   L = D L̄ with D_ii = 1/(2A_i) (eq. 1.19), so L X ≈ Δ_M X = −H⃗ (eq. 1.28);
//   N_i is the unit sum of the incident faces' area vectors (a quad's is ½ (c − a) × (d − b));
//   H_i = −(L X)_i · N_i (H = κ1 + κ2: a sphere of radius R has H = 2/R with outward faces).
//
// The sparsity pattern depends on the faces only (both diagonals of every quad) and is built
// once; assemble() refills the values for new positions, so the factorisations of systems built
// from L̄ keep their symbolic analysis (LinearSolver::compute_same_pattern).
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "fires/geometry/coordinates.hpp"
#include "fires/geometry/reconstruction/control_mesh.hpp"

namespace fires::geometry {

enum class QuadTriangulation { Delaunay, BothDiagonals };

class QuadLaplacian {
 public:
  /// The faces of `topology` (3 or 4 corners each; its points are not used). Throws
  /// std::invalid_argument for a face of another size or an index out of range.
  explicit QuadLaplacian(const ControlMesh& topology, QuadTriangulation mode = QuadTriangulation::Delaunay);

  /// Recomputes L̄, the areas and the normals for `points` (one row per vertex). Never produces
  /// non-finite values: degenerate faces give zero weights, areas are floored at 1e-12 × the mean.
  void assemble(const Coordinates& points);

  /// L̄ (compressed, sorted, the same pattern after every assemble()).
  const SparseMatrix& Lbar() const { return lbar_; }
  /// A_i (mixed Voronoi).
  const Eigen::VectorXd& areas() const { return area_; }
  /// Unit vertex normals (area-weighted face normals; (0, 0, 1) where undefined).
  const Coordinates& normals() const { return normal_; }
  /// (L X)_i = (L̄ X)_i / (2 A_i) for the positions of the last assemble().
  Coordinates laplace_beltrami(const Coordinates& points) const;
  /// H_i = −(L X)_i · N_i for the positions of the last assemble().
  Eigen::VectorXd mean_curvature(const Coordinates& points) const;
  /// Boundary vertices (on an edge used by one face), for which L̄'s row is one-sided and H is not a
  /// curvature.
  const std::vector<char>& boundary() const { return boundary_; }
  int size() const { return static_cast<int>(area_.size()); }

 private:
  // Triangle v[0..2], assembled once for its three rows: L̄_rj += w cot k, L̄_rk += w cot j, L̄_rr −=
  // both, A_r += w · (r's area). A quad's triangles carry the quad and the diagonal they belong to;
  // their weight is set per assemble(). slot[r][c] indexes lbar_'s value array at (v[r], v[c]).
  struct Triangle {
    int v[3];
    double weight;
    int quad, diagonal;
    int slot[3][3];
  };
  std::vector<std::array<int, 4>> quads_;
  std::vector<double> quad_weight_;  // weight of diagonal a-c
  std::vector<Triangle> triangles_;
  QuadTriangulation mode_;
  std::vector<std::vector<int>> faces_;
  SparseMatrix lbar_;
  Eigen::VectorXd area_, voronoi_;
  Coordinates normal_;
  std::vector<char> boundary_;
};

/// H_i = −(L X)_i · N_i of the mesh's own points with the same discretisation as QuadLaplacian,
/// computed directly (no sparse matrix: for one evaluation on a large surface); 0 at boundary
/// vertices (one-sided rows), which `boundary` receives when given. Throws std::invalid_argument for
/// faces other than triangles and quads.
Eigen::VectorXd quad_mean_curvature(const ControlMesh& mesh, QuadTriangulation mode = QuadTriangulation::Delaunay,
                                    std::vector<char>* boundary = nullptr);

/// Rows of `points` as an n × 3 matrix and back.
Coordinates to_coordinates(const std::vector<Vec3>& points);
std::vector<Vec3> to_points(const Coordinates& x);

}  // namespace fires::geometry
