// fires/geometry/reconstruction/control_mesh.hpp — a subdivision cage: polygons with sharp
// edges and corners (thesis §6.3, §6.4; the Base, Refined and subdivided meshes of Fig. 3.2).
//
// Faces are stored flat (CSR: face f is face_vertices[face_offsets[f] .. face_offsets[f+1]]),
// which is what OpenSubdiv's Far::TopologyDescriptor reads without a copy. Sharpness is on
// OpenSubdiv's scale: 0 smooth, values in (0, 10) semi-sharp (sharp for that many subdivision
// levels), 10 (kInfinitelySharp) and above infinitely sharp. sharpness.hpp maps the user's curve
// sharpness 0..1 onto it.
#pragma once

#include <initializer_list>
#include <span>
#include <string>
#include <vector>

#include "fires/geometry/mesh.hpp"
#include "fires/geometry/mesh_io.hpp"

namespace fires::geometry {

/// OpenSubdiv's Sdc::Crease::SHARPNESS_INFINITE.
inline constexpr double kInfinitelySharp = 10.0;

struct ControlMesh {
  std::vector<Vec3> points;
  std::vector<int> face_offsets{0};  ///< size num_faces() + 1
  std::vector<int> face_vertices;    ///< counter-clockwise (outward normal) vertex loops

  struct Crease {
    int a = 0, b = 0;  ///< the edge's end vertices (either order)
    double sharpness = kInfinitelySharp;
  };
  std::vector<Crease> creases;
  struct Corner {
    int vertex = 0;
    double sharpness = kInfinitelySharp;
  };
  std::vector<Corner> corners;

  int num_vertices() const { return static_cast<int>(points.size()); }
  int num_faces() const { return static_cast<int>(face_offsets.size()) - 1; }
  int face_size(int f) const { return face_offsets[f + 1] - face_offsets[f]; }
  std::span<const int> face(int f) const {
    return {face_vertices.data() + face_offsets[f], static_cast<std::size_t>(face_size(f))};
  }
  void add_face(std::span<const int> loop);
  void add_face(std::initializer_list<int> loop) { add_face(std::span<const int>(loop.begin(), loop.size())); }
  /// True when every face has four corners.
  bool all_quads() const;
};

/// Throws MeshInputError naming `what` when the cage is unusable: no faces, a face with fewer
/// than 3 corners, an index out of range or repeated within a face, a non-finite point, a crease
/// that is not an edge of some face, a negative or non-finite sharpness, an edge shared by more
/// than two faces or traversed twice in the same direction (non-manifold or inconsistently
/// oriented), or a vertex used by no face.
void check_control_mesh(const ControlMesh& mesh, const std::string& what = "control mesh");

/// The cage as a polygon soup (faces as they are) — for mesh_io / mesh_validation.
PolygonSoup to_polygon_soup(const ControlMesh& mesh);
/// A cage from a polygon soup (no creases). Indices are taken as they are; check afterwards.
ControlMesh from_polygon_soup(const PolygonSoup& soup);
/// OpenMesh polygon mesh (quads stay quads). Throws MeshInputError for a cage OpenMesh rejects.
PolyMesh to_polymesh(const ControlMesh& mesh);
/// Triangle mesh: every face fanned around its first corner (quads split along corner 0–2),
/// vertex i = point i. For distances and the curvature operators.
TriMesh to_trimesh(const ControlMesh& mesh);

/// Every undirected edge once, as (min, max) pairs in order of first appearance.
std::vector<std::pair<int, int>> control_mesh_edges(const ControlMesh& mesh);

/// Topology summary of a cage as a surface.
struct SurfaceTopology {
  long euler_characteristic = 0;  ///< V − E + F
  int boundary_loops = 0;
  int components = 0;
  bool manifold = false;  ///< every edge in ≤ 2 faces, consistently oriented, every vertex one fan
  long genus = -1;        ///< Σ over components (2 − χ − b)/2; −1 when not manifold
};
SurfaceTopology surface_topology(const ControlMesh& mesh);

}  // namespace fires::geometry
