// fires/geometry/polyline_mesh.hpp — the polyline mesh M = (V, E, F, P) of thesis §3.3.
//
// The curve network a person sketches, with topology: vertices V (points in R³), polylines P
// (point sequences), edges E (two vertices and one polyline) and faces F (closed sequences of
// edges). The access relations are exactly those of §3.3 / Fig. 3.5 (Rossignac notation
// F ⇒ E →2 V, V → E →≤2 F, E →1 P):
//   - a face holds an ordered list of its edges (each with the direction the face walks it);
//   - an edge holds exactly two vertex references, at most two face references and exactly one
//     polyline reference;
//   - a vertex holds an unordered list of its edges (kept sorted by index, so equal meshes compare
//     equal and serialise identically);
//   - face ↔ edge and vertex ↔ edge references are bidirectional, edge → polyline is one-way.
// The four invariants of §3.3 are checked by validate(), which names the violated one.
//
// Why an index-based structure of its own and not OpenMesh (or any half-edge library): border
// gluing (§5.2.3) creates two faces with exactly the same vertices whose edges have different
// polylines, so two distinct edges may join the same pair of vertices (a multigraph), and a face
// may be bounded by two edges only between the same two vertices. Half-edge libraries identify an
// edge by its vertex pair and refuse such faces (OpenMesh's add_face reports a "complex edge").
// Self-loops (an edge from a vertex to itself) are not allowed: invariant 1 says an edge connects
// two vertices, which is why the first closed curve is split into at least three polylines.
//
// Elements are addressed by dense indices (0..n-1). Adding never renumbers; removing renumbers
// like std::vector::erase (every index above a removed one moves down by one), so remove several
// elements in descending index order or through the batch functions.
//
// Curves: every edge carries the id of the curve (stroke) it belongs to. A curve split into
// several edges by later insertions keeps its id on every piece, so tools can select, delete or
// tag "the curve" the person drew. Per-curve data (sharpness 0..1, drawn or generated) lives in
// the curve table; an id with no edge left is dropped by prune_curves().
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace fires::geometry {

using VertexIndex = std::uint32_t;
using EdgeIndex = std::uint32_t;
using FaceIndex = std::uint32_t;
using PolylineIndex = std::uint32_t;
/// Stable id of a drawn (or generated) curve; 0 is never used.
using CurveId = std::uint64_t;

/// "No element" in an index slot (an edge's missing second face, ...).
inline constexpr std::uint32_t kNoIndex = std::numeric_limits<std::uint32_t>::max();

/// A polyline (§3.3): points p_0..p_m with parameters 0 = t_0 < t_1 < ... < t_m = 1.
/// The parameters are the piecewise-linear parametrisation of §6.1.2; new polylines get the
/// normalised chord length (chord_length_parameters()), polylines a tool generates from a patch may
/// keep the patch's parameter instead.
struct Polyline {
  std::vector<Eigen::Vector3d> points;
  std::vector<double> params;

  bool operator==(const Polyline&) const = default;
  /// Total length Σ |p_{j+1} − p_j|.
  double length() const;
  /// P(t̄) = p_j + (t̄ − t_j)/(t_{j+1} − t_j) (p_{j+1} − p_j) for t̄ ∈ [t_j, t_{j+1}] (the §6.1.2 formula
  /// with the division the thesis omits, docs/thesis-readings.md "Polyline parametrisation").
  /// t is clamped to [0, 1]. Precondition: at least two points and matching params.
  Eigen::Vector3d evaluate(double t) const;
};

/// Normalised cumulative chord length of `points` (0 at the first point, 1 at the last).
/// Coincident consecutive points get equal parameters; validate() rejects them in a mesh.
std::vector<double> chord_length_parameters(const std::vector<Eigen::Vector3d>& points);
/// A polyline through `points` with chord-length parameters.
Polyline make_polyline(std::vector<Eigen::Vector3d> points);

struct PolylineMeshVertex {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  /// V → E, unordered by definition, kept sorted ascending.
  std::vector<EdgeIndex> edges;
  /// A corner of a drawn curve (where the curve turns sharply). Corners are kept when the
  /// vertex's valence drops to two; other valence-2 vertices may be dissolved by the tools.
  bool corner = false;

  bool operator==(const PolylineMeshVertex&) const = default;
};

struct PolylineMeshEdge {
  /// E →2 V: the start and end vertex. The polyline runs from vertices[0] to vertices[1].
  std::array<VertexIndex, 2> vertices = {kNoIndex, kNoIndex};
  /// E →≤2 F: the faces using the edge (kNoIndex when absent), ascending, present ones first.
  /// A face that walks the edge twice appears twice.
  std::array<FaceIndex, 2> faces = {kNoIndex, kNoIndex};
  /// E →1 P.
  PolylineIndex polyline = kNoIndex;
  /// The curve this edge is a piece of.
  CurveId curve = 0;

  bool operator==(const PolylineMeshEdge&) const = default;
  int face_count() const { return (faces[0] != kNoIndex) + (faces[1] != kNoIndex); }
};

/// One entry of a face's ordered edge list: the face walks `edge` from vertices[0] to
/// vertices[1], or backwards when `reversed`.
struct FaceEdge {
  EdgeIndex edge = kNoIndex;
  bool reversed = false;

  bool operator==(const FaceEdge&) const = default;
};

struct PolylineMeshFace {
  /// F ⇒ E: the closed, ordered edge sequence.
  std::vector<FaceEdge> edges;

  bool operator==(const PolylineMeshFace&) const = default;
};

enum class CurveKind : std::uint8_t {
  kDrawn = 0,      ///< drawn by the person (or a tool's direct result such as a mirrored curve)
  kGenerated = 1,  ///< generated by a tool (the radial polylines of a hole, §5.2.2)
};

struct CurveInfo {
  /// 0 = smooth, 1 = sharp (§6.4: "typically 0 or 1"); float, as in the PolylineMesh message.
  float sharpness = 0.0f;
  CurveKind kind = CurveKind::kDrawn;

  bool operator==(const CurveInfo&) const = default;
};

/// validate()'s verdict. `invariant` is 1–4 for a violated invariant of §3.3, 5 for a broken
/// back-reference or index (the access relations of Fig. 3.5), 6 for bad geometry (non-finite
/// coordinates, polyline parameters not increasing from 0 to 1, coincident consecutive points),
/// 7 for the curve table (an edge's curve missing from it, sharpness outside 0..1).
struct PolylineMeshValidation {
  bool ok = true;
  int invariant = 0;
  /// One sentence naming the invariant, the element and the problem ("" when ok).
  std::string message;
};

/// Counts and topology of a network.
struct PolylineMeshStats {
  std::size_t vertices = 0, edges = 0, faces = 0, polylines = 0, curves = 0;
  /// Edges used by exactly one face (a face walking an edge twice does not make it a border).
  std::size_t boundary_edges = 0;
  /// Closed chains of boundary edges (see boundary_loops()).
  std::size_t boundary_loops = 0;
  /// Connected components (vertices joined by edges).
  std::size_t components = 0;
  /// χ = V − E + F.
  long euler_characteristic = 0;
  /// Every edge used twice is walked in opposite directions by its two faces (a consistently
  /// oriented surface).
  bool consistently_oriented = true;
};

/// A boundary loop walked in the direction opposite to its faces (the way a new face on the other
/// side of the border walks it): entries are edges with the direction of that walk. At a vertex
/// with more than two boundary edges (two borders touching) the walk continues on the
/// lowest-indexed unused boundary edge leaving the vertex.
using BoundaryLoop = std::vector<FaceEdge>;

/// Where a point lies on an edge's polyline: segment `segment` (points segment, segment+1) at
/// fraction `t` ∈ [0, 1] of it.
struct PolylineLocation {
  std::size_t segment = 0;
  double t = 0.0;
};

class PolylineMesh {
 public:
  // ---- access --------------------------------------------------------------------------
  std::size_t n_vertices() const { return vertices_.size(); }
  std::size_t n_edges() const { return edges_.size(); }
  std::size_t n_faces() const { return faces_.size(); }
  std::size_t n_polylines() const { return polylines_.size(); }
  bool empty() const { return vertices_.empty() && edges_.empty() && faces_.empty(); }

  const PolylineMeshVertex& vertex(VertexIndex v) const { return vertices_.at(v); }
  const PolylineMeshEdge& edge(EdgeIndex e) const { return edges_.at(e); }
  const PolylineMeshFace& face(FaceIndex f) const { return faces_.at(f); }
  const Polyline& polyline(PolylineIndex p) const { return polylines_.at(p); }
  /// The polyline of edge e (E →1 P).
  const Polyline& edge_polyline(EdgeIndex e) const { return polylines_.at(edges_.at(e).polyline); }
  const std::vector<PolylineMeshVertex>& vertices() const { return vertices_; }
  const std::vector<PolylineMeshEdge>& edges() const { return edges_; }
  const std::vector<PolylineMeshFace>& faces() const { return faces_; }
  const std::vector<Polyline>& polylines() const { return polylines_; }
  const std::map<CurveId, CurveInfo>& curves() const { return curves_; }
  /// Throws std::out_of_range for an unknown id.
  const CurveInfo& curve(CurveId id) const { return curves_.at(id); }
  bool has_curve(CurveId id) const { return curves_.count(id) != 0; }
  /// The id the next new_curve() returns (ids are never reused within a mesh's history).
  CurveId next_curve_id() const { return next_curve_id_; }

  /// The vertex a face entry starts from / ends at (taking `reversed` into account).
  VertexIndex start_vertex(const FaceEdge& fe) const;
  VertexIndex end_vertex(const FaceEdge& fe) const;
  /// The vertex sequence of face f: the start vertex of each edge entry, in order.
  std::vector<VertexIndex> face_vertices(FaceIndex f) const;
  /// The face's boundary as one closed point loop: each edge's polyline in walking direction,
  /// shared end points once (the loop's first point is the first edge's start vertex and is not
  /// repeated at the end).
  std::vector<Eigen::Vector3d> face_boundary_points(FaceIndex f) const;
  /// The polyline points of an edge in the walking direction of `fe`.
  std::vector<Eigen::Vector3d> directed_points(const FaceEdge& fe) const;
  /// Edges of curve `id`, ascending.
  std::vector<EdgeIndex> curve_edges(CurveId id) const;
  /// The other vertex of edge e (precondition: v is one of its vertices).
  VertexIndex opposite_vertex(EdgeIndex e, VertexIndex v) const;
  /// Boundary loops (see BoundaryLoop), each starting at its lowest edge index.
  std::vector<BoundaryLoop> boundary_loops() const;
  /// Index of the loop in boundary_loops() that contains edge e, or -1.
  int boundary_loop_of_edge(EdgeIndex e) const;
  PolylineMeshStats stats() const;
  /// Checks invariants 1–4 of §3.3 and the access relations; see PolylineMeshValidation.
  /// Positions of polyline end points and their edge's vertices must agree within
  /// `endpoint_tolerance` (the tools store them bit-identical).
  PolylineMeshValidation validate(double endpoint_tolerance = 1e-9) const;

  // ---- construction (each keeps every back-reference up to date) -------------------------
  /// Builds a mesh from its forward relations without checking them, for decoders (session
  /// files, messages) that then call validate() and report what is wrong: vertex edge lists are
  /// derived from the edges, edge face references from the first two face entries using each
  /// edge (the `faces` field of the given edges is ignored). Out-of-range indices are kept as
  /// given, for validate() to name.
  static PolylineMesh from_parts(std::vector<PolylineMeshVertex> vertices, std::vector<PolylineMeshEdge> edges,
                                 std::vector<Polyline> polylines, std::vector<PolylineMeshFace> faces,
                                 std::map<CurveId, CurveInfo> curves, CurveId next_curve_id);
  VertexIndex add_vertex(const Eigen::Vector3d& position, bool corner = false);
  /// Adds an edge from a to b with its polyline; the polyline's first and last points are set to
  /// the positions of a and b exactly (they must already be within 1e-6 of them — a larger gap
  /// is a caller bug and throws std::invalid_argument, as do a == b, unknown vertices, fewer than
  /// two points and parameters that do not match the points). Empty params mean chord length.
  /// `curve` must be in the curve table (new_curve / set_curve).
  EdgeIndex add_edge(VertexIndex a, VertexIndex b, Polyline polyline, CurveId curve);
  /// Adds a face. Throws std::invalid_argument when the sequence is empty, not closed (the end of
  /// each entry must be the start of the next, invariant 4), names an unknown edge, or uses an
  /// edge that already has two faces (invariant 1).
  FaceIndex add_face(std::vector<FaceEdge> edges);
  /// Replaces the edge sequence of face f (same checks as add_face; the old edges are released).
  void set_face_edges(FaceIndex f, std::vector<FaceEdge> edges);
  /// Removes faces (renumbering the remaining ones); their edges stay.
  void remove_faces(std::vector<FaceIndex> faces);
  void remove_face(FaceIndex f) { remove_faces({f}); }
  /// Removes edges and their polylines; throws std::invalid_argument when one is still used by a
  /// face. Vertices stay (possibly with fewer than two edges until removed or reconnected).
  void remove_edges(std::vector<EdgeIndex> edges);
  void remove_edge(EdgeIndex e) { remove_edges({e}); }
  /// Removes vertices; throws std::invalid_argument when one still has edges.
  void remove_vertices(std::vector<VertexIndex> vertices);
  /// Removes every vertex without edges; returns how many.
  std::size_t remove_isolated_vertices();

  /// Splits edge e at `where` on its polyline, inserting a vertex at `point` (which replaces the
  /// polyline point there: the network does not move elsewhere). Edge e keeps the first part
  /// (start vertex → new vertex), a new edge with the same curve takes the second; every face
  /// walking e walks both in its direction. Parameters of both parts are the old ones rescaled
  /// to [0, 1]. Returns {new vertex, new edge}. Throws std::invalid_argument when the split point
  /// coincides with an end vertex (use the vertex instead) or `where` is out of range.
  std::pair<VertexIndex, EdgeIndex> split_edge(EdgeIndex e, PolylineLocation where, const Eigen::Vector3d& point);
  /// Dissolves a vertex with exactly two distinct edges that are not a loop: the two polylines
  /// are joined into the lower-indexed edge (which keeps its curve id), the other edge and the
  /// vertex are removed, faces walk the joined edge. Joined parameters are chord length. Throws
  /// std::invalid_argument when not applicable (see can_dissolve_vertex).
  void dissolve_vertex(VertexIndex v);
  /// True when dissolve_vertex(v) is allowed: valence 2, two distinct edges whose other ends
  /// differ (no self-loop would result), and every face walking them keeps ≥ min_face_edges
  /// edges.
  bool can_dissolve_vertex(VertexIndex v, std::size_t min_face_edges = 1) const;

  /// Applies a rigid motion (or any affine map) to every vertex and polyline point.
  void transform(const Eigen::Isometry3d& motion);
  /// Reverses the walking direction of every face in `faces` (their edge lists are reversed).
  void flip_faces(const std::vector<FaceIndex>& faces);
  /// Sets the corner flag of a vertex.
  void set_corner(VertexIndex v, bool corner) { vertices_.at(v).corner = corner; }
  /// Replaces the polyline of edge e (same end-point rule as add_edge).
  void set_edge_polyline(EdgeIndex e, Polyline polyline);

  // ---- curves ------------------------------------------------------------------------------
  /// Allocates a fresh curve id with `info` in the curve table.
  CurveId new_curve(CurveInfo info = {});
  /// Inserts or replaces a curve entry (keeps next_curve_id above every id).
  void set_curve(CurveId id, CurveInfo info);
  /// Sets a curve's sharpness (clamped to [0, 1]); throws std::out_of_range for an unknown id.
  void set_sharpness(CurveId id, float sharpness);
  /// Moves edge e to another (existing) curve.
  void set_edge_curve(EdgeIndex e, CurveId id);
  /// Removes curve-table entries that no edge uses; returns how many.
  std::size_t prune_curves();
  void set_next_curve_id(CurveId id) { next_curve_id_ = id; }

  bool operator==(const PolylineMesh&) const = default;

 private:
  void attach_face_to_edges(FaceIndex f);
  void detach_face_from_edges(FaceIndex f);
  void check_face_sequence(const std::vector<FaceEdge>& edges, FaceIndex replacing) const;

  std::vector<PolylineMeshVertex> vertices_;
  std::vector<PolylineMeshEdge> edges_;
  std::vector<PolylineMeshFace> faces_;
  std::vector<Polyline> polylines_;
  std::map<CurveId, CurveInfo> curves_;
  CurveId next_curve_id_ = 1;
};

}  // namespace fires::geometry
