// fires/geometry/mesh.hpp — the mesh types every geometry algorithm works on.
//
// OpenMesh array-kernel meshes in double precision with status (for deletion and
// garbage collection), vertex/face normals and previous-halfedge links. Algorithms are free
// functions taking these types (pmp-library style), each in its own header.
#pragma once

#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

namespace fires::geometry {

struct MeshTraits : public OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
  VertexAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::Normal);
  FaceAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::Normal);
  EdgeAttributes(OpenMesh::Attributes::Status);
  HalfedgeAttributes(OpenMesh::Attributes::PrevHalfedge);
};

/// Triangle mesh: the working type of smoothing, remeshing, simplification, reconstruction.
using TriMesh = OpenMesh::TriMesh_ArrayKernelT<MeshTraits>;
/// General polygon mesh: input of polygon files, quad meshes of the reconstruction.
using PolyMesh = OpenMesh::PolyMesh_ArrayKernelT<MeshTraits>;

using Vec3 = OpenMesh::Vec3d;

}  // namespace fires::geometry
