// fires/geometry/deformation/figure_cases.hpp — the three deformation cases of the thesis's
// Figs. 2.14–2.16 (a bumpy plane, a cylinder, a cube; F red, H green), generated: none of them is
// available as the figures show them. Used by the tests, meshproc's tests and the deform-table
// experiment.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "fires/geometry/mesh.hpp"

namespace fires::geometry {

/// n × n grid on [−size/2, size/2]² lifted by a lattice of bumps_per_side² Gaussian bumps of
/// height `amplitude` and width σ = size / (5·bumps_per_side). Throws std::invalid_argument for
/// n < 3, bumps_per_side < 1 or size ≤ 0.
TriMesh make_bumpy_plane(int n, double size = 2.0, int bumps_per_side = 5, double amplitude = 0.05);

/// Triangulated cylinder of `radius` along z from 0 to `length`: `around` vertices per ring,
/// `along` + 1 rings (alternate rings turned by half a step so the triangles are nearly
/// equilateral), closed by triangulated caps of `cap_rings` concentric rings each when
/// `cap_rings` > 0 (open tube otherwise). Outward orientation. Throws std::invalid_argument for
/// around < 3, along < 1, cap_rings < 0, radius or length ≤ 0.
TriMesh make_cylinder(double radius, double length, int around, int along, int cap_rings = 0);

/// A deformation problem: the mesh, F, H and the handle's transform.
struct DeformationCase {
  std::string name;
  TriMesh mesh;
  std::vector<int> fixed, handle;
  Eigen::Affine3d transform = Eigen::Affine3d::Identity();
  std::string description;  ///< F, H and the transform in words
};

/// Fig. 2.14: bumpy plane (61 × 61), F the outer band |x| or |y| ≥ 0.85, H the central disk of
/// radius 0.2, lifted by 0.4 along z. `resolution` scales the grid (1: 61 × 61).
DeformationCase bumpy_plane_case(double resolution = 1.0);
/// Fig. 2.15: capped cylinder of radius 0.05 and length 2 (16 × 102 rings at resolution 1), F the
/// bottom tenth, H the top tenth, rotated by 90° about y around the pivot that would carry H to
/// the end of a quarter-circle bend of the free part (so an isometric bend exists:
/// pivot (R(1 − π/4), 0, z0 + ℓ/2), ℓ the free length, R = 2ℓ/π, z0 the top of F).
DeformationCase cylinder_case(double resolution = 1.0);
/// Fig. 2.16: the refined cube [−1, 1]³ (make_cube_grid(16) at resolution 1), F the bottom face,
/// H the top face, twisted by 45° about z and lifted by 0.3.
DeformationCase cube_case(double resolution = 1.0);

}  // namespace fires::geometry
