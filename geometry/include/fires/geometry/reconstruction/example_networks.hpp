// fires/geometry/reconstruction/example_networks.hpp — curve networks with known answers, for tests,
// benchmarks and experiments (thesis §7.3 Figs. 7.6, 7.7, 7.10, and our own).
//
// Every curve is a drawn curve sampled with `samples` points (ends included); faces are oriented so
// that their normals point outward (counter-clockwise seen from outside). Lengths are in the
// caller's unit.
#pragma once

#include <utility>
#include <vector>

#include "fires/geometry/polyline_mesh.hpp"
#include "fires/geometry/reconstruction/control_mesh.hpp"

namespace fires::geometry {

/// Fig. 7.7: the sphere of radius R drawn as three orthogonal great circles; 6 vertices on the
/// axes, 12 quarter circles, 8 triangular faces (octants).
PolylineMesh sphere_network(double radius, int samples = 17);

/// Fig. 7.6: the box [−a/2, a/2]³ (a = edge) as its 12 straight edges and 6 quads; vertex i is at
/// (±a/2, ±a/2, ±a/2) with bit 0 → x, bit 1 → y, bit 2 → z. Curves joining the vertex pairs in
/// `sharp` get sharpness 1.
PolylineMesh box_network(double edge, const std::vector<std::pair<int, int>>& sharp = {}, int samples = 9);
/// The four edges of the top face (z = +a/2) of box_network.
std::vector<std::pair<int, int>> box_top_face_edges();
/// All twelve edges of box_network.
std::vector<std::pair<int, int>> box_all_edges();

/// Skinning (§5.2.4): an open cylinder of radius r and height h about the z axis drawn as
/// `profiles` ≥ 2 circles at equal heights and 2 straight spines at x = ±r; 2·(profiles − 1) quads.
PolylineMesh cylinder_network(double radius, double height, int profiles = 3, int samples = 17);

/// A handle (hole creation + border gluing, §5.2.2–5.2.3): the planar rectangle [−2, 2] × [−1, 1]
/// (z = 0, scaled by `scale`) with two square holes, their rims joined by a tube of four quads
/// arching over the middle. A manifold of genus 1 with one boundary loop.
PolylineMesh handle_network(double scale = 1.0, int samples = 9);

/// The §7.2 validation input: a coarse cage refined `levels` times by Catmull–Clark (OpenSubdiv)
/// into a fine mesh; the network has the cage's topology, vertices at the fine mesh's images of
/// the cage vertices, and per cage edge the polyline through the fine vertices on that edge's image
/// (2^levels segments). Cage creases become sharp curves.
struct SyntheticNetwork {
  PolylineMesh network;
  ControlMesh fine;
  ControlMesh coarse;  ///< the cage as given (before its vertices moved to their images)
  int levels = 0;      ///< Catmull–Clark levels from `coarse` to `fine`
};
SyntheticNetwork synthetic_network(const ControlMesh& coarse, int levels = 3);

/// A network from a cage and, per cage edge, a polyline from one end vertex to the other
/// (`polylines[k]` = {a, b, points}; missing edges get straight two-point polylines). Faces keep the
/// cage's loops; creases of the cage become sharp curves. Throws MeshInputError when the cage fails
/// check_control_mesh, a polyline's ends are not a cage edge or do not match the vertices within
/// 1e-6 of the cage size.
struct EdgePolyline {
  int a = 0, b = 0;
  std::vector<Eigen::Vector3d> points;  ///< from vertex a to vertex b
  float sharpness = -1;                 ///< −1: from the cage's creases
};
PolylineMesh network_from_cage(const ControlMesh& cage, const std::vector<EdgePolyline>& polylines);

}  // namespace fires::geometry
