// Hole creation (§5.1.2, §5.2.2).
#include "fires/geometry/iss/hole.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "fires/geometry/coons_patch.hpp"
#include "network_edit.hpp"

namespace fires::geometry::iss {

namespace {

using detail::mm;

// Crossings of the 2D segment a->b with the closed polygon h: polygon positions (index +
// fraction) and the crossing points.
struct Hit {
  double pos;
  double along;  // fraction along a->b
};
std::vector<Hit> segment_polygon_hits(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                      const std::vector<Eigen::Vector2d>& h) {
  std::vector<Hit> out;
  const std::size_t n = h.size();
  for (std::size_t i = 0; i < n; ++i) {
    double s = 0, t = 0;
    if (segments_cross_2d(h[i], h[(i + 1) % n], a, b, &s, &t)) {
      const double pos = static_cast<double>(i) + s;
      bool dup = false;  // a crossing exactly through a polygon vertex is found twice
      for (const auto& o : out) dup = dup || std::abs(o.along - t) < 1e-12;
      if (!dup) out.push_back({pos, t});
    }
  }
  return out;
}

Eigen::Vector3d at_pos(const Points& loop, double pos) {
  const std::size_t n = loop.size();
  const auto i = static_cast<std::size_t>(std::floor(pos)) % n;
  const double f = pos - std::floor(pos);
  return loop[i] + f * (loop[(i + 1) % n] - loop[i]);
}

HoleResult hole_in_face(const PolylineMesh& mesh, const detail::PreparedCurve& c, const IssTolerances& tol,
                        bool sharp) {
  HoleResult r;
  r.mesh = mesh;
  PolylineMesh& m = r.mesh;
  Points loop = c.points;
  // The face the hole lies in.
  Points closed_loop = loop;
  closed_loop.push_back(loop.front());
  // "Inside" is decided in the projection onto each face's plane, so the far side of a closed
  // surface contains the hole as well (the two halves of a skinned tube project onto the same
  // rectangle). Among the faces that contain it, the one the curve lies on: the least mean distance
  // of the hole's points to the face's Coons patch; then the deepest.
  FaceIndex face = kNoIndex;
  double best_distance = 1e300, depth = -1e300;
  const std::size_t stride = std::max<std::size_t>(1, loop.size() / 16);
  for (FaceIndex f = 0; f < m.n_faces(); ++f) {
    const auto k = detail::classify_piece(m, f, closed_loop, tol);
    if (!k.inside) continue;
    const QuadFace qf = quad_face(m, f);
    double distance = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < loop.size(); i += stride, ++n) {
      const Eigen::Vector2d uv = qf.patch.closest_parameters(loop[i]);
      distance += (qf.patch.evaluate(uv.x(), uv.y()) - loop[i]).norm();
    }
    distance /= static_cast<double>(n);
    // Patches within the curve noise of each other are told apart by depth, as before.
    const bool nearer = distance < best_distance - tol.intersect;
    const bool as_near = std::abs(distance - best_distance) <= tol.intersect;
    if (nearer || (as_near && k.median_depth > depth)) {
      face = f, depth = k.median_depth;
      best_distance = std::min(best_distance, distance);
    }
  }
  if (face == kNoIndex)
    throw IssRejection(rules::kHole,
                       "the hole curve crosses no curve and lies inside no face; draw it on the surface.");
  r.face = face;
  const QuadFace q = quad_face(m, face);
  // Centroid of the hole curve (arc-length weighted) and its parameters.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  double total = 0.0;
  for (std::size_t i = 0; i < loop.size(); ++i) {
    const Eigen::Vector3d a = loop[i], b = loop[(i + 1) % loop.size()];
    const double l = (b - a).norm();
    centroid += 0.5 * l * (a + b);
    total += l;
  }
  centroid /= total;
  const Eigen::Vector2d cuv = q.patch.closest_parameters(centroid);
  r.centroid_params = cuv;
  // The hole curve in the parameter square.
  std::vector<Eigen::Vector2d> h2;
  Eigen::Vector2d prev = q.patch.closest_parameters(loop.front());
  for (const auto& p : loop) {
    prev = q.patch.closest_parameters_from(p, prev);
    h2.push_back(prev);
  }
  if (!point_in_polygon(h2, cuv))
    throw IssRejection(rules::kHole,
                       "the hole curve does not enclose its own centroid on the face; draw a convex "
                       "closed curve.");
  // One meeting point per face vertex.
  const auto fv = m.face_vertices(face);
  const std::size_t n = fv.size();
  std::vector<Hit> hits(n);
  for (std::size_t k = 0; k < n; ++k) {
    const auto hs = segment_polygon_hits(cuv, q.vertex_params[k], h2);
    if (hs.size() != 1)
      throw IssRejection(rules::kHole, "the hole curve is not convex: the line from its centre to vertex " +
                                           std::to_string(fv[k]) + " of face " + std::to_string(face) + " meets it " +
                                           std::to_string(hs.size()) + " times (exactly once is needed).");
    hits[k] = hs[0];
  }
  // Meeting points in the face's vertex order around the hole: reverse the hole curve if needed.
  const double N = static_cast<double>(loop.size());
  auto cyclic_increasing = [&](const std::vector<Hit>& hv) {
    std::size_t descents = 0;
    for (std::size_t k = 0; k < n; ++k)
      if (hv[(k + 1) % n].pos <= hv[k].pos) ++descents;
    return descents == 1;
  };
  if (!cyclic_increasing(hits)) {
    std::reverse(loop.begin(), loop.end());
    for (auto& h : hits) h.pos = std::fmod(N - 1.0 - h.pos + N, N);
    if (!cyclic_increasing(hits))
      throw IssRejection(rules::kHole,
                         "the hole curve is not convex: it meets the lines to the face's vertices out of "
                         "order.");
  }
  const CurveId hole_id = m.new_curve(CurveInfo{sharp ? 1.0f : 0.0f, CurveKind::kDrawn});
  r.hole_curve = hole_id;
  std::vector<VertexIndex> hv(n);
  std::vector<Eigen::Vector2d> huv(n);
  for (std::size_t k = 0; k < n; ++k) {
    hv[k] = m.add_vertex(at_pos(loop, hits[k].pos));
    huv[k] = cuv + hits[k].along * (q.vertex_params[k] - cuv);
  }
  for (std::size_t k = 0; k + 1 < n; ++k)
    if ((m.vertex(hv[k]).position - m.vertex(hv[k + 1]).position).norm() < tol.merge)
      throw IssRejection(rules::kHole,
                         "two lines to the face's vertices meet the hole curve at the same place; draw "
                         "a larger hole.");
  // Radials: vertex k -> hole vertex k along the parameter line.
  std::vector<EdgeIndex> radial(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d from = m.vertex(fv[k]).position, to = m.vertex(hv[k]).position;
    const Eigen::Vector2d a = q.vertex_params[k], b = huv[k];
    const Eigen::Vector3d xa = q.patch.evaluate(a.x(), a.y()), xb = q.patch.evaluate(b.x(), b.y());
    const double len = std::max((to - from).norm(), (xb - xa).norm());
    const std::size_t np = std::max<std::size_t>(2, static_cast<std::size_t>(std::ceil(len / tol.spacing)) + 1);
    Points pts = q.patch.sample_segment(a, b, np);
    for (std::size_t i = 0; i < np; ++i) {
      const double t = static_cast<double>(i) / static_cast<double>(np - 1);
      pts[i] += (1.0 - t) * (from - xa) + t * (to - xb);
    }
    pts.front() = from;
    pts.back() = to;
    const CurveId id = m.new_curve(CurveInfo{0.0f, CurveKind::kGenerated});
    r.radials.push_back(id);
    radial[k] = m.add_edge(fv[k], hv[k], make_polyline(std::move(pts)), id);
  }
  // Hole arcs: hole vertex k -> k+1 along the drawn curve, refitted.
  std::vector<EdgeIndex> arc(n);
  for (std::size_t k = 0; k < n; ++k) {
    double a = hits[k].pos, b = hits[(k + 1) % n].pos;
    if (b <= a) b += N;
    Points between;
    for (long i = static_cast<long>(std::floor(a)) + 1; i <= static_cast<long>(std::ceil(b)) - 1; ++i)
      between.push_back(loop[static_cast<std::size_t>(i % static_cast<long>(loop.size()))]);
    const Points fit = fit_constrained_spline(between, m.vertex(hv[k]).position, m.vertex(hv[(k + 1) % n]).position,
                                              tol.span, tol.spacing, 0.0, 0.0);
    arc[k] = m.add_edge(hv[k], hv[(k + 1) % n], make_polyline(fit), hole_id);
  }
  // The face becomes n quads [side k, radial k+1, arc k backwards, radial k backwards].
  const auto sides = m.face(face).edges;
  std::vector<std::vector<FaceEdge>> quads;
  for (std::size_t k = 0; k < n; ++k)
    quads.push_back({sides[k], {radial[(k + 1) % n], false}, {arc[k], true}, {radial[k], true}});
  m.set_face_edges(face, quads[0]);
  for (std::size_t k = 1; k < n; ++k) m.add_face(quads[k]);
  return r;
}

HoleResult hole_across(const PolylineMesh& mesh, const detail::PreparedCurve& c, const IssTolerances& tol, bool snap,
                       bool sharp) {
  HoleResult r;
  r.mesh = mesh;
  PolylineMesh& m = r.mesh;
  r.hole_curve = m.new_curve(CurveInfo{sharp ? 1.0f : 0.0f, CurveKind::kDrawn});
  detail::InsertCounts counts;
  detail::insert_prepared(m, c, r.hole_curve, tol, snap, false, false, counts, 2);
  r.crossings = counts.crossings;
  // Faces inside the hole curve: every edge not on the hole curve projects inside it.
  Points loop = c.points;
  const Plane pl = fit_plane(loop);
  std::vector<Eigen::Vector2d> poly;
  for (const auto& p : loop) poly.push_back(pl.project(p));
  std::vector<FaceIndex> inner;
  for (FaceIndex f = 0; f < m.n_faces(); ++f) {
    bool has_other = false, all_inside = true;
    for (const auto& fe : m.face(f).edges) {
      if (m.edge(fe.edge).curve == r.hole_curve) continue;
      has_other = true;
      const auto& pts = m.edge_polyline(fe.edge).points;
      all_inside = all_inside && signed_distance_to_polygon(poly, pl.project(pts[pts.size() / 2])) > 0.0;
    }
    if (has_other && all_inside) inner.push_back(f);
  }
  if (inner.empty())
    throw IssRejection(rules::kHole, "no face lies inside the hole curve; a hole must enclose part of the surface.");
  r.faces_removed = inner.size();
  m.remove_faces(inner);
  for (auto e : m.curve_edges(r.hole_curve))
    if (m.edge(e).face_count() != 1)
      throw IssRejection(rules::kHole,
                         "the hole curve must run inside the surface all round (part of it runs outside "
                         "the faces or does not separate the hole from the rest).");
  detail::remove_unused(m, rules::kHole, "this hole");
  for (FaceIndex f = 0; f < m.n_faces(); ++f)
    if (m.face(f).edges.size() < 3)
      throw IssRejection(rules::kRule1,
                         "rule 1: the hole curve crosses a polyline twice outside the hole and would "
                         "leave a two-sided face; draw the hole across different polylines.");
  detail::dissolve_split_points(m);
  return r;
}

}  // namespace

