// fires/geometry/polyline_mesh_io.hpp — the polyline mesh as JSON (lossless, the network part of
// an ISS session file) and as an OBJ file of its curves (for MeshLab / Blender; lossy).
#pragma once

#include <stdexcept>
#include <string>

#include "fires/geometry/polyline_mesh.hpp"

namespace fires::geometry {

/// A text that does not describe a valid polyline mesh (one sentence naming the problem).
class PolylineMeshFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// OBJ text of the network's curves: a `v` line per network vertex (in vertex order, so OBJ
/// index i+1 is vertex i), then the interior points of each polyline; one `l` polyline per edge,
/// smooth curves (sharpness < 0.5) in group `smooth_curves`, sharp ones in group `sharp_curves`.
/// Comments name each polyline's curve id and sharpness. Coordinates with 17 significant digits.
std::string polyline_mesh_obj(const PolylineMesh& mesh);
/// Writes polyline_mesh_obj() to `path` through a temporary file renamed over it (no partial
/// file on failure). Throws PolylineMeshFormatError naming the path when it cannot be written.
void write_polyline_mesh_obj(const PolylineMesh& mesh, const std::string& path);

/// Writes `text` to `path` atomically (temporary file in the same folder, flushed, renamed).
/// Throws PolylineMeshFormatError naming the path on failure; an existing file is left alone.
void write_text_atomically(const std::string& path, const std::string& text);

}  // namespace fires::geometry
