// fires/geometry/reconstruction/validation.hpp — the synthetic validation of thesis §7.2: a coarse
// cage is refined k times by Catmull–Clark into a fine mesh, the fine mesh's images of the cage
// edges become the polylines, and the reconstruction from (cage topology + polylines) is compared
// with the fine mesh.
#pragma once

#include <string>
#include <vector>

#include "fires/geometry/reconstruction/example_networks.hpp"
#include "fires/geometry/reconstruction/reconstruct.hpp"

namespace fires::geometry {

struct ValidationRow {
  std::string label;  ///< e.g. "V1 NULISSmod"
  std::string method, subdivision;
  int surface_faces = 0;
  /// One-sided vertex-to-surface distances, both ways, as fractions of the fine mesh's bounding-box
  /// diagonal.
  double surface_to_fine_mean = 0, surface_to_fine_max = 0;
  double fine_to_surface_mean = 0, fine_to_surface_max = 0;
  double seconds = 0;  ///< the reconstruction alone
  double mean() const { return std::max(surface_to_fine_mean, fine_to_surface_mean); }
  double max() const { return std::max(surface_to_fine_max, fine_to_surface_max); }
};

/// Reconstructs `input.network` with `options` and measures it against `input.fine`.
ValidationRow validate_reconstruction(const SyntheticNetwork& input, const ReconstructionOptions& options,
                                      const std::string& label);

/// The four rows of the §7.2 table — V1 CC, V1 NULISS, V1 NULISSmod (basic refinement S as the
/// options say, then `steps` subdivision steps) and V2 (the default pipeline with `steps` steps).
std::vector<ValidationRow> validation_table(const SyntheticNetwork& input, int steps = 2,
                                            const ReconstructionOptions& base = {});

/// The floor of the measure: the coarse cage's own Catmull–Clark limit surface — the smooth
/// surface the fine mesh is a level-k control mesh of — at k + 2 levels with every vertex projected
/// to the limit, measured against the fine mesh like a reconstruction. The fine mesh's facets are
/// chords of that surface and its vertices lie off it (a control mesh is not on its limit), so no
/// smooth surface, the true one included, scores much below this row; on the unit cube at k = 3 it
/// is above the mean target (tools/experiments/recon-table/README.md). Throws
/// std::invalid_argument when the cage is not all quads (the projection needs them).
ValidationRow limit_surface_row(const SyntheticNetwork& input);

/// The cube [−1, 1]³ as 8 vertices and 6 quads (the first case of the table).
ControlMesh unit_cube_cage();

}  // namespace fires::geometry
