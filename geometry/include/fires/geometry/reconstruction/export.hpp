// fires/geometry/reconstruction/export.hpp — files out of (and into) the reconstruction.
//
//   the surface:      OBJ, OFF or PLY by extension, polygons as they are (quads stay quads);
//                     PLY is binary little-endian with double coordinates and, when given, a float
//                     vertex property "quality" (the mean curvature; MeshLab shows it as vertex
//                     quality).
//   the control mesh: OBJ with OpenSubdiv's tags — `t crease 2/1/0 a b s` per sharp edge and
//                     `t corner 1/1/0 v s` per corner (0-based vertex indices, OpenSubdiv
//                     sharpness 0..10), `t interpolateboundary 1/0/0 1` (edges and corners), the
//                     form OpenSubdiv's own tools and shape files read. Blender's OBJ importer
//                     ignores `t` lines: a Blender user imports the final surface instead, or the
//                     control mesh plus a Subdivision Surface modifier with Edge Crease set to
//                     sharpness/10 on the edges the `t crease` lines list.
//   the curve network: OBJ polylines (polyline_mesh_io.hpp's export of the ISS tools).
//   the network input of §7.2 (and of fires-reconstruct): the same curve OBJ plus one `f` line
//                     per face over the network vertices (a coarse control mesh with one polyline
//                     per coarse edge). See read_network_obj.
// Every writer goes through a temporary file renamed over the target: a failed write leaves no
// partial file.
#pragma once

#include <string>
#include <vector>

#include "fires/geometry/polyline_mesh.hpp"
#include "fires/geometry/reconstruction/control_mesh.hpp"

namespace fires::geometry {

/// Writes the surface; `quality` (one finite value per vertex, or empty) goes into PLY files only.
/// Throws MeshInputError for an unsupported extension (.obj .off .ply), a missing folder or a failed
/// write, std::invalid_argument for a quality of the wrong size or non-finite values.
void write_surface(const ControlMesh& surface, const std::string& path, const std::vector<double>& quality = {});

/// The control mesh as OBJ text with OpenSubdiv tags (see above).
std::string control_mesh_obj(const ControlMesh& mesh);
/// Writes control_mesh_obj atomically. Throws MeshInputError on failure.
void write_control_mesh_obj(const ControlMesh& mesh, const std::string& path);
/// Reads an OBJ control mesh: `v`, `f` (any polygon; `a/b/c` forms take the first index; negative
/// indices count from the end), `t crease`, `t corner`. Throws MeshInputError naming the file and
/// the line for anything malformed, and when check_control_mesh rejects the result.
ControlMesh read_control_mesh_obj(const std::string& path);

/// The network input form: `v` lines (network vertices and polyline points), `l` lines (one
/// polyline per network edge, from one network vertex to the other; in group `sharp_curves` the
/// curve is sharp, sharpness 1), `f` lines (the faces, over network vertices), optionally `t
/// crease` tags (sharpness/10 becomes the curve sharpness of that edge). Network vertices are the
/// vertices `f` lines use; a face side without an `l` line gets a straight polyline. Throws
/// MeshInputError (one sentence naming the file and what is wrong) for a malformed file, an `l`
/// line that does not join two corners of one face side, or an invalid network.
PolylineMesh read_network_obj(const std::string& path);
/// The network as that input form (curve OBJ with `f` lines). Throws std::invalid_argument when
/// two edges join the same vertices (the form cannot tell them apart).
std::string network_obj(const PolylineMesh& network);

}  // namespace fires::geometry
