// fires/geometry/mesh_validation.hpp — what is wrong with an input mesh, and an explicit repair.
//
// validate() inspects a polygon soup (mesh_io.hpp) before any half-edge structure exists, so
// every defect is counted, not silently patched the way OpenMesh's importer does (it duplicates
// the vertices of faces it cannot add). Blocking problems make load_trimesh() refuse the file
// with one sentence; repair() fixes them and says what it changed.
//
// Blocking problems: non-finite (NaN/inf) coordinates, faces with out-of-range indices or fewer
// than 3 corners, faces repeating a vertex, duplicate faces, non-manifold edges (> 2 faces),
// inconsistently oriented edges (2 faces traversing the edge in the same direction),
// non-manifold vertices (incident faces forming more than one fan), unused vertices, no faces.
// Warnings only: zero-area faces (the operators are guarded against them), boundaries.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "fires/geometry/mesh.hpp"
#include "fires/geometry/mesh_io.hpp"

namespace fires::geometry {

struct ValidationReport {
  std::size_t vertices = 0;  ///< points in the soup
  std::size_t faces = 0;     ///< faces in the soup
  std::size_t triangles = 0;
  std::size_t polygons = 0;  ///< faces with more than 3 corners
  std::size_t edges = 0;     ///< distinct undirected edges of the valid faces

  std::size_t nonfinite_vertices = 0;
  std::size_t invalid_faces = 0;     ///< out-of-range index or fewer than 3 corners
  std::size_t degenerate_faces = 0;  ///< a vertex repeated within the face
  std::size_t duplicate_faces = 0;   ///< same vertex set as an earlier face
  std::size_t zero_area_faces = 0;   ///< area ≤ 1e-12 · (mean edge length)²
  std::size_t unused_vertices = 0;
  std::size_t non_manifold_edges = 0;
  std::size_t inconsistent_edges = 0;
  std::size_t non_manifold_vertices = 0;

  std::size_t boundary_edges = 0;
  std::size_t boundary_loops = 0;
  std::size_t components = 0;     ///< connected components of the faces
  long euler_characteristic = 0;  ///< V_used − E + F
  /// Sum over components of (2 − χ − b)/2; −1 when the mesh is not an orientable manifold.
  long genus = -1;

  /// Blocking problems as short phrases ("38400 non-manifold edges (shared by more than two faces)").
  std::vector<std::string> problems() const;
  /// Non-blocking observations (zero-area faces, boundaries).
  std::vector<std::string> warnings() const;
  bool ok() const { return problems().empty(); }
  bool closed() const { return boundary_edges == 0; }
  /// Multi-line human-readable report.
  std::string text() const;
};

/// Inspects a soup; never throws for bad content (that is what the report is for).
ValidationReport validate(const PolygonSoup& soup);

struct RepairReport {
  std::size_t removed_invalid_faces = 0;
  std::size_t removed_nonfinite_vertices = 0;  ///< faces touching them are removed too
  std::size_t removed_faces_at_nonfinite = 0;
  std::size_t removed_degenerate_faces = 0;
  std::size_t removed_duplicate_faces = 0;
  std::size_t removed_zero_area_faces = 0;
  std::size_t reoriented_faces = 0;
  std::size_t split_vertices = 0;  ///< extra vertex copies made to separate fans
  std::size_t detached_faces = 0;  ///< faces given their own vertices (last resort)
  std::size_t removed_unused_vertices = 0;
  /// One sentence per change, in the order they were made.
  std::vector<std::string> changes;
  bool changed() const { return !changes.empty(); }
};

/// Repairs a soup in place so that validate() reports no blocking problem (unless no face is
/// left). In order: drops invalid faces and faces on non-finite points, degenerate, duplicate
/// and zero-area faces; makes the orientation consistent per component (majority kept);
/// splits non-manifold vertices and edges by giving each fan its own vertex copy (faces still
/// clashing afterwards are detached); finally drops unused vertices (indices are compacted,
/// order preserved). Never throws for bad content.
RepairReport repair(PolygonSoup& soup);

/// Splits every face with more than 3 corners into a fan of triangles around its first corner
/// (faces with invalid indices are left alone for validate() to report). Returns how many
/// polygons were split. Validate after triangulating: a fan's diagonals can clash with edges.
std::size_t triangulate(PolygonSoup& soup);

/// Builds a triangle mesh from a triangulated soup that has no blocking problem (a polygon
/// soup is triangulated first). Vertex i of the mesh is point i of the soup.
/// Throws MeshInputError naming `what` when the soup has blocking problems.
TriMesh build_trimesh(const PolygonSoup& soup, const std::string& what = "mesh");
/// Same for a polygon mesh (faces kept as they are).
PolyMesh build_polymesh(const PolygonSoup& soup, const std::string& what = "mesh");

/// Removes the points no face refers to, keeping the order of the rest, and renumbers the faces.
/// Such points change nothing about the surface (scans often carry them). Returns how many were
/// removed; removes nothing when a face holds an out-of-range index (validate() reports that).
std::size_t drop_unreferenced_vertices(PolygonSoup& soup);

struct LoadOptions {
  /// Repair blocking problems instead of refusing the file (meshproc --repair).
  bool repair = false;
  /// Drop points that no face refers to before validating (they do not change the surface);
  /// LoadedTriMesh::dropped_unused_vertices says how many. Off: they are a blocking problem.
  bool drop_unused_vertices = true;
};

struct LoadedTriMesh {
  TriMesh mesh;
  ValidationReport input;   ///< the file as read (before triangulation)
  RepairReport repair;      ///< what repair changed (empty without LoadOptions::repair)
  ValidationReport result;  ///< the triangulated (and repaired) soup the mesh was built from
  std::size_t triangulated_polygons = 0;
  std::size_t dropped_unused_vertices = 0;  ///< points no face referred to (LoadOptions)
};

/// Reads, drops unreferenced points (unless told not to), triangulates, validates, optionally
/// repairs and builds a triangle mesh; the mesh has fewer vertices than the file by
/// dropped_unused_vertices.
/// Throws MeshInputError (one sentence naming the file and its problems, suggesting --repair)
/// when the file is unreadable or has blocking problems and repair is off, or when nothing
/// usable remains after repair.
LoadedTriMesh load_trimesh(const std::string& path, const LoadOptions& options = {});

}  // namespace fires::geometry
