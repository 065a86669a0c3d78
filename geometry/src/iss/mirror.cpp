// The mirroring tool (§5.1.1).
#include "fires/geometry/iss/mirror.hpp"

#include <algorithm>
#include <cmath>

#include "network_edit.hpp"

namespace fires::geometry::iss {

namespace {

Eigen::Vector3d reflect(const MirroredCurve& c, const Eigen::Vector3d& p) {
  return p - 2.0 * (p - c.axis_point).dot(c.mirror_normal) * c.mirror_normal;
}

}  // namespace

MirroredCurve mirror_curve(const Points& raw, const IssTolerances& tol) {
  detail::check_points(raw, "the half curve");
  const Points pts = drop_close_points(raw, 1e-9);
  const Plane pl = fit_plane(pts);
  if (!(pl.spread(1) > 1e-6 * pl.spread(0)))
    throw IssRejection(rules::kMirror, "the half curve is nearly straight: it spans no plane to mirror it in.");
  MirroredCurve c;
  c.plane_normal = pl.normal;
  Points proj;
  for (const auto& p : pts) proj.push_back(p - pl.height(p) * pl.normal);
  const Eigen::Vector3d a = proj.front(), b = proj.back();
  if ((b - a).norm() <= tol.intersect)
    throw IssRejection(rules::kMirror, "the ends of the half curve are " + detail::mm((b - a).norm()) +
                                           " apart (at least " + detail::mm(tol.intersect) +
                                           "): they define the symmetry axis and must be distinct.");
  c.axis_point = a;
  c.axis_direction = (b - a).normalized();
  c.mirror_normal = pl.normal.cross(c.axis_direction).normalized();
  // The half must stay on one side of the axis.
  double lo = 0.0, hi = 0.0;
  for (const auto& p : proj) {
    const double s = (p - a).dot(c.mirror_normal);
    lo = std::min(lo, s);
    hi = std::max(hi, s);
  }
  if (lo < -tol.intersect && hi > tol.intersect)
    throw IssRejection(rules::kMirror,
                       "the half curve crosses its own symmetry axis (the line through its ends); the "
                       "mirrored curve would cross itself.");
  const Points half = resample(proj, tol.spacing);
  c.points = half;
  c.half_points = half.size();
  for (std::size_t i = half.size() - 2; i >= 1; --i) c.points.push_back(reflect(c, half[i]));
  return c;
}

MirrorResult mirror(const PolylineMesh& mesh, const CurveInput& input, const IssTolerances& tol,
                    const InsertOptions& options) {
  MirrorResult r;
  r.curve = mirror_curve(input.points, tol);
  const MirroredCurve& mc = r.curve;
  InsertResult& ins = r.insert;
  ins.mesh = mesh;
  PolylineMesh& m = ins.mesh;
  ins.curve = m.new_curve(CurveInfo{input.sharp ? 1.0f : 0.0f, CurveKind::kDrawn});
  detail::PreparedCurve closed;
  closed.points = mc.points;
  closed.closed = true;
  closed.length = polyline_length(mc.points) + (mc.points.back() - mc.points.front()).norm();
  closed.corners = find_corners(closed.points, true, tol.corner_arm, tol.corner_angle);
  bool new_surface = m.n_edges() == 0;
  if (!new_surface) {
    detail::PreparedCurve probe = closed;
    // A closed curve away from the network and from every face starts a new surface.
    bool far = true;
    const detail::SegmentGrid grid(m, 2 * tol.intersect);
    for (const auto& p : probe.points)
      if (grid.nearest(p, tol.intersect).distance <= tol.intersect) {
        far = false;
        break;
      }
    if (far) {
      Points loop = closed.points;
      loop.push_back(loop.front());
      bool inside = false;
      for (FaceIndex f = 0; f < m.n_faces() && !inside; ++f)
        inside = detail::boxes_overlap(m, f, loop, tol.intersect) && detail::classify_piece(m, f, loop, tol).inside;
      new_surface = !inside;
    }
  }
  if (!new_surface) {
    detail::InsertCounts counts;
    detail::insert_prepared(m, closed, ins.curve, tol, options.snap.value_or(tol.snap_mode), true, true, counts);
    ins.crossings = counts.crossings;
    ins.face_splits = counts.face_splits;
    ins.closure_faces = counts.closure_faces;
    ins.dissolved = counts.dissolved;
  } else {
    // A symmetric boundary: split points on the half (its corners, or its middle) and their
    // reflections; the reflected half's polylines are the reflections of the fitted ones.
    const Points half(mc.points.begin(), mc.points.begin() + static_cast<long>(mc.half_points));
    const std::size_t last = half.size() - 1;
    std::vector<std::size_t> cuts;
    for (auto k : find_corners(half, false, tol.corner_arm, tol.corner_angle))
      if (k > 0 && k < last) cuts.push_back(k);
    const bool artificial = cuts.empty();
    if (artificial) cuts.push_back(last / 2);
    if (cuts.front() == 0 || cuts.back() == last)
      throw IssRejection(rules::kMirror, "the half curve is too short to mirror.");
    auto turning_at_axis = [&](std::size_t end) {
      const auto arc = arc_lengths(half);
      const double s = end == 0 ? std::min(tol.corner_arm, arc.back()) : std::max(0.0, arc.back() - tol.corner_arm);
      const Eigen::Vector3d t = point_at_arc_length(half, arc, s) - half[end];
      const Eigen::Vector3d tr = t - 2.0 * t.dot(mc.mirror_normal) * mc.mirror_normal;
      return M_PI - std::acos(std::clamp(t.normalized().dot(tr.normalized()), -1.0, 1.0));
    };
    std::vector<std::size_t> split{0};
    split.insert(split.end(), cuts.begin(), cuts.end());
    split.push_back(last);
    std::vector<VertexIndex> v;  // on the half, then the reflections of the inner ones
    for (std::size_t i = 0; i < split.size(); ++i) {
      bool corner = !artificial;
      if (i == 0) corner = turning_at_axis(0) > tol.corner_angle;
      if (i + 1 == split.size()) corner = turning_at_axis(last) > tol.corner_angle;
      v.push_back(m.add_vertex(half[split[i]], corner));
    }
    std::vector<VertexIndex> vr(split.size());
    vr.front() = v.front();
    vr.back() = v.back();
    for (std::size_t i = 1; i + 1 < split.size(); ++i) vr[i] = m.add_vertex(reflect(mc, half[split[i]]), !artificial);
    std::vector<FaceEdge> face, back;
    for (std::size_t i = 0; i + 1 < split.size(); ++i) {
      const Points between(half.begin() + static_cast<long>(split[i]) + 1,
                           half.begin() + static_cast<long>(split[i + 1]));
      const Points fit =
          fit_constrained_spline(between, half[split[i]], half[split[i + 1]], tol.span, tol.spacing, 0.0, 0.0);
      face.push_back({m.add_edge(v[i], v[i + 1], make_polyline(fit), ins.curve), false});
      Points rf;
      for (const auto& p : fit) rf.push_back(reflect(mc, p));
      rf.front() = m.vertex(vr[i]).position;
      rf.back() = m.vertex(vr[i + 1]).position;
      back.push_back({m.add_edge(vr[i], vr[i + 1], make_polyline(rf), ins.curve), true});
    }
    std::reverse(back.begin(), back.end());
    face.insert(face.end(), back.begin(), back.end());
    if (vector_area(mc.points).norm() < 0.02 * closed.length * closed.length / (4 * M_PI))
      throw IssRejection(rules::kMirror, "the mirrored curve encloses almost no area: the half curve hugs its axis.");
    m.add_face(std::move(face));
    ins.boundary = true;
    ins.dissolved = detail::dissolve_split_points(m);
  }
  m.prune_curves();
  detail::check_result(m, "mirroring");
  return r;
}

}  // namespace fires::geometry::iss
