// INTERIM: a cotangent mean-curvature magnitude so the CLI can run before the geometry core
// (issue 6) lands its mean curvature; replaced by it on merge. Not part of the library.
#pragma once
#include <vector>

#include "fires/geometry/mesh.hpp"

namespace fires::simplify_cli {
std::vector<double> interim_mean_curvature(const fires::geometry::TriMesh& mesh);
}
