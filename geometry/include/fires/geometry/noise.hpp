// fires/geometry/noise.hpp — the perturbation of eq. 2.36 used by the fairing experiments.
//
// Reading fixed in docs/thesis-readings.md ("Noise"): each vertex i moves by E_i = s1·N_i + s2·v_i where N_i is the
// unit (area-weighted) vertex normal of the unperturbed mesh, s1 is uniform in [0, |c1|·ē] with
// the sign of c1, v_i is a uniformly random unit direction and s2 is uniform in [0, |c2|·ē];
// ē is the mean edge length ("/ē" in the thesis is read as scaling by ē). The random stream is a
// fixed-seed mt19937_64 with our own uniform mapping, so a seed gives the same mesh on every
// platform.
#pragma once

#include <cstdint>

#include "fires/geometry/mesh.hpp"

namespace fires::geometry {

struct NoiseOptions {
  double c1 = 0;           ///< normal component, c1 ∈ [−1, 1]
  double c2 = 0;           ///< random-direction component, c2 ∈ [−1, 1] (only |c2| matters)
  std::uint64_t seed = 1;  ///< fixed seed
};

/// Perturbs every vertex in place (boundary vertices too) and returns ē used.
/// Throws std::invalid_argument when c1 or c2 is outside [−1, 1] or not finite, or the mesh
/// has no edges.
double add_noise(TriMesh& mesh, const NoiseOptions& options);

}  // namespace fires::geometry
