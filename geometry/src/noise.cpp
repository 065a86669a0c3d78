#include "fires/geometry/noise.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

#include "fires/geometry/curvature.hpp"
#include "fires/geometry/mesh_measures.hpp"

namespace fires::geometry {

double add_noise(TriMesh& mesh, const NoiseOptions& o) {
  if (!(std::abs(o.c1) <= 1.0) || !(std::abs(o.c2) <= 1.0)) {
    throw std::invalid_argument("add_noise: c1 and c2 must lie in [-1, 1] (eq. 2.36)");
  }
  const double e_mean = edge_lengths(mesh).mean;
  if (!(e_mean > 0)) throw std::invalid_argument("add_noise: the mesh has no edges");
  const Coordinates normals = vertex_normals(mesh);
  std::mt19937_64 rng(o.seed);
  // Uniform in [0, 1) from the top 53 bits: identical on every standard library.
  auto uniform = [&]() { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  const double sign1 = o.c1 < 0 ? -1.0 : 1.0;
  for (const auto vh : mesh.vertices()) {
    const int i = vh.idx();
    const double s1 = sign1 * uniform() * std::abs(o.c1) * e_mean;
    // Uniform direction on the unit sphere (Archimedes: z uniform in [−1, 1]).
    const double z = 2.0 * uniform() - 1.0;
    const double phi = 2.0 * M_PI * uniform();
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const Vec3 v(r * std::cos(phi), r * std::sin(phi), z);
    const double s2 = uniform() * std::abs(o.c2) * e_mean;
    const Vec3 n(normals(i, 0), normals(i, 1), normals(i, 2));
    mesh.set_point(vh, mesh.point(vh) + s1 * n + s2 * v);
  }
  mesh.update_normals();
  return e_mean;
}

}  // namespace fires::geometry
