// Internal building blocks shared by the ISS tools (insert, hole, glue, skin, mirror):
// crossings of a drawn curve with the network (the ordered (new point, old point) pairs of
// Fig. 5.7), edge splits at them, curve pieces refitted between them, face splits, closing a
// surface across a border, dissolution of split points. Not installed: tools call these on their
// own working copy of the mesh and throw IssRejection.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <unordered_map>
#include <string>
#include <vector>

#include "fires/geometry/iss/curve_geometry.hpp"
#include "fires/geometry/iss/rejection.hpp"
#include "fires/geometry/iss/tolerances.hpp"
#include "fires/geometry/polyline_mesh.hpp"

namespace fires::geometry::iss::detail {

std::string mm(double metres);  // "12.3 mm"

/// One crossing of a drawn curve with the network: the pair (new point on the curve, old point
/// on an existing polyline) at the shortest distance within one contact run (§5.2.1).
struct Crossing {
  double curve_pos = 0.0;  ///< position on the curve: point index + fraction of the next segment
  Eigen::Vector3d curve_point = Eigen::Vector3d::Zero();
  EdgeIndex edge = kNoIndex;                        ///< crossed edge (kNoIndex when `vertex` is set)
  PolylineLocation where;                           ///< on the edge's polyline
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< the old point (or the vertex position)
  VertexIndex vertex = kNoIndex;                    ///< an existing vertex (snapped or met)
  double distance = 0.0;                            ///< |new point − old point|
  std::size_t first = 0, last = 0;                  ///< curve points of the contact run
  CurveId curve = 0;                                ///< curve id of the crossed polyline / vertex
};

/// A uniform grid over the segments of a set of polylines, for nearest-point queries bounded by
/// a search radius (the tools ask "is anything within ε_int" for hundreds of points).
class SegmentGrid {
 public:
  SegmentGrid(const std::vector<const Points*>& polylines, double cell);
  /// Over every edge polyline of a mesh.
  SegmentGrid(const PolylineMesh& mesh, double cell);
  struct Hit {
    double distance = std::numeric_limits<double>::infinity();
    std::size_t polyline = 0, segment = 0;
    double t = 0.0;
    Eigen::Vector3d point = Eigen::Vector3d::Zero();
  };
  /// The nearest segment point if it lies within `max_distance` (else distance = infinity).
  Hit nearest(const Eigen::Vector3d& p, double max_distance) const;
  bool empty() const { return segments_.empty(); }

