// The skinning tool (§5.1.4, §5.2.4).
#include "fires/geometry/iss/skin.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "network_edit.hpp"

namespace fires::geometry::iss {

namespace {

using detail::mm;

struct Contact {
  double spine_pos = 0.0;    // index + fraction on the spine
  double profile_pos = 0.0;  // index + fraction on the closed profile
};

// Contact runs of an open curve with a closed polyline, one best pair per run.
std::vector<Contact> contacts(const Points& spine, const Points& profile, double eps) {
  Points closed = profile;
  closed.push_back(profile.front());
  const detail::SegmentGrid grid({&closed}, 2 * eps);
  std::vector<char> near(spine.size(), 0);
  for (std::size_t j = 0; j < spine.size(); ++j) near[j] = grid.nearest(spine[j], eps).distance <= eps;
  std::vector<Contact> out;
  for (std::size_t j = 0; j < spine.size();) {
    if (!near[j]) {
      ++j;
      continue;
    }
    std::size_t k = j;
    while (k + 1 < spine.size() && near[k + 1]) ++k;
    double best = std::numeric_limits<double>::infinity();
    Contact c;
    for (std::size_t s = (j > 0 ? j - 1 : 0); s + 1 < spine.size() && s <= k; ++s)
      for (std::size_t i = 0; i + 1 < closed.size(); ++i) {
        double u = 0, t = 0;
        const double d = segment_segment(spine[s], spine[s + 1], closed[i], closed[i + 1], &u, &t);
        if (d < best) {
          best = d;
          c.spine_pos = static_cast<double>(s) + u;
          c.profile_pos = static_cast<double>(i) + t;
        }
      }
    out.push_back(c);
    j = k + 1;
  }
  return out;
}

Eigen::Vector3d at_pos(const Points& loop, double pos) {
  const std::size_t n = loop.size();
  const auto i = static_cast<std::size_t>(std::floor(pos)) % n;
  const double f = pos - std::floor(pos);
  return loop[i] + f * (loop[(i + 1) % n] - loop[i]);
}

// d = (start + end)/2 − middle of a half given as points from A to B.
Eigen::Vector3d half_direction(const Points& half) {
  const auto arc = arc_lengths(half);
  const Eigen::Vector3d mid = point_at_arc_length(half, arc, 0.5 * arc.back());
  const Eigen::Vector3d d = 0.5 * (half.front() + half.back()) - mid;
  return d.norm() > 0 ? d.normalized() : d;
}

std::vector<FaceEdge> walked_backwards(std::vector<FaceEdge> p) {
  std::reverse(p.begin(), p.end());
  for (auto& fe : p) fe.reversed = !fe.reversed;
  return p;
}

}  // namespace

SkinResult skin(const PolylineMesh& mesh, const SkinInput& in, const IssTolerances& tol) {
  const double eps = tol.intersect;
  const std::size_t n = in.profiles.size();
  if (n < 2) throw IssRejection(rules::kSkin, "skinning needs at least two profiles (got " + std::to_string(n) + ").");
  std::vector<detail::PreparedCurve> prof;
  for (std::size_t i = 0; i < n; ++i) {
    detail::check_points(in.profiles[i].points, "profile " + std::to_string(i + 1));
    auto c = detail::prepare_curve(in.profiles[i].points, in.profiles[i].closed, tol);
    if (!c.closed) throw IssRejection(rules::kSkin, "profile " + std::to_string(i + 1) + " is not closed.");
    prof.push_back(std::move(c));
  }
  std::array<detail::PreparedCurve, 2> sp;
  for (int s = 0; s < 2; ++s) {
    detail::check_points(in.spines[static_cast<std::size_t>(s)].points, "spine " + std::to_string(s + 1));
    sp[static_cast<std::size_t>(s)] = detail::prepare_curve(in.spines[static_cast<std::size_t>(s)].points, false, tol);
  }
  // Away from the existing network.
  if (mesh.n_edges() > 0) {
    const detail::SegmentGrid grid(mesh, 2 * eps);
    auto touching = [&](const Points& pts, const std::string& what) {
      for (std::size_t i = 0; i < pts.size(); ++i)
        if (grid.nearest(pts[i], eps).distance <= eps)
          throw IssRejection(rules::kSkin, what +
                                               " touches the existing network; a skinned surface is a new surface "
                                               "(join it with glue).");
    };
    for (std::size_t i = 0; i < n; ++i) touching(prof[i].points, "profile " + std::to_string(i + 1));
    touching(sp[0].points, "spine 1");
    touching(sp[1].points, "spine 2");
  }
  // Each spine crosses each profile once.
  std::array<std::vector<Contact>, 2> hit;
  for (int s = 0; s < 2; ++s)
    for (std::size_t i = 0; i < n; ++i) {
      const auto cs = contacts(sp[static_cast<std::size_t>(s)].points, prof[i].points, eps);
      if (cs.size() != 1)
        throw IssRejection(rules::kSkin, "spine " + std::to_string(s + 1) + " meets profile " + std::to_string(i + 1) +
                                             " " + std::to_string(cs.size()) + " times (exactly once, within " +
                                             mm(eps) + ").");
      hit[static_cast<std::size_t>(s)].push_back(cs[0]);
    }
  // Profile order along spine 1; spine 2 must follow it (or run the other way).
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return hit[0][a].spine_pos < hit[0][b].spine_pos; });
  auto increasing = [&](int s) {
    for (std::size_t k = 1; k < n; ++k)
      if (!(hit[static_cast<std::size_t>(s)][order[k]].spine_pos >
            hit[static_cast<std::size_t>(s)][order[k - 1]].spine_pos))
        return false;
    return true;
  };
  if (!increasing(1)) {
    const double N = static_cast<double>(sp[1].points.size() - 1);
    std::reverse(sp[1].points.begin(), sp[1].points.end());
    for (auto& c : sp[1].corners) c = sp[1].points.size() - 1 - c;
    std::sort(sp[1].corners.begin(), sp[1].corners.end());
    for (auto& c : hit[1]) c.spine_pos = N - c.spine_pos;
    if (!increasing(1))
      throw IssRejection(rules::kSkin,
                         "the two spines cross the profiles in different orders; both must cross the same "
                         "sequence of profiles.");
  }
  SkinResult r;
  // Dihedral angles between consecutive profile planes, normals oriented along the spine.
  std::vector<Plane> planes;
  for (auto i : order) planes.push_back(fit_plane(prof[i].points));
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d along =
        k + 1 < n ? planes[k + 1].origin - planes[k].origin : planes[k].origin - planes[k - 1].origin;
    if (planes[k].normal.dot(along) < 0) planes[k].normal = -planes[k].normal;
  }
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const double ang = std::acos(std::clamp(planes[k].normal.dot(planes[k + 1].normal), -1.0, 1.0));
    r.dihedral.push_back(ang);
    if (ang >= M_PI / 2)
      throw IssRejection(rules::kSkin, "profiles " + std::to_string(order[k] + 1) + " and " +
                                           std::to_string(order[k + 1] + 1) + " lie on planes " +
                                           std::to_string(static_cast<int>(std::lround(ang * 180 / M_PI))) +
                                           " degrees apart; skinning pairs the halves correctly only below 90 degrees "
                                           "(§5.2.4).");
  }
  r.mesh = mesh;
  PolylineMesh& m = r.mesh;
  // Profiles split at the two spine crossings.
  std::vector<VertexIndex> A(n), B(n);
  std::vector<std::array<std::vector<FaceEdge>, 2>> halves(n);  // each walked A -> B
  std::vector<std::array<Eigen::Vector3d, 2>> dirs(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = order[k];
    const auto& c = prof[i];
    const CurveId id = m.new_curve(CurveInfo{in.profiles[i].sharp ? 1.0f : 0.0f, CurveKind::kDrawn});
    r.profiles.push_back(id);
    const double pa = hit[0][i].profile_pos, pb = hit[1][i].profile_pos;
    A[k] = m.add_vertex(at_pos(c.points, pa));
    B[k] = m.add_vertex(at_pos(c.points, pb));
    if ((m.vertex(A[k]).position - m.vertex(B[k]).position).norm() <= eps)
      throw IssRejection(rules::kSkin, "the two spines cross profile " + std::to_string(i + 1) +
                                           " at the same place; they must split it into two halves.");
    const double N = static_cast<double>(c.points.size());
    for (int h = 0; h < 2; ++h) {
      const double from = h == 0 ? pa : pb;
      double to = h == 0 ? pb : pa;
      if (to <= from) to += N;
      std::vector<std::size_t> corners;
      const Points between = detail::points_between(c, from, to, &corners, tol);
      const VertexIndex va = h == 0 ? A[k] : B[k], vb = h == 0 ? B[k] : A[k];
      const auto piece = detail::add_piece(m, va, vb, between, corners, id, tol, false, false);
      halves[k][static_cast<std::size_t>(h)] = h == 0 ? piece : walked_backwards(piece);
      Points pts{m.vertex(A[k]).position};
      if (h == 0)
        pts.insert(pts.end(), between.begin(), between.end());
      else
        pts.insert(pts.end(), between.rbegin(), between.rend());
      pts.push_back(m.vertex(B[k]).position);
      dirs[k][static_cast<std::size_t>(h)] = half_direction(pts);
    }
  }
  // Spine pieces between consecutive profiles (overshoot before the first and after the last
  // is dropped).
  std::array<std::vector<std::vector<FaceEdge>>, 2> spine_piece;
  for (int s = 0; s < 2; ++s) {
    const CurveId id =
        m.new_curve(CurveInfo{in.spines[static_cast<std::size_t>(s)].sharp ? 1.0f : 0.0f, CurveKind::kDrawn});
    r.spines[static_cast<std::size_t>(s)] = id;
    const auto& V = s == 0 ? A : B;
    for (std::size_t k = 0; k + 1 < n; ++k) {
      std::vector<std::size_t> corners;
      const Points between =
          detail::points_between(sp[static_cast<std::size_t>(s)], hit[static_cast<std::size_t>(s)][order[k]].spine_pos,
                                 hit[static_cast<std::size_t>(s)][order[k + 1]].spine_pos, &corners, tol);
      spine_piece[static_cast<std::size_t>(s)].push_back(
          detail::add_piece(m, V[k], V[k + 1], between, corners, id, tol));
    }
  }
  // Faces, section by section. `a` is the half of P_k walked A -> B by the first face of the
  // section (orientation carries over from the previous section).
  std::size_t a = 0;
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const auto& di = dirs[k];
    const auto& dj = dirs[k + 1];
    // The half of P_{k+1} that goes with half `a` of P_k: largest dot product of the pairings.
    const double straight = std::max(di[0].dot(dj[0]), di[1].dot(dj[1]));
    const double crossed = std::max(di[0].dot(dj[1]), di[1].dot(dj[0]));
    const std::size_t b = straight >= crossed ? a : 1 - a;
    std::vector<FaceEdge> x = halves[k][a];
    const auto& s1 = spine_piece[0][k];
    const auto& s2 = spine_piece[1][k];
    x.insert(x.end(), s2.begin(), s2.end());
    const auto hb = walked_backwards(halves[k + 1][b]);
    x.insert(x.end(), hb.begin(), hb.end());
    const auto s1b = walked_backwards(s1);
    x.insert(x.end(), s1b.begin(), s1b.end());
    std::vector<FaceEdge> y = s1;
    y.insert(y.end(), halves[k + 1][1 - b].begin(), halves[k + 1][1 - b].end());
    const auto s2b = walked_backwards(s2);
    y.insert(y.end(), s2b.begin(), s2b.end());
    const auto ha = walked_backwards(halves[k][1 - a]);
    y.insert(y.end(), ha.begin(), ha.end());
    m.add_face(std::move(x));
    m.add_face(std::move(y));
    r.faces += 2;
    // X walked P_{k+1}'s half b backwards (and Y the other half forwards): the next section's
    // first face walks half b forwards.
    a = b;
  }
  m.prune_curves();
  detail::check_result(m, "skinning");
  return r;
}

}  // namespace fires::geometry::iss