HoleResult create_hole(const PolylineMesh& mesh, const CurveInput& hole, const IssTolerances& tol,
                       const InsertOptions& options) {
  detail::check_points(hole.points, "the hole curve");
  if (mesh.n_faces() == 0) throw IssRejection(rules::kHole, "there is no surface to cut a hole in.");
  auto c = detail::prepare_curve(hole.points, hole.closed.value_or(true), tol);
  if (!c.closed) throw IssRejection(rules::kHole, "the hole curve must be closed.");
  if (c.length < 6 * tol.intersect)
    throw IssRejection(rules::kTooShort,
                       "the hole curve is " + mm(c.length) + " long, shorter than " + mm(6 * tol.intersect) + ".");
  // Zero or more crossings?
  bool touches = false;
  const detail::SegmentGrid grid(mesh, 2 * tol.intersect);
  for (const auto& p : c.points)
    if (grid.nearest(p, tol.intersect).distance <= tol.intersect) {
      touches = true;
      break;
    }
  HoleResult r = touches ? hole_across(mesh, c, tol, options.snap.value_or(tol.snap_mode), hole.sharp)
                         : hole_in_face(mesh, c, tol, hole.sharp);
  r.mesh.prune_curves();
  detail::check_result(r.mesh, "hole creation");
  return r;
}

}  // namespace fires::geometry::iss
