#include "fires/geometry/reconstruction/control_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "fires/geometry/mesh_validation.hpp"

namespace fires::geometry {

void ControlMesh::add_face(std::span<const int> loop) {
  face_vertices.insert(face_vertices.end(), loop.begin(), loop.end());
  face_offsets.push_back(static_cast<int>(face_vertices.size()));
}

bool ControlMesh::all_quads() const {
  for (int f = 0; f < num_faces(); ++f)
    if (face_size(f) != 4) return false;
  return true;
}

namespace {

std::string sentence(const std::string& what, const std::string& problem) { return what + ": " + problem + "."; }

}  // namespace

void check_control_mesh(const ControlMesh& mesh, const std::string& what) {
  if (mesh.face_offsets.empty() || mesh.face_offsets.front() != 0 ||
      mesh.face_offsets.back() != static_cast<int>(mesh.face_vertices.size()))
    throw MeshInputError(sentence(what, "the face offsets do not match the face vertex list"));
  if (mesh.num_faces() == 0) throw MeshInputError(sentence(what, "it has no faces"));
  const int n = mesh.num_vertices();
  for (int i = 0; i < n; ++i) {
    const Vec3& p = mesh.points[i];
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      throw MeshInputError(sentence(what, "vertex " + std::to_string(i) + " is not finite"));
  }
  // Directed edges: each may appear once (two faces traverse a shared edge in opposite directions).
  std::vector<std::pair<int, int>> directed;
  directed.reserve(mesh.face_vertices.size());
  std::vector<char> used(n, 0);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const auto loop = mesh.face(f);
    if (loop.size() < 3)
      throw MeshInputError(sentence(what, "face " + std::to_string(f) + " has fewer than 3 corners"));
    for (std::size_t k = 0; k < loop.size(); ++k) {
      const int v = loop[k];
      if (v < 0 || v >= n)
        throw MeshInputError(sentence(
            what, "face " + std::to_string(f) + " refers to vertex " + std::to_string(v) + ", which does not exist"));
      for (std::size_t j = 0; j < k; ++j)
        if (loop[j] == v)
          throw MeshInputError(sentence(what, "face " + std::to_string(f) + " repeats vertex " + std::to_string(v)));
      used[v] = 1;
      directed.emplace_back(v, loop[(k + 1) % loop.size()]);
    }
  }
  std::sort(directed.begin(), directed.end());
  const auto twice = std::adjacent_find(directed.begin(), directed.end());
  if (twice != directed.end())
    throw MeshInputError(sentence(what, "edge " + std::to_string(twice->first) + "-" + std::to_string(twice->second) +
                                            " is traversed twice in the same direction (a non-manifold or "
                                            "inconsistently oriented edge)"));
  auto has = [&](int a, int b) { return std::binary_search(directed.begin(), directed.end(), std::make_pair(a, b)); };
  for (int i = 0; i < n; ++i)
    if (!used[i]) throw MeshInputError(sentence(what, "vertex " + std::to_string(i) + " belongs to no face"));
  for (const auto& c : mesh.creases) {
    if (!std::isfinite(c.sharpness) || c.sharpness < 0)
      throw MeshInputError(sentence(what, "a crease has a negative or non-finite sharpness"));
    if (c.a < 0 || c.b < 0 || c.a >= n || c.b >= n || (!has(c.a, c.b) && !has(c.b, c.a)))
      throw MeshInputError(
          sentence(what, "crease " + std::to_string(c.a) + "-" + std::to_string(c.b) + " is not an edge of the mesh"));
  }
  for (const auto& c : mesh.corners) {
    if (c.vertex < 0 || c.vertex >= n)
      throw MeshInputError(sentence(what, "corner vertex " + std::to_string(c.vertex) + " does not exist"));
    if (!std::isfinite(c.sharpness) || c.sharpness < 0)
      throw MeshInputError(sentence(what, "a corner has a negative or non-finite sharpness"));
  }
}

PolygonSoup to_polygon_soup(const ControlMesh& mesh) {
  PolygonSoup soup;
  soup.points = mesh.points;
  soup.faces.reserve(mesh.num_faces());
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const auto loop = mesh.face(f);
    soup.faces.emplace_back(loop.begin(), loop.end());
  }
  return soup;
}

ControlMesh from_polygon_soup(const PolygonSoup& soup) {
  ControlMesh mesh;
  mesh.points = soup.points;
  for (const auto& f : soup.faces) mesh.add_face(std::span<const int>(f.data(), f.size()));
  return mesh;
}

PolyMesh to_polymesh(const ControlMesh& mesh) { return build_polymesh(to_polygon_soup(mesh), "control mesh"); }

TriMesh to_trimesh(const ControlMesh& mesh) {
  TriMesh tri;
  tri.reserve(mesh.points.size(), mesh.face_vertices.size(), mesh.face_vertices.size());
  for (const auto& p : mesh.points) tri.add_vertex(p);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const auto loop = mesh.face(f);
    for (std::size_t k = 1; k + 1 < loop.size(); ++k)
      tri.add_face(TriMesh::VertexHandle(loop[0]), TriMesh::VertexHandle(loop[k]), TriMesh::VertexHandle(loop[k + 1]));
  }
  return tri;
}

std::vector<std::pair<int, int>> control_mesh_edges(const ControlMesh& mesh) {
  std::vector<std::pair<int, int>> edges;
  std::set<std::pair<int, int>> seen;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const auto loop = mesh.face(f);
    for (std::size_t k = 0; k < loop.size(); ++k) {
      const auto key = std::minmax(loop[k], loop[(k + 1) % loop.size()]);
      if (seen.insert(key).second) edges.push_back(key);
    }
  }
  return edges;
}

SurfaceTopology surface_topology(const ControlMesh& mesh) {
  const ValidationReport r = validate(to_polygon_soup(mesh));
  SurfaceTopology t;
  t.euler_characteristic = r.euler_characteristic;
  t.boundary_loops = static_cast<int>(r.boundary_loops);
  t.components = static_cast<int>(r.components);
  t.manifold = r.non_manifold_edges == 0 && r.non_manifold_vertices == 0 && r.inconsistent_edges == 0 &&
               r.invalid_faces == 0 && r.degenerate_faces == 0;
  t.genus = t.manifold ? r.genus : -1;
  return t;
}

}  // namespace fires::geometry
