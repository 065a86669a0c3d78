// fires/mesh_codec/polyline_mesh_codec.hpp — geometry::PolylineMesh <-> msgs::PolylineMesh.
//
// Lossless both ways for a mesh whose curve table holds only curves with edges (every tool
// prunes the others): positions and parameters as doubles, the vertex, edge, face and polyline
// order, each face's walking directions, curve ids, sharpness (float in both), curve kinds,
// corner flags and the next curve id.
//
// Layout of the message: `vertices` holds the network vertices first (network_vertices =
// 0 .. V−1), then each polyline's interior points in edge order; Polyline i is edge i, its
// `vertices` start and end at its edge's network vertices.
#pragma once

#include <cstdint>
#include <stdexcept>

#include "fires/geometry/polyline_mesh.hpp"
#include "fires/msgs/messages.hpp"

namespace fires::mesh_codec {

/// A message that does not describe a valid polyline mesh; the text is one sentence naming the
/// element and the problem.
class CodecError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The message (object API) of `mesh` at `revision`.
msgs::PolylineMeshT to_message(const geometry::PolylineMesh& mesh, std::uint64_t revision);

/// The same, built directly into `builder` (call builder.Finish(offset) or publish it).
flatbuffers::Offset<msgs::PolylineMesh> build_message(flatbuffers::FlatBufferBuilder& builder,
                                                      const geometry::PolylineMesh& mesh, std::uint64_t revision);

/// The mesh of a message. Throws CodecError for an index out of range, a polyline that does not
/// start and end at network vertices, a parameter list of the wrong length, curves with the same
/// id but different sharpness or kind, or a result that fails PolylineMesh::validate() (the
/// violated invariant is named).
geometry::PolylineMesh from_message(const msgs::PolylineMeshT& message);
geometry::PolylineMesh from_message(const msgs::PolylineMesh& message);

}  // namespace fires::mesh_codec
