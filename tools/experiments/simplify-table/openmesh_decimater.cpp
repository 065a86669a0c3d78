// Peer for the simplify-table experiment (not project logic): OpenMesh 9's own incremental
// decimater, DecimaterT + ModQuadricT, used the way its documentation shows.
//   simplify-peer-openmesh IN OUT TARGET_FACES
// Built as build/bin/simplify-peer-openmesh with the project's (Release) flags.
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>
#include <cstdio>
#include <cstdlib>

using Mesh = OpenMesh::TriMesh_ArrayKernelT<>;

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: simplify-peer-openmesh IN OUT TARGET_FACES\n");
    return 2;
  }
  Mesh mesh;
  if (!OpenMesh::IO::read_mesh(mesh, argv[1])) {
    std::fprintf(stderr, "simplify-peer-openmesh: cannot read %s\n", argv[1]);
    return 2;
  }
  const long target = std::atol(argv[3]);
  OpenMesh::Decimater::DecimaterT<Mesh> decimater(mesh);
  OpenMesh::Decimater::ModQuadricT<Mesh>::Handle quadric;
  decimater.add(quadric);
  decimater.module(quadric).unset_max_err();
  if (!decimater.initialize()) {
    std::fprintf(stderr, "simplify-peer-openmesh: initialisation failed\n");
    return 1;
  }
  decimater.decimate_to_faces(0, static_cast<size_t>(target));
  mesh.garbage_collection();
  if (!OpenMesh::IO::write_mesh(mesh, argv[2], OpenMesh::IO::Options(), 10)) {
    std::fprintf(stderr, "simplify-peer-openmesh: cannot write %s\n", argv[2]);
    return 1;
  }
  std::printf("faces=%zu vertices=%zu\n", mesh.n_faces(), mesh.n_vertices());
  return 0;
}
