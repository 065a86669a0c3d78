// fires/geometry/curvature_map.hpp — per-vertex curvature maps and their false colours (the
// second row of Fig. 2.2), written as PLY vertex quality + colour by mesh_io.hpp.
#pragma once

#include <Eigen/Core>
#include <string>

#include "fires/geometry/curvature.hpp"
#include "fires/geometry/mesh.hpp"

namespace fires::geometry {

enum class CurvatureMapKind {
  Mean,      ///< signed mean curvature H = κ1 + κ2 (eq. 1.26)
  Gaussian,  ///< K = angle deficit / A_i
  Area,      ///< the vertex area A_i itself
};

/// "mean" | "gauss" | "area"; throws std::invalid_argument otherwise.
CurvatureMapKind parse_curvature_map_kind(const std::string& name);

/// The values of the map at every vertex (never non-finite).
Eigen::VectorXd curvature_map_values(const TriMesh& mesh, CurvatureMapKind kind,
                                     MeanCurvatureMethod method = MeanCurvatureMethod::Laplacian);

struct ColorRange {
  double lo = 0, hi = 0;  ///< values mapped to the two ends of the colour scale
};
/// Requests vertex colours on `mesh` and sets them from `values`. Diverging (blue–white–red,
/// white at 0, range ±98th percentile of |v|) for signed curvatures, sequential (white→red,
/// 2nd–98th percentile) otherwise; percentiles keep one spike from washing out the map.
/// Throws std::invalid_argument on a size mismatch.
ColorRange assign_vertex_colors(TriMesh& mesh, const Eigen::VectorXd& values, bool diverging);

}  // namespace fires::geometry
