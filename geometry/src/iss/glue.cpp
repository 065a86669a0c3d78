// Border gluing (§5.1.3, §5.2.3).
#include "fires/geometry/iss/glue.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <set>

#include "fires/geometry/iss/curve_geometry.hpp"
#include "network_edit.hpp"

namespace fires::geometry::iss {

namespace {

using detail::Crossing;
using detail::mm;

// The boundary loop a crossing lies on (-1 when not on a border).
int loop_of(const PolylineMesh& m, const std::vector<BoundaryLoop>& loops, const Crossing& x) {
  for (std::size_t l = 0; l < loops.size(); ++l)
    for (const auto& fe : loops[l]) {
      if (x.vertex == kNoIndex && fe.edge == x.edge) return static_cast<int>(l);
      if (x.vertex != kNoIndex && (m.edge(fe.edge).vertices[0] == x.vertex || m.edge(fe.edge).vertices[1] == x.vertex))
        return static_cast<int>(l);
    }
  return -1;
}

struct Ends {
  detail::PreparedCurve curve;
  Crossing start, end;
  int loop_start = -1, loop_end = -1;
};

Ends gluing_curve(const PolylineMesh& m, const CurveInput& in, const char* name, const IssTolerances& tol, bool snap) {
  detail::check_points(in.points, std::string("gluing curve ") + name);
  Ends r;
  r.curve = detail::prepare_curve(in.points, in.closed.value_or(false), tol);
  if (r.curve.closed) throw IssRejection(rules::kGlue, std::string("gluing curve ") + name + " must be open.");
  auto xs = detail::find_crossings(m, r.curve.points, false, tol, snap);
  const std::size_t n = r.curve.points.size();
  // The meeting at each end (docs/iss.md "Border gluing"). A tracked curve that starts on a
  // border lies within ε_int of the network for its first millimetres: of the border's
  // neighbouring pieces, of curves ending on it nearby (a small hole's radials), and the hand's
  // 1–3 mm offset and tremor make it run along them and flicker in and out of ε_int. So the
  // start's meeting is the stretch of contact holding the first point, grown by every contact
  // run that begins within ε_int of arc after the stretch so far ends (the gap find_crossings
  // clusters runs with); the end's likewise backwards. Its crossing is the nearest border crossing
  // (then the nearest at all). Any other contact is a touch in between, refused below.
  if (xs.size() > 2) {
    const auto arc = arc_lengths(r.curve.points);
    const double eps = tol.intersect;
    auto meeting = [&](bool at_start) {
      std::vector<char> in(xs.size(), 0);
      std::size_t lo = n - 1, hi = 0;  // curve points the meeting covers
      bool any = false;
      for (std::size_t k = 0; k < xs.size(); ++k)
        if (at_start ? xs[k].first == 0 : xs[k].last == n - 1) {
          in[k] = 1, any = true;
          lo = std::min(lo, xs[k].first), hi = std::max(hi, xs[k].last);
        }
      for (bool grown = any; grown;) {
        grown = false;
        for (std::size_t k = 0; k < xs.size(); ++k) {
          if (in[k]) continue;
          const bool joins = at_start ? (xs[k].first <= hi + 1 || arc[xs[k].first] - arc[hi] <= eps)
                                      : (xs[k].last + 1 >= lo || arc[lo] - arc[xs[k].last] <= eps);
          if (!joins) continue;
          in[k] = 1, grown = true;
          lo = std::min(lo, xs[k].first), hi = std::max(hi, xs[k].last);
        }
      }
      if (any && arc[hi] - arc[lo] > tol.max_contact)
        throw IssRejection(rules::kRunsAlong, std::string("gluing curve ") + name + " stays within " + mm(eps) +
                                                  " of the network for " + mm(arc[hi] - arc[lo]) + " at its " +
                                                  (at_start ? "start" : "end") +
                                                  " instead of leaving the border; draw away from it.");
      return std::make_pair(in, std::make_pair(lo, hi));
    };
    const auto [s_in, s_span] = meeting(true);
    const auto [e_in, e_span] = meeting(false);
    const auto loops = m.boundary_loops();
    // The crossing standing for a meeting; its contact run is the meeting's.
    auto representative = [&](const std::vector<char>& in, std::pair<std::size_t, std::size_t> span) {
      std::optional<Crossing> best;
      bool best_border = false;
      for (std::size_t k = 0; k < xs.size(); ++k) {
        if (!in[k]) continue;
        const bool border = loop_of(m, loops, xs[k]) >= 0;
        if (!best || (border && !best_border) || (border == best_border && xs[k].distance < best->distance))
          best = xs[k], best_border = border;
      }
      if (best) best->first = span.first, best->last = span.second;
      return best;
    };
    bool overlap = false;  // the curve never leaves the network: no meetings to merge
    for (std::size_t k = 0; k < xs.size(); ++k) overlap = overlap || (s_in[k] && e_in[k]);
    const auto s = representative(s_in, s_span), e = representative(e_in, e_span);
    if (s && e && !overlap) {
      std::vector<Crossing> kept{*s};
      for (std::size_t k = 0; k < xs.size(); ++k)
        if (!s_in[k] && !e_in[k]) kept.push_back(xs[k]);
      kept.push_back(*e);
      xs = std::move(kept);
    }
  }
  if (xs.empty() || xs.front().first != 0)
    throw IssRejection(rules::kOffNetwork, std::string("gluing curve ") + name + " starts " +
                                               mm(detail::distance_to_network(m, r.curve.points.front())) +
                                               " from the network (at most " + mm(tol.intersect) + ").");
  if (xs.back().last != n - 1)
    throw IssRejection(rules::kOffNetwork, std::string("gluing curve ") + name + " ends " +
                                               mm(detail::distance_to_network(m, r.curve.points.back())) +
                                               " from the network (at most " + mm(tol.intersect) + ").");
  if (xs.size() != 2)
    throw IssRejection(rules::kGlue, std::string("gluing curve ") + name + " must run from one border to the other " +
                                         "without touching the network in between (it meets it " +
                                         std::to_string(xs.size()) + " times).");
  r.start = xs.front();
  r.end = xs.back();
  const auto loops = m.boundary_loops();
  r.loop_start = loop_of(m, loops, r.start);
  r.loop_end = loop_of(m, loops, r.end);
  if (r.loop_start < 0 || r.loop_end < 0)
    throw IssRejection(rules::kGlue, std::string("gluing curve ") + name + " must start and end on borders of the " +
                                         "surface (on " +
                                         detail::curve_name(r.loop_start < 0 ? r.start.curve : r.end.curve) +
                                         " it is inside the surface).");
  if (r.loop_start == r.loop_end)
    throw IssRejection(rules::kGlue, std::string("gluing curve ") + name + " starts and ends on the same border; " +
                                         "gluing joins two different borders (a curve across one border is a closure: "
                                         "use insert).");
  return r;
}

double distance_to_pieces(const PolylineMesh& m, const std::vector<FaceEdge>& piece, const Eigen::Vector3d& p) {
  double d = std::numeric_limits<double>::infinity();
  for (const auto& fe : piece) d = std::min(d, closest_on_polyline(m.edge_polyline(fe.edge).points, p).distance);
  return d;
}

// Vertices of one connected component.
std::vector<FaceIndex> component_faces(const PolylineMesh& m, VertexIndex seed) {
  std::vector<char> seen(m.n_vertices(), 0);
  std::vector<VertexIndex> stack{seed};
  seen[seed] = 1;
  while (!stack.empty()) {
    const VertexIndex v = stack.back();
    stack.pop_back();
    for (auto e : m.vertex(v).edges) {
      const VertexIndex w = m.opposite_vertex(e, v);
      if (!seen[w]) seen[w] = 1, stack.push_back(w);
    }
  }
  std::vector<FaceIndex> out;
  for (FaceIndex f = 0; f < m.n_faces(); ++f)
    if (seen[m.start_vertex(m.face(f).edges.front())]) out.push_back(f);
  return out;
}

bool same_component(const PolylineMesh& m, VertexIndex a, VertexIndex b) {
  const auto fa = component_faces(m, a);
  for (auto f : fa)
    for (auto v : m.face_vertices(f))
      if (v == b) return true;
  return false;
}

}  // namespace

GlueResult glue_borders(const PolylineMesh& mesh, const GlueInput& in, const IssTolerances& tol,
                        const InsertOptions& options) {
  const bool snap = options.snap.value_or(tol.snap_mode);
  for (const auto& h : in.halves)
    if (!h.allFinite()) throw IssRejection(rules::kGlue, "a half selection point has a non-finite coordinate.");
  Ends c1 = gluing_curve(mesh, in.c1, "C1", tol, snap);
  Ends c2 = gluing_curve(mesh, in.c2, "C2", tol, snap);
  const int b1 = c1.loop_start, b2 = c1.loop_end;
  if (!((c2.loop_start == b1 && c2.loop_end == b2) || (c2.loop_start == b2 && c2.loop_end == b1)))
    throw IssRejection(rules::kGlue, "gluing curve C2 must join the same two borders as C1.");
  const bool c2_reversed = c2.loop_start == b2;

  GlueResult r;
  r.mesh = mesh;
  PolylineMesh& m = r.mesh;
  r.c1 = m.new_curve(CurveInfo{in.c1.sharp ? 1.0f : 0.0f, CurveKind::kDrawn});
  r.c2 = m.new_curve(CurveInfo{in.c2.sharp ? 1.0f : 0.0f, CurveKind::kDrawn});
  const auto vx = detail::realize_crossings(m, {c1.start, c1.end, c2.start, c2.end});
  const VertexIndex a1 = vx[0], bb1 = vx[1];
  const VertexIndex a2 = c2_reversed ? vx[3] : vx[2], bb2 = c2_reversed ? vx[2] : vx[3];
  if (a1 == a2 || bb1 == bb2)
    throw IssRejection(rules::kGlue, "C1 and C2 meet a border at the same point; they must bound the two halves.");
  // Before the gluing curves connect them: one surface or two?
  const bool one_surface = same_component(m, a1, bb1);
  const std::vector<FaceIndex> second_surface = one_surface ? std::vector<FaceIndex>{} : component_faces(m, bb1);
  auto piece_of = [&](const Ends& e, VertexIndex from, VertexIndex to, CurveId id) {
    std::vector<std::size_t> corners;
    const Points s = detail::points_between(e.curve, e.start.curve_pos, e.end.curve_pos, &corners, tol);
    return detail::add_piece(m, from, to, s, corners, id, tol);
  };
  const auto p1 = piece_of(c1, a1, bb1, r.c1);  // a1 -> b1
  std::vector<FaceEdge> p2 = piece_of(c2, c2_reversed ? bb2 : a2, c2_reversed ? a2 : bb2, r.c2);
  if (c2_reversed) {  // walk it a2 -> b2
    std::reverse(p2.begin(), p2.end());
    for (auto& fe : p2) fe.reversed = !fe.reversed;
  }
  auto reversed = [](std::vector<FaceEdge> p) {
    std::reverse(p.begin(), p.end());
    for (auto& fe : p) fe.reversed = !fe.reversed;
    return p;
  };
  // Border pieces, walked against the existing faces.
  struct Arcs {
    std::vector<FaceEdge> alpha, alpha2, beta, beta2;  // a1->a2, a2->a1, b1->b2, b2->b1
  };
  auto arcs = [&]() {
    Arcs A;
    const auto loops = m.boundary_loops();
    auto cut = [&](VertexIndex x, VertexIndex y, std::vector<FaceEdge>& xy, std::vector<FaceEdge>& yx) {
      for (const auto& loop : loops) {
        std::size_t ix = loop.size(), iy = loop.size();
        for (std::size_t i = 0; i < loop.size(); ++i) {
          if (m.start_vertex(loop[i]) == x && ix == loop.size()) ix = i;
          if (m.start_vertex(loop[i]) == y && iy == loop.size()) iy = i;
        }
        if (ix == loop.size() || iy == loop.size()) continue;
        for (std::size_t i = ix; i != iy; i = (i + 1) % loop.size()) xy.push_back(loop[i]);
        for (std::size_t i = iy; i != ix; i = (i + 1) % loop.size()) yx.push_back(loop[i]);
        return true;
      }
      return false;
    };
    if (!cut(a1, a2, A.alpha, A.alpha2) || !cut(bb1, bb2, A.beta, A.beta2))
      throw IssRejection(rules::kGlue, "the ends of C1 and C2 do not lie on two borders of the surface.");
    return A;
  };
  Arcs A = arcs();
  // The person's half: which piece of each border the two points are nearest to.
  const bool pick_alpha = distance_to_pieces(m, A.alpha, in.halves[0]) <= distance_to_pieces(m, A.alpha2, in.halves[0]);
  const bool pick_beta = distance_to_pieces(m, A.beta, in.halves[1]) <= distance_to_pieces(m, A.beta2, in.halves[1]);
  const double d_sel =
      std::min({distance_to_pieces(m, A.alpha, in.halves[0]), distance_to_pieces(m, A.alpha2, in.halves[0])});
  const double d_sel2 =
      std::min({distance_to_pieces(m, A.beta, in.halves[1]), distance_to_pieces(m, A.beta2, in.halves[1])});
  if (d_sel > tol.select || d_sel2 > tol.select)
    throw IssRejection(rules::kGlue, "a half selection point lies " + mm(std::max(d_sel, d_sel2)) +
                                         " from its border (at most " + mm(tol.select) +
                                         "); point near a piece of each border.");
  // Orientation: f1 = alpha + C2 + beta2 + C1^-1 pairs alpha with beta2 (and alpha2 with beta).
  const bool consistent = pick_alpha != pick_beta;
  if (!consistent) {
    if (one_surface)
      throw IssRejection(rules::kGlue,
                         "the halves picked on the two borders do not bound the same half of the tube "
                         "(the tube would be twisted); pick the pieces of both borders on the same side "
                         "of C1 and C2.");
    // Two surfaces: flip the second one to fit.
    m.flip_faces(second_surface);
    r.flipped = true;
    A = arcs();
  }
  std::vector<FaceEdge> f1 = A.alpha, f2 = A.alpha2;
  f1.insert(f1.end(), p2.begin(), p2.end());
  f1.insert(f1.end(), A.beta2.begin(), A.beta2.end());
  const auto p1r = reversed(p1);
  f1.insert(f1.end(), p1r.begin(), p1r.end());
  f2.insert(f2.end(), p1.begin(), p1.end());
  f2.insert(f2.end(), A.beta.begin(), A.beta.end());
  const auto p2r = reversed(p2);
  f2.insert(f2.end(), p2r.begin(), p2r.end());
  r.faces[0] = m.add_face(std::move(f1));
  r.faces[1] = m.add_face(std::move(f2));
  detail::dissolve_split_points(m);
  m.prune_curves();
  detail::check_result(m, "border gluing");
  return r;
}

}  // namespace fires::geometry::iss
