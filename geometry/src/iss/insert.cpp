// Curve insertion (§5.1.1, §5.2.1): boundary creation, face splitting, closing a surface.
#include "fires/geometry/iss/insert.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "network_edit.hpp"

namespace fires::geometry::iss {

namespace detail {

namespace {

struct Piece {
  VertexIndex va = kNoIndex, vb = kNoIndex;
  Points samples;                    // drawn points strictly between
  std::vector<std::size_t> corners;  // into samples
  Points full;                       // va, samples, vb
  CurveId from_curve = 0, to_curve = 0;
};

// Rotates a closed curve so that point 0 is the one farthest from the network.
void start_far_from_network(const PolylineMesh& mesh, PreparedCurve& c, const IssTolerances& tol) {
  const std::size_t n = c.points.size();
  std::size_t best = 0;
  double best_d = -1.0;
  // The farthest point, distances capped at 4 ε_int (any point beyond 2 ε_int will do).
  const double cap = 4 * tol.intersect;
  const SegmentGrid grid(mesh, 2 * tol.intersect);
  for (std::size_t i = 0; i < n; ++i) {
    const double d = std::min(cap, grid.nearest(c.points[i], cap).distance);
    if (d > best_d) best_d = d, best = i;
    if (d >= cap) break;
  }
  if (best_d <= tol.intersect)
    throw IssRejection(rules::kRunsAlong,
                       "the closed curve runs along the network everywhere (it is never farther "
                       "than " +
                           mm(tol.intersect) + " from it); draw across curves, not along them.");
  std::rotate(c.points.begin(), c.points.begin() + static_cast<long>(best), c.points.end());
  for (auto& k : c.corners) k = (k + n - best) % n;
  std::sort(c.corners.begin(), c.corners.end());
}

}  // namespace

// The face's boundary points and `pts` have overlapping boxes (inflated by `pad`).
bool boxes_overlap(const PolylineMesh& mesh, FaceIndex f, const Points& pts, double pad) {
  Eigen::Vector3d lo = pts.front(), hi = lo;
  for (const auto& p : pts) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  Eigen::Vector3d flo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), fhi = -flo;
  for (const auto& fe : mesh.face(f).edges)
    for (const auto& p : mesh.edge_polyline(fe.edge).points) flo = flo.cwiseMin(p), fhi = fhi.cwiseMax(p);
  return (lo.array() - pad <= fhi.array()).all() && (flo.array() <= hi.array() + pad).all();
}

namespace {

// Faces adjacent to a vertex.
std::set<FaceIndex> faces_at(const PolylineMesh& mesh, VertexIndex v) {
  std::set<FaceIndex> out;
  for (auto e : mesh.vertex(v).edges)
    for (auto f : mesh.edge(e).faces)
      if (f != kNoIndex) out.insert(f);
  return out;
}

// A closing piece runs outside every face at its ends: no quarter of it lies deep inside one in
// the face's projection (a curve over a face is a crossing, not a closure).
bool runs_outside(const PolylineMesh& mesh, const Piece& p, const IssTolerances& tol) {
  std::set<FaceIndex> around = faces_at(mesh, p.va);
  const auto b = faces_at(mesh, p.vb);
  around.insert(b.begin(), b.end());
  for (auto f : around)
    if (classify_piece(mesh, f, p.full, tol).deep_fraction >= 0.25) return false;
  return true;
}

bool on_boundary(const PolylineMesh& mesh, VertexIndex v) {
  for (auto e : mesh.vertex(v).edges)
    if (mesh.edge(e).face_count() == 1) return true;
  return false;
}

// Tries to split the face the piece runs inside. True when done.
bool try_split(PolylineMesh& mesh, const Piece& p, CurveId id, const IssTolerances& tol, InsertCounts& out,
               std::size_t min_face_edges) {
  const auto cands = faces_with(mesh, p.va, p.vb);
  FaceIndex best = kNoIndex;
  double best_depth = -1e300;
  for (auto f : cands) {
    const auto r = classify_piece(mesh, f, p.full, tol);
    if (r.inside && !r.crosses && r.median_depth > best_depth) best = f, best_depth = r.median_depth;
  }
  if (best == kNoIndex) return false;
  const auto edges = add_piece(mesh, p.va, p.vb, p.samples, p.corners, id, tol);
  split_face(mesh, best, p.va, p.vb, edges, min_face_edges);
  ++out.face_splits;
  return true;
}

[[noreturn]] void diagnose(const PolylineMesh& mesh, const Piece& p, const IssTolerances& tol) {
  std::set<FaceIndex> around = faces_at(mesh, p.va);
  const auto b = faces_at(mesh, p.vb);
  around.insert(b.begin(), b.end());
  PieceInFace worst;
  FaceIndex worst_face = kNoIndex;
  for (auto f : around) {
    const auto r = classify_piece(mesh, f, p.full, tol);
    if (r.crosses && (worst_face == kNoIndex || r.crossing_gap < worst.crossing_gap)) worst = r, worst_face = f;
  }
  if (worst_face != kNoIndex)
    throw IssRejection(rules::kRule2,
                       "rule 2: the curve crosses " + curve_of_edge(mesh, worst.crossed_edge) +
                           " without meeting it: where they cross in the projection on the plane of face " +
                           std::to_string(worst_face) + " they are " + mm(worst.crossing_gap) + " apart (at most " +
                           mm(tol.intersect) + "). Make the curves meet.");
  if (!faces_with(mesh, p.va, p.vb).empty())
    throw IssRejection(rules::kOutsideFaces,
                       "the curve between its crossings with " + curve_name(p.from_curve) + " and " +
                           curve_name(p.to_curve) +
                           " runs outside the face they share and does not close a border; draw it across the face.");
  throw IssRejection(rules::kNoCommonFace, "the curve goes from " + curve_name(p.from_curve) + " to " +
                                               curve_name(p.to_curve) +
                                               ", which bound no common face: it must meet every curve it crosses "
                                               "(rule 2), within " +
                                               mm(tol.intersect) + ".");
}

}  // namespace

void insert_prepared(PolylineMesh& work, const PreparedCurve& curve_in, CurveId id, const IssTolerances& tol, bool snap,
                     bool allow_closure, bool allow_new_surface, InsertCounts& out, std::size_t min_face_edges) {
  PreparedCurve c = curve_in;
  const double eps = tol.intersect;
  if (work.n_edges() == 0) {
    if (!c.closed)
      throw IssRejection(rules::kFirstCurveOpen,
                         "the first curve must be closed: it becomes the boundary of the surface "
                         "(its ends are " +
                             mm((c.points.back() - c.points.front()).norm()) + " apart, at most " + mm(eps) + ").");
    add_boundary(work, c.points, id, tol);
    out.boundary = true;
    return;
  }
  if (c.closed) start_far_from_network(work, c, tol);
  const auto crossings = find_crossings(work, c.points, c.closed, tol, snap);
  const std::size_t n = c.points.size();
  if (c.closed) {
    if (crossings.empty()) {
      Points loop = c.points;
      loop.push_back(c.points.front());
      for (FaceIndex f = 0; f < work.n_faces(); ++f) {
        if (!boxes_overlap(work, f, loop, tol.intersect)) continue;
        if (classify_piece(work, f, loop, tol).inside)
          throw IssRejection(rules::kClosedNoCrossing,
                             "the closed curve lies inside face " + std::to_string(f) +
                                 " without crossing any curve; a closed curve must cross at least one curve (a hole "
                                 "is the hole tool).");
      }
      if (!allow_new_surface)
        throw IssRejection(rules::kClosedNoCrossing, "the closed curve crosses no curve of the network.");
      add_boundary(work, c.points, id, tol);
      out.boundary = true;
      return;
    }
    if (crossings.size() == 1)
      throw IssRejection(rules::kClosedNoCrossing, "the closed curve meets the network only once (at " +
                                                       curve_name(crossings[0].curve) +
                                                       "); it must cross the network at least twice.");
  } else {
    const double d0 =
        crossings.empty() || crossings.front().first != 0 ? distance_to_network(work, c.points.front()) : 0;
    if (crossings.empty() || crossings.front().first != 0)
      throw IssRejection(rules::kOffNetwork, "the curve starts " + mm(d0) + " from the network (at most " + mm(eps) +
                                                 "); start it on a curve.");
    if (crossings.back().last != n - 1)
      throw IssRejection(rules::kOffNetwork, "the curve ends " + mm(distance_to_network(work, c.points.back())) +
                                                 " from the network (at most " + mm(eps) + "); end it on a curve.");
    if (crossings.size() < 2)
      throw IssRejection(rules::kTooShort,
                         "the curve starts and ends at the same place of the network (its whole length, " +
                             mm(c.length) + ", lies within " + mm(eps) + " of " + curve_name(crossings[0].curve) +
                             ").");
  }
  out.crossings = crossings.size();
  const auto vertex = realize_crossings(work, crossings);
  std::vector<Piece> pieces;
  const std::size_t m = crossings.size();
  const std::size_t count = c.closed ? m : m - 1;
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t k1 = (k + 1) % m;
    Piece p;
    p.va = vertex[k];
    p.vb = vertex[k1];
    p.from_curve = crossings[k].curve;
    p.to_curve = crossings[k1].curve;
    double a = crossings[k].curve_pos, b = crossings[k1].curve_pos;
    if (c.closed && k1 == 0) b += static_cast<double>(n);
    p.samples = points_between(c, a, b, &p.corners, tol);
    p.full.push_back(work.vertex(p.va).position);
    p.full.insert(p.full.end(), p.samples.begin(), p.samples.end());
    p.full.push_back(work.vertex(p.vb).position);
    if (p.va == p.vb)
      throw IssRejection(rules::kRule1, "rule 1: the curve leaves and comes back to the same point of " +
                                            curve_name(p.from_curve) +
                                            "; start and end must lie on different polylines.");
    pieces.push_back(std::move(p));
  }
  std::vector<std::size_t> deferred;
  for (std::size_t k = 0; k < pieces.size(); ++k)
    if (!try_split(work, pieces[k], id, tol, out, min_face_edges)) deferred.push_back(k);
  for (auto k : deferred) {
    const Piece& p = pieces[k];
    if (try_split(work, p, id, tol, out, min_face_edges)) continue;
    if (allow_closure && on_boundary(work, p.va) && on_boundary(work, p.vb) && runs_outside(work, p, tol)) {
      // The piece's edges exist only if the closure succeeds; close_across needs them.
      PolylineMesh attempt = work;
      const auto edges = add_piece(attempt, p.va, p.vb, p.samples, p.corners, id, tol);
      const std::size_t made = close_across(attempt, p.va, p.vb, edges, tol);
      if (made > 0) {
        work = std::move(attempt);
        out.closure_faces += made;
        continue;
      }
    }
    diagnose(work, p, tol);
  }
  out.dissolved = dissolve_split_points(work);
}

}  // namespace detail

