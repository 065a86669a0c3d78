// The pmp-library 3.0 side of tools/bench/remeshing: compiled by remeshing_bench.py against a
// pmp build outside the repository (never part of the project's build).
//   pmp_peer IN.off OUT.off FEATURE_ANGLE_DEG MIN MAX ERROR
// adaptive_remeshing(mesh, MIN·d, MAX·d, ERROR·d, 10 iterations, projection on), d the bounding-box
// diagonal; FEATURE_ANGLE_DEG > 0 first marks sharp edges (detect_features). Whole process: read,
// remesh, write. Exit 0 success, 2 bad usage, 1 failure (one sentence on stderr).
#include <pmp/algorithms/features.h>
#include <pmp/algorithms/remeshing.h>
#include <pmp/algorithms/utilities.h>
#include <pmp/io/io.h>
#include <pmp/surface_mesh.h>

#include <cstdlib>
#include <exception>
#include <iostream>

int main(int argc, char** argv) {
  if (argc != 7) {
    std::cerr << "usage: pmp_peer IN.off OUT.off FEATURE_ANGLE_DEG MIN MAX ERROR (lengths as fractions of the "
                 "bounding-box diagonal)\n";
    return 2;
  }
  try {
    pmp::SurfaceMesh mesh;
    pmp::read(mesh, argv[1]);
    const double angle = std::atof(argv[3]);
    if (angle > 0) pmp::detect_features(mesh, static_cast<pmp::Scalar>(angle));
    const double d = pmp::bounds(mesh).size();
    pmp::adaptive_remeshing(mesh, std::atof(argv[4]) * d, std::atof(argv[5]) * d, std::atof(argv[6]) * d, 10, true);
    pmp::write(mesh, argv[2]);
  } catch (const std::exception& e) {
    std::cerr << "pmp_peer: " << argv[1] << ": " << e.what() << "\n";
    return 1;
  }
  return 0;
}