 private:
  void build(double cell);
  std::vector<const Points*> polylines_;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> segments_;  // (polyline, segment)
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells_;
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> blocks_;  // boxes of 16 consecutive segments
  double cell_ = 1.0;
};

/// Distance from p to the nearest polyline of the network (infinity for an empty network).
double distance_to_network(const PolylineMesh& mesh, const Eigen::Vector3d& p, EdgeIndex* edge = nullptr);

/// The ordered crossings of curve `c` (resampled at the tool spacing; for a closed curve the
/// last point is not repeated and point 0 must lie farther than ε_int from the network).
/// Throws kRunsAlong / kAmbiguousCrossing.
std::vector<Crossing> find_crossings(const PolylineMesh& mesh, const Points& c, bool closed, const IssTolerances& tol,
                                     bool snap);

/// Splits every crossed edge at its old point (several crossings of one edge from the far end
/// backwards) and returns the network vertex of each crossing, in order.
std::vector<VertexIndex> realize_crossings(PolylineMesh& mesh, const std::vector<Crossing>& crossings);

/// Adds the refitted curve piece from va to vb: `samples` are the drawn points strictly between
/// them, `corners` indices into `samples` that become corner vertices (splitting the piece into
/// several edges of curve `id`). Tapers the fit's weights over ε_int at an end that is a
/// crossing (`taper_start`, `taper_end`). Returns the new edges walked from va to vb.
std::vector<FaceEdge> add_piece(PolylineMesh& mesh, VertexIndex va, VertexIndex vb, const Points& samples,
                                const std::vector<std::size_t>& corners, CurveId id, const IssTolerances& tol,
                                bool taper_start = true, bool taper_end = true);

/// Where a face lies when projected onto its least-squares plane ("crossing" and "inside" are
/// defined in this projection, docs/iss.md).
struct FaceProjection {
  Plane plane;
  std::vector<Eigen::Vector2d> polygon;  ///< the face's boundary points, projected
  std::vector<Eigen::Vector3d> points;   ///< the same points in 3D
  std::vector<EdgeIndex> edge_of;        ///< edge of polygon segment i (points i, i+1)
};
FaceProjection project_face(const PolylineMesh& mesh, FaceIndex f);

struct PieceInFace {
  bool inside = false;
  double median_depth = 0.0;  ///< signed distance to the projected boundary, + inside
  /// Fraction of the piece's samples (away from its ends) deeper inside than the inside
  /// threshold: a piece "runs outside" a face when this is below one quarter.
  double deep_fraction = 0.0;
  /// A crossing of the projected piece with the projected boundary away from the piece's ends.
  bool crosses = false;
  EdgeIndex crossed_edge = kNoIndex;
  double crossing_gap = 0.0;  ///< 3D distance between the two curves at that crossing
};
/// `piece`: the drawn points from va to vb including both ends.
PieceInFace classify_piece(const PolylineMesh& mesh, FaceIndex f, const Points& piece, const IssTolerances& tol);

/// The face's boundary points and `pts` have overlapping boxes (inflated by `pad`).
bool boxes_overlap(const PolylineMesh& mesh, FaceIndex f, const Points& pts, double pad);

/// Faces whose vertex list contains both va and vb.
std::vector<FaceIndex> faces_with(const PolylineMesh& mesh, VertexIndex va, VertexIndex vb);

/// Splits face f by the directed piece va→vb (rule 1 when a side would have fewer than three
/// edges). Returns the new face.
FaceIndex split_face(PolylineMesh& mesh, FaceIndex f, VertexIndex va, VertexIndex vb,
                     const std::vector<FaceEdge>& piece, std::size_t min_face_edges = 3);

/// Closing a surface across a border: va and vb on one boundary loop, the piece va→vb outside
/// every face. Creates the face(s) on the other side of the border (docs/iss.md "Closing a
/// surface"). Returns the number of faces created.
std::size_t close_across(PolylineMesh& mesh, VertexIndex va, VertexIndex vb, const std::vector<FaceEdge>& piece,
                         const IssTolerances& tol);

/// Dissolves every valence-2 vertex that is not a corner, joins two edges of the same curve and
/// leaves each face with at least three edges (split points of a first closed curve, ends of
/// deleted curves). Returns how many.
std::size_t dissolve_split_points(PolylineMesh& mesh);

/// A face boundary split into a face per closed loop: a new boundary (first closed curve, or a
/// closed curve away from the network) with its corners; returns the face.
FaceIndex add_boundary(PolylineMesh& mesh, const Points& loop, CurveId id, const IssTolerances& tol);

/// Curve ids for messages: "curve 7".
std::string curve_name(CurveId id);
std::string curve_of_edge(const PolylineMesh& mesh, EdgeIndex e);

/// Common input checks: at least two points, finite coordinates (kBadCurve).
void check_points(const Points& points, const std::string& what);

/// A drawn curve prepared for insertion: consecutive duplicates dropped, closed or not, for a
/// closed curve the overshoot past the start trimmed, resampled at tol.spacing (closed: the last
/// point not repeated), and its corners.
struct PreparedCurve {
  Points points;
  bool closed = false;
  double length = 0.0;
  std::vector<std::size_t> corners;
};
PreparedCurve prepare_curve(const Points& raw, std::optional<bool> closed, const IssTolerances& tol);

/// The curve's points strictly between curve positions a < b (b may exceed the point count for
/// a closed curve wrapping around), and the corner indices among them.
Points points_between(const PreparedCurve& c, double a, double b, std::vector<std::size_t>* corners,
                      const IssTolerances& tol);

/// The insertion engine on a working copy (insert.cpp): crossings, splits, pieces, face splits
/// and (when allowed) closures, then dissolution. Counts go to `out` (mesh not touched there).
struct InsertCounts {
  std::size_t crossings = 0, face_splits = 0, closure_faces = 0, dissolved = 0;
  bool boundary = false;
};
/// `min_face_edges`: the fewest sides a split may leave (rule 1); a hole's curve may cut off
/// two-sided faces inside it, which the hole removes.
void insert_prepared(PolylineMesh& work, const PreparedCurve& curve, CurveId id, const IssTolerances& tol, bool snap,
                     bool allow_closure, bool allow_new_surface, InsertCounts& out, std::size_t min_face_edges = 3);

/// Removes every edge without faces, then vertices without edges; throws kDelete (via `rule`)
/// when a vertex is left with one edge (a dangling curve).
void remove_unused(PolylineMesh& mesh, const char* rule, const std::string& what);

/// Validates the result of a tool; a failure is a bug reported as kInternal.
void check_result(const PolylineMesh& mesh, const std::string& tool);

}  // namespace fires::geometry::iss::detail
