// fires/geometry/reconstruction/reconstruct.hpp — the whole reconstruction of thesis Fig. 3.2:
// polyline mesh → Base Mesh → Refined Mesh → smooth surface, for FIRES V1 (§6.1–6.3) and V2
// (§6.4).
//
//   V1: triquadrification with Coons-sampled new polylines (triquadrification.hpp), S basic
//       refinement steps (basic_refinement.hpp; S = 2, 3 for dense curves), then the subdivision.
//   V2: the network's faces as they are (or triquadrified with straight new polylines),
//       split_levels generalized Catmull–Clark splits with flat positions (3: 16n quads per
//       n-gon), surface diffusion with the drawn curves' vertices as X̄₀ (surface_diffusion.hpp),
//       then the subdivision.
//   Subdivision (SubdivisionPlan), on the Refined Mesh with the curves' sharpness as creases:
//       cc         Catmull–Clark through OpenSubdiv (approximating: shrinks towards the inside);
//       cc-interp  control points solved so that the Catmull–Clark limit surface passes through
//                  the Refined Mesh's vertices, then the steps, then the last level moved onto the
//                  limit surface (interpolating; the default: it keeps V2's accuracy);
//       nuliss, nulissmod  interpolatory subdivision (nuliss.hpp);
//       hybrid:K+M K NULISSmod steps then M Catmull–Clark steps (Fig. 7.3 used 1 + 2).
#pragma once

#include <string>
#include <vector>

#include "fires/geometry/polyline_mesh.hpp"
#include "fires/geometry/reconstruction/control_mesh.hpp"
#include "fires/geometry/reconstruction/refined_mesh.hpp"
#include "fires/geometry/reconstruction/surface_diffusion.hpp"

namespace fires::geometry {

enum class ReconstructionMethod { V1, V2 };
/// "v1" | "v2"; throws std::invalid_argument otherwise.
ReconstructionMethod parse_reconstruction_method(const std::string& name);
const char* to_string(ReconstructionMethod method);

enum class SubdivisionScheme { CatmullClark, InterpolatingCatmullClark, Nuliss, NulissMod, Hybrid };

struct SubdivisionPlan {
  SubdivisionScheme scheme = SubdivisionScheme::InterpolatingCatmullClark;
  int steps = 2;         ///< steps of the scheme (Hybrid: the Catmull–Clark steps M)
  int nuliss_steps = 0;  ///< Hybrid: the NULISSmod steps K done first
};
/// "cc" | "cc-interp" | "nuliss" | "nulissmod" | "hybrid:K+M" (K, M ≥ 0); `steps` (≥ 0) is used
/// unless the text is a hybrid. Throws std::invalid_argument with one sentence otherwise.
SubdivisionPlan parse_subdivision(const std::string& text, int steps = 2);
/// The text parse_subdivision reads back ("hybrid:1+2", "cc-interp", ...).
std::string to_string(const SubdivisionPlan& plan);

/// Where the per-vertex mean curvature of the surface comes from.
enum class CurvatureSource {
  /// H of the Refined Mesh (quad_laplacian.hpp), refined with the positions by the Catmull–Clark
  /// schemes (a NULISS or hybrid plan computes it on the surface instead). About a tenth of the
  /// cost of the exact evaluation on the subdivided surface, and smooth; for colouring.
  Interpolated,
  /// quad_mean_curvature of the final surface.
  Surface,
};

struct ReconstructionOptions {
  ReconstructionMethod method = ReconstructionMethod::V2;
  CurvatureSource curvature = CurvatureSource::Interpolated;
  SubdivisionPlan subdivision;
  /// V1: basic refinement steps S; −1 = automatic_basic_refinement_steps (2, or 3 for dense curves).
  int basic_refinement_steps = -1;
  /// V2: generalized Catmull–Clark splits before the flow (3: 16n quads per n-sided face).
  int split_levels = 3;
  /// V2: triquadrify first (straight new polylines, §6.4.2) instead of splitting n-gons directly.
  bool v2_triquadrify = false;
  SurfaceDiffusionOptions diffusion;
  double tangent_fraction = 0.1;  ///< internal angles (Q′, degenerate triangle corner)
};

struct ReconstructionStats {
  double seconds = 0;              ///< whole reconstruction
  double seconds_base = 0;         ///< triquadrification / copy
  double seconds_refinement = 0;   ///< basic refinement or splits + flow
  double seconds_subdivision = 0;  ///< subdivision and curvature
  int base_faces = 0, refined_faces = 0, basic_refinement_steps = 0;
  SurfaceDiffusionReport diffusion;  ///< V2 only
};

struct Reconstruction {
  RefinedMesh base;     ///< the Base Mesh
  RefinedMesh refined;  ///< the Refined Mesh (V2: after the flow)
  ControlMesh surface;  ///< the final surface (quads; creases along sharp curves)
  /// H per surface vertex (1/length, κ1 + κ2); at boundary vertices, whose one-sided stencil has no
  /// curvature, the mean of their interior face neighbours.
  std::vector<double> mean_curvature;
  ReconstructionStats stats;
};

/// Throws MeshInputError (one sentence) when the network cannot be reconstructed: it fails
/// validate(), or it has no face.
void check_network(const PolylineMesh& network);

/// What repeated reconstructions reuse: V2's sparsity patterns and symbolic analyses, kept while
/// the Refined Mesh's faces stay the same (an edit that reshapes curves without changing the
/// topology). A node rebuilding after every edit holds one.
struct ReconstructionCache {
  SurfaceDiffusionWorkspace diffusion;
};

/// Reconstructs the surface of a network. Throws MeshInputError (one sentence) for a network that
/// is invalid or has no face, std::invalid_argument for bad options, SolverError when the V2 flow
/// or the interpolating cage cannot be solved. With a `cache` the result is the same, faster when
/// the topology did not change since the cache's last use.
Reconstruction reconstruct(const PolylineMesh& network, const ReconstructionOptions& options = {},
                           ReconstructionCache* cache = nullptr);

/// Runs only the subdivision part on a Refined Mesh (all quads unless the plan is plain cc).
/// `values` (one per Refined Mesh vertex), when given, are refined with the positions by the cc and
/// cc-interp schemes and replaced by one value per surface vertex; the NULISS and hybrid schemes
/// clear them (they carry positions only).
ControlMesh subdivide(const RefinedMesh& refined, const SubdivisionPlan& plan, std::vector<double>* values = nullptr);

struct CurveDistance {
  double max = 0, mean = 0;
  std::size_t points = 0;
};
/// Distance from every point of every drawn curve's polyline (network edges of kind kDrawn) to the
/// surface (its quads split into triangles). Throws std::invalid_argument for a surface without
/// faces.
CurveDistance curve_distance(const PolylineMesh& network, const ControlMesh& surface);

}  // namespace fires::geometry
