// fires/mesh_codec/surface_mesh_codec.hpp — geometry::ControlMesh (a reconstructed surface) <->
// msgs::SurfaceMesh.
//
// Lossless for all-quad and all-triangle surfaces: positions as doubles, faces in order, the
// per-vertex mean curvature (as float `quality`), sharp edges (crease pairs, sharpness not kept:
// a sharp edge comes back with OpenSubdiv's infinite sharpness 10), method and subdivision.
// Normals are computed on encoding (area-weighted face normals) and ignored on decoding.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fires/geometry/reconstruction/control_mesh.hpp"
#include "fires/mesh_codec/polyline_mesh_codec.hpp"
#include "fires/msgs/messages.hpp"

namespace fires::mesh_codec {

struct Surface {
  geometry::ControlMesh mesh;
  std::vector<double> mean_curvature;  ///< per vertex, or empty
  std::uint64_t revision = 0, source_revision = 0;
  std::string method, subdivision;
};

/// The message of a surface. `surface.mean_curvature` must be empty or one value per vertex
/// (std::invalid_argument otherwise).
msgs::SurfaceMeshT to_message(const Surface& surface);
flatbuffers::Offset<msgs::SurfaceMesh> build_message(flatbuffers::FlatBufferBuilder& builder, const Surface& surface);

/// The surface of a message. Throws CodecError (one sentence) for a triangle or quad list whose
/// length is not a multiple of 3 or 4, an index out of range, a quality list of the wrong length,
/// or sharp edges that are not an even number of valid indices.
Surface surface_from_message(const msgs::SurfaceMeshT& message);
Surface surface_from_message(const msgs::SurfaceMesh& message);

}  // namespace fires::mesh_codec