InsertResult insert_curve(const PolylineMesh& mesh, const CurveInput& curve, const IssTolerances& tol,
                          const InsertOptions& options) {
  detail::check_points(curve.points, "the curve");
  const auto c = detail::prepare_curve(curve.points, curve.closed, tol);
  const double min_length = c.closed ? 6 * tol.intersect : 2 * tol.intersect;
  if (c.length < min_length)
    throw IssRejection(rules::kTooShort, std::string("the ") + (c.closed ? "closed " : "") + "curve is " +
                                             detail::mm(c.length) + " long, shorter than " + detail::mm(min_length) +
                                             " (the intersection threshold allows no less).");
  InsertResult r;
  r.mesh = mesh;
  r.curve = r.mesh.new_curve(CurveInfo{curve.sharp ? 1.0f : 0.0f, CurveKind::kDrawn});
  detail::InsertCounts counts;
  detail::insert_prepared(r.mesh, c, r.curve, tol, options.snap.value_or(tol.snap_mode), true, true, counts);
  r.mesh.prune_curves();
  detail::check_result(r.mesh, "curve insertion");
  r.crossings = counts.crossings;
  r.face_splits = counts.face_splits;
  r.closure_faces = counts.closure_faces;
  r.boundary = counts.boundary;
  r.dissolved = counts.dissolved;
  return r;
}

}  // namespace fires::geometry::iss
