// Building blocks shared by the ISS tools (see network_edit.hpp).
#include "network_edit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

namespace fires::geometry::iss::detail {

std::string mm(double metres) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.1f mm", metres * 1000.0);
  return buf;
}

std::string curve_name(CurveId id) { return "curve " + std::to_string(id); }

std::string curve_of_edge(const PolylineMesh& mesh, EdgeIndex e) { return curve_name(mesh.edge(e).curve); }

void check_points(const Points& points, const std::string& what) {
  if (points.size() < 2)
    throw IssRejection(rules::kBadCurve,
                       what + " has " + std::to_string(points.size()) + " point(s); a curve needs at least two.");
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!points[i].allFinite())
      throw IssRejection(rules::kBadCurve, what + " has a non-finite coordinate at point " + std::to_string(i) + ".");
}

namespace {

struct Box {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  void add(const Eigen::Vector3d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  bool contains(const Eigen::Vector3d& p, double pad) const {
    return (p.array() >= lo.array() - pad).all() && (p.array() <= hi.array() + pad).all();
  }
  bool overlaps(const Box& o, double pad) const {
    return (lo.array() - pad <= o.hi.array()).all() && (o.lo.array() <= hi.array() + pad).all();
  }
};

Box box_of(const Points& p) {
  Box b;
  for (const auto& q : p) b.add(q);
  return b;
}

// Distance from p to a polyline with per-block boxes (blocks of 16 segments).
struct IndexedPolyline {
  const Points* pts = nullptr;
  std::vector<Box> blocks;
  Box all;
  explicit IndexedPolyline(const Points& p) : pts(&p) {
    for (std::size_t i = 0; i + 1 < p.size(); i += 16) {
      Box b;
      for (std::size_t j = i; j <= std::min(i + 16, p.size() - 1); ++j) b.add(p[j]);
      blocks.push_back(b);
      all.add(b.lo);
      all.add(b.hi);
    }
  }
  // Closest point within `limit` (distance > limit when none).
  PolylinePoint closest(const Eigen::Vector3d& q, double limit) const {
    PolylinePoint best;
    best.distance = std::numeric_limits<double>::infinity();
    const Points& p = *pts;
    for (std::size_t b = 0; b < blocks.size(); ++b) {
      if (!blocks[b].contains(q, std::min(limit, best.distance))) continue;
      const std::size_t i0 = b * 16, i1 = std::min(i0 + 16, p.size() - 1);
      for (std::size_t i = i0; i < i1; ++i) {
        const Eigen::Vector3d d = p[i + 1] - p[i];
        const double l2 = d.squaredNorm();
        const double t = l2 > 0.0 ? std::clamp((q - p[i]).dot(d) / l2, 0.0, 1.0) : 0.0;
        const Eigen::Vector3d c = p[i] + t * d;
        const double dist = (c - q).norm();
        if (dist < best.distance) best = {dist, i, t, c};
      }
    }
    return best;
  }
};

}  // namespace

namespace {
std::int64_t cell_of(double x, double cell) { return static_cast<std::int64_t>(std::floor(x / cell)); }
std::uint64_t cell_key(std::int64_t x, std::int64_t y, std::int64_t z) {
  // 21 bits per axis (cells of 16 mm cover ±16 km).
  auto u = [](std::int64_t v) { return static_cast<std::uint64_t>(v + (1 << 20)) & 0x1fffff; };
  return (u(x) << 42) | (u(y) << 21) | u(z);
}
}  // namespace

SegmentGrid::SegmentGrid(const std::vector<const Points*>& polylines, double cell) : polylines_(polylines) {
  build(cell);
}

SegmentGrid::SegmentGrid(const PolylineMesh& mesh, double cell) {
  for (const auto& e : mesh.edges()) polylines_.push_back(&mesh.polyline(e.polyline).points);
  build(cell);
}

void SegmentGrid::build(double cell) {
  cell_ = cell;
  for (std::uint32_t k = 0; k < polylines_.size(); ++k) {
    const Points& p = *polylines_[k];
    for (std::uint32_t i = 0; i + 1 < p.size(); ++i) {
      const auto id = static_cast<std::uint32_t>(segments_.size());
      segments_.push_back({k, i});
      const Eigen::Vector3d lo = p[i].cwiseMin(p[i + 1]), hi = p[i].cwiseMax(p[i + 1]);
      for (auto x = cell_of(lo.x(), cell); x <= cell_of(hi.x(), cell); ++x)
        for (auto y = cell_of(lo.y(), cell); y <= cell_of(hi.y(), cell); ++y)
          for (auto z = cell_of(lo.z(), cell); z <= cell_of(hi.z(), cell); ++z) cells_[cell_key(x, y, z)].push_back(id);
    }
  }
  for (std::size_t b = 0; b * 16 < segments_.size(); ++b) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (std::size_t id = b * 16; id < std::min<std::size_t>(segments_.size(), (b + 1) * 16); ++id) {
      const auto [k, i] = segments_[id];
      const Points& p = *polylines_[k];
      lo = lo.cwiseMin(p[i]).cwiseMin(p[i + 1]);
      hi = hi.cwiseMax(p[i]).cwiseMax(p[i + 1]);
    }
    blocks_.push_back({lo, hi});
  }
}

SegmentGrid::Hit SegmentGrid::nearest(const Eigen::Vector3d& q, double max_distance) const {
  Hit best;
  if (!(max_distance <= 16 * cell_)) {  // a far reach (or unbounded): blocks nearest first
    std::vector<std::pair<double, std::size_t>> order;
    order.reserve(blocks_.size());
    for (std::size_t b = 0; b < blocks_.size(); ++b) {
      const Eigen::Vector3d d = (blocks_[b].first - q).cwiseMax(q - blocks_[b].second).cwiseMax(0.0);
      order.push_back({d.norm(), b});
    }
    std::sort(order.begin(), order.end());
    for (const auto& [lower, b] : order) {
      if (lower >= best.distance) break;
      const std::size_t end = std::min<std::size_t>(segments_.size(), (b + 1) * 16);
      for (std::size_t id = b * 16; id < end; ++id) {
        const auto [k, i] = segments_[id];
        const Points& p = *polylines_[k];
        const Eigen::Vector3d d = p[i + 1] - p[i];
        const double l2 = d.squaredNorm();
        const double t = l2 > 0 ? std::clamp((q - p[i]).dot(d) / l2, 0.0, 1.0) : 0.0;
        const Eigen::Vector3d c = p[i] + t * d;
        const double dist = (c - q).norm();
        if (dist < best.distance) best = {dist, k, i, t, c};
      }
    }
    if (!(best.distance <= max_distance)) best = Hit{};
    return best;
  }
  const auto x0 = cell_of(q.x() - max_distance, cell_), x1 = cell_of(q.x() + max_distance, cell_);
  const auto y0 = cell_of(q.y() - max_distance, cell_), y1 = cell_of(q.y() + max_distance, cell_);
  const auto z0 = cell_of(q.z() - max_distance, cell_), z1 = cell_of(q.z() + max_distance, cell_);
  for (auto x = x0; x <= x1; ++x)
    for (auto y = y0; y <= y1; ++y)
      for (auto z = z0; z <= z1; ++z) {
        const auto it = cells_.find(cell_key(x, y, z));
        if (it == cells_.end()) continue;
        for (auto id : it->second) {
          const auto [k, i] = segments_[id];
          const Points& p = *polylines_[k];
          const Eigen::Vector3d d = p[i + 1] - p[i];
          const double l2 = d.squaredNorm();
          const double t = l2 > 0 ? std::clamp((q - p[i]).dot(d) / l2, 0.0, 1.0) : 0.0;
          const Eigen::Vector3d c = p[i] + t * d;
          const double dist = (c - q).norm();
          if (dist < best.distance) best = {dist, k, i, t, c};
        }
      }
  if (best.distance > max_distance) best = Hit{};
  return best;
}

double distance_to_network(const PolylineMesh& mesh, const Eigen::Vector3d& p, EdgeIndex* edge) {
  double best = std::numeric_limits<double>::infinity();
  for (EdgeIndex e = 0; e < mesh.n_edges(); ++e) {
    const auto c = closest_on_polyline(mesh.edge_polyline(e).points, p);
    if (c.distance < best) {
      best = c.distance;
      if (edge) *edge = e;
    }
  }
  return best;
}

std::vector<Crossing> find_crossings(const PolylineMesh& mesh, const Points& c, bool closed, const IssTolerances& tol,
                                     bool snap) {
  const double eps = tol.intersect;
  const std::size_t n = c.size();
  const Box cbox = box_of(c);
  const auto arc = arc_lengths(c);
  // Contact runs per edge.
  struct Run {
    EdgeIndex edge;
    std::size_t first, last;
    Crossing pair;
  };
  std::vector<Run> runs;
  for (EdgeIndex e = 0; e < mesh.n_edges(); ++e) {
    const Points& P = mesh.edge_polyline(e).points;
    const IndexedPolyline ip(P);
    if (!ip.all.overlaps(cbox, eps)) continue;
    std::vector<char> near(n, 0);
    bool any = false;
    for (std::size_t j = 0; j < n; ++j) {
      if (!ip.all.contains(c[j], eps)) continue;
      if (ip.closest(c[j], eps).distance <= eps) near[j] = 1, any = true;
    }
    if (!any) continue;
    for (std::size_t j = 0; j < n;) {
      if (!near[j]) {
        ++j;
        continue;
      }
      // A run, bridging gaps of up to 2 ε_int of arc (noise makes the distance flicker around ε_int
      // at the edges of a shallow crossing).
      std::size_t k = j;
      while (true) {
        while (k + 1 < n && near[k + 1]) ++k;
        std::size_t g = k + 1;
        while (g < n && !near[g] && arc[g] - arc[k] <= 2 * eps) ++g;
        if (g < n && near[g] && arc[g] - arc[k] <= 2 * eps) {
          k = g;
          continue;
        }
        break;
      }
      // Best pair within the run: segment-segment distances of the curve's segments around the
      // run against the polyline's segments.
      Run r{e, j, k, {}};
      r.pair.distance = std::numeric_limits<double>::infinity();
      const std::size_t s0 = j > 0 ? j - 1 : 0, s1 = std::min(k + 1, n - 1);
      for (std::size_t s = s0; s < s1 || (s0 == s1 && s == s0); ++s) {
        const Eigen::Vector3d a0 = c[s], a1 = (s + 1 < n) ? c[s + 1] : c[s];
        for (std::size_t i = 0; i + 1 < P.size(); ++i) {
          double u = 0, t = 0;
          const double d = segment_segment(a0, a1, P[i], P[i + 1], &u, &t);
          if (d < r.pair.distance) {
            r.pair.distance = d;
            r.pair.curve_pos = static_cast<double>(s) + u;
            r.pair.curve_point = a0 + u * (a1 - a0);
            r.pair.where = {i, t};
            r.pair.point = P[i] + t * (P[i + 1] - P[i]);
          }
        }
        if (s0 == s1) break;
      }
      r.pair.edge = e;
      r.pair.curve = mesh.edge(e).curve;
      r.pair.first = j;
      r.pair.last = k;
      if (arc[k] - arc[j] > tol.max_contact)
        throw IssRejection(rules::kRunsAlong, "the curve runs along " + curve_of_edge(mesh, e) + " for " +
                                                  mm(arc[k] - arc[j]) + " (within " + mm(eps) +
                                                  ") instead of crossing it; draw across curves, not along them.");
      runs.push_back(r);
      j = k + 1;
    }
  }
  (void)closed;
  std::sort(runs.begin(), runs.end(), [](const Run& a, const Run& b) {
    return a.first != b.first ? a.first < b.first : a.pair.curve_pos < b.pair.curve_pos;
  });
  // Clusters of runs that overlap along the curve.
  std::vector<Crossing> out;
  for (std::size_t i = 0; i < runs.size();) {
    std::size_t j = i;
    std::size_t last = runs[i].last;
    while (j + 1 < runs.size() && (runs[j + 1].first <= last + 1 || arc[runs[j + 1].first] - arc[last] <= eps)) {
      ++j;
      last = std::max(last, runs[j].last);
    }
    std::vector<Run> cl(runs.begin() + static_cast<long>(i), runs.begin() + static_cast<long>(j) + 1);
    i = j + 1;
    std::set<EdgeIndex> edges;
    for (const auto& r : cl) edges.insert(r.edge);
    std::vector<Crossing> resolved;
    if (edges.size() > 1) {
      // Several polylines at one place: through their common vertex when the curve passes near it.
      std::map<VertexIndex, int> count;
      for (auto e : edges)
        for (auto v : mesh.edge(e).vertices) count[v]++;
      VertexIndex best = kNoIndex;
      double best_d = std::numeric_limits<double>::infinity();
      double best_pos = 0.0;
      Eigen::Vector3d best_pt = Eigen::Vector3d::Zero();
      for (const auto& [v, k] : count) {
        if (k != static_cast<int>(edges.size())) continue;
        const Eigen::Vector3d vp = mesh.vertex(v).position;
        for (std::size_t s = cl.front().first > 0 ? cl.front().first - 1 : 0; s + 1 < n && s <= last; ++s) {
          double u = 0, t = 0;
          const double d = segment_segment(c[s], c[s + 1], vp, vp, &u, &t);
          if (d < best_d) {
            best_d = d;
            best = v;
            best_pos = static_cast<double>(s) + u;
            best_pt = c[s] + u * (c[s + 1] - c[s]);
          }
        }
      }
      if (best != kNoIndex && best_d <= eps + tol.snap) {
        Crossing x;
        x.vertex = best;
        x.point = mesh.vertex(best).position;
        x.curve_pos = best_pos;
        x.curve_point = best_pt;
        x.distance = best_d;
        x.first = cl.front().first;
        x.last = last;
        x.curve = mesh.edge(mesh.vertex(best).edges.front()).curve;
        resolved.push_back(x);
      } else {
        for (const auto& r : cl) resolved.push_back(r.pair);
      }
    } else {
      // One edge: the pair of least distance.
      const Run* b = &cl.front();
      for (const auto& r : cl)
        if (r.pair.distance < b->pair.distance) b = &r;
      Crossing x = b->pair;
      x.first = cl.front().first;
      x.last = last;
      resolved.push_back(x);
    }
    for (auto& x : resolved) {
      if (x.vertex != kNoIndex) continue;
      // Snap onto a vertex of the crossed edge (always within ε_merge, within ε_snap in snapping
      // mode), or onto an end of the polyline.
      const auto& ed = mesh.edge(x.edge);
      const double limit = snap ? std::max(tol.snap, tol.merge) : tol.merge;
      VertexIndex v = kNoIndex;
      double vd = std::numeric_limits<double>::infinity();
      for (auto cand : ed.vertices) {
        const double d = (mesh.vertex(cand).position - x.point).norm();
        if (d <= limit && d < vd) v = cand, vd = d;
      }
      const std::size_t m = mesh.edge_polyline(x.edge).points.size();
      if (v == kNoIndex && x.where.segment == 0 && x.where.t <= 0.0) v = ed.vertices[0];
      if (v == kNoIndex && x.where.segment + 2 == m && x.where.t >= 1.0) v = ed.vertices[1];
      if (v != kNoIndex) {
        x.vertex = v;
        x.point = mesh.vertex(v).position;
        x.distance = (x.curve_point - x.point).norm();
      }
    }
    out.insert(out.end(), resolved.begin(), resolved.end());
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const Crossing& a, const Crossing& b) { return a.curve_pos < b.curve_pos; });
  // Two crossings on the same spot of the network (a polyline crossed where two runs met).
  for (std::size_t k = 1; k < out.size(); ++k) {
    const bool same_vertex = out[k].vertex != kNoIndex && out[k].vertex == out[k - 1].vertex;
    if (same_vertex && (arc[std::min<std::size_t>(static_cast<std::size_t>(out[k].curve_pos), n - 1)] -
                        arc[std::min<std::size_t>(static_cast<std::size_t>(out[k - 1].curve_pos), n - 1)]) < 2 * eps) {
      out.erase(out.begin() + static_cast<long>(k));
      --k;
    }
  }
  return out;
}

std::vector<VertexIndex> realize_crossings(PolylineMesh& mesh, const std::vector<Crossing>& crossings) {
  std::vector<VertexIndex> vertex(crossings.size(), kNoIndex);
  std::map<EdgeIndex, std::vector<std::size_t>> by_edge;
  for (std::size_t k = 0; k < crossings.size(); ++k) {
    if (crossings[k].vertex != kNoIndex)
      vertex[k] = crossings[k].vertex;
    else
      by_edge[crossings[k].edge].push_back(k);
  }
  for (auto& [e, ks] : by_edge) {
    // Far end first: the part before a split keeps index e and its locations.
    std::sort(ks.begin(), ks.end(), [&](std::size_t a, std::size_t b) {
      const auto& la = crossings[a].where;
      const auto& lb = crossings[b].where;
      return la.segment != lb.segment ? la.segment > lb.segment : la.t > lb.t;
    });
    for (std::size_t i = 0; i < ks.size(); ++i) {
      const auto& x = crossings[ks[i]];
      if (i > 0 && crossings[ks[i - 1]].where.segment == x.where.segment &&
          std::abs(crossings[ks[i - 1]].where.t - x.where.t) < 1e-12) {
        vertex[ks[i]] = vertex[ks[i - 1]];
        continue;
      }
      vertex[ks[i]] = mesh.split_edge(e, x.where, x.point).first;
    }
  }
  return vertex;
}

std::vector<FaceEdge> add_piece(PolylineMesh& mesh, VertexIndex va, VertexIndex vb, const Points& samples,
                                const std::vector<std::size_t>& corners, CurveId id, const IssTolerances& tol,
                                bool taper_start, bool taper_end) {
  std::vector<VertexIndex> ends{va};
  std::vector<std::size_t> cuts;  // sample index of each inner split
  for (auto c : corners) {
    if (c >= samples.size()) continue;
    if (!cuts.empty() && c <= cuts.back()) continue;
    cuts.push_back(c);
    ends.push_back(mesh.add_vertex(samples[c], true));
  }
  ends.push_back(vb);
  std::vector<FaceEdge> out;
  std::size_t from = 0;  // first sample index of the current sub-piece
  for (std::size_t k = 0; k + 1 < ends.size(); ++k) {
    const std::size_t to = k < cuts.size() ? cuts[k] : samples.size();  // exclusive
    Points sub(samples.begin() + static_cast<long>(from), samples.begin() + static_cast<long>(to));
    const Eigen::Vector3d a = mesh.vertex(ends[k]).position, b = mesh.vertex(ends[k + 1]).position;
    const bool last = k + 2 == ends.size();
    const double ts = (k == 0 && taper_start) ? tol.intersect : 0.0;
    const double te = (last && taper_end) ? tol.intersect : 0.0;
    Points fitted = fit_constrained_spline(sub, a, b, tol.span, tol.spacing, ts, te);
    const EdgeIndex e = mesh.add_edge(ends[k], ends[k + 1], make_polyline(std::move(fitted)), id);
    out.push_back({e, false});
    from = to + 1;
    if (from > samples.size()) from = samples.size();
  }
  return out;
}

FaceProjection project_face(const PolylineMesh& mesh, FaceIndex f) {
  FaceProjection fp;
  for (const auto& fe : mesh.face(f).edges) {
    const auto pts = mesh.directed_points(fe);
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
      fp.points.push_back(pts[i]);
      fp.edge_of.push_back(fe.edge);
    }
  }
  fp.plane = fit_plane(fp.points);
  fp.polygon.reserve(fp.points.size());
  for (const auto& p : fp.points) fp.polygon.push_back(fp.plane.project(p));
  return fp;
}

PieceInFace classify_piece(const PolylineMesh& mesh, FaceIndex f, const Points& piece, const IssTolerances& tol) {
  PieceInFace r;
  const FaceProjection fp = project_face(mesh, f);
  const auto arc = arc_lengths(piece);
  const double L = arc.back(), eps = tol.intersect;
  std::vector<double> depths;
  double max_height = 0.0;
  const std::size_t stride = std::max<std::size_t>(1, piece.size() / 48);  // depth statistics need few samples
  for (std::size_t i = 0; i < piece.size(); ++i) {
    max_height = std::max(max_height, std::abs(fp.plane.height(piece[i])));
    if (i % stride == 0 && arc[i] >= eps && arc[i] <= L - eps)
      depths.push_back(signed_distance_to_polygon(fp.polygon, fp.plane.project(piece[i])));
  }
  if (depths.empty())
    depths.push_back(signed_distance_to_polygon(fp.polygon, fp.plane.project(piece[piece.size() / 2])));
  const double threshold = std::max(0.5 * eps, 0.1 * max_height);
  std::size_t deep = 0;
  for (double d : depths) deep += d >= threshold ? 1 : 0;
  r.deep_fraction = static_cast<double>(deep) / static_cast<double>(depths.size());
  std::nth_element(depths.begin(), depths.begin() + static_cast<long>(depths.size() / 2), depths.end());
  r.median_depth = depths[depths.size() / 2];
  r.inside = r.median_depth >= threshold;
  // Crossings of the projected piece with the projected boundary, away from the ends.
  const std::size_t m = fp.polygon.size();
  for (std::size_t i = 0; i + 1 < piece.size() && !r.crosses; ++i) {
    if (arc[i] < eps || arc[i + 1] > L - eps) continue;
    const Eigen::Vector2d a0 = fp.plane.project(piece[i]), a1 = fp.plane.project(piece[i + 1]);
    const Eigen::Vector2d lo = a0.cwiseMin(a1), hi = a0.cwiseMax(a1);
    for (std::size_t k = 0; k < m; ++k) {
      const Eigen::Vector2d& b0 = fp.polygon[k];
      const Eigen::Vector2d& b1 = fp.polygon[(k + 1) % m];
      if (std::max(b0.x(), b1.x()) < lo.x() || std::min(b0.x(), b1.x()) > hi.x() || std::max(b0.y(), b1.y()) < lo.y() ||
          std::min(b0.y(), b1.y()) > hi.y())
        continue;
      double s = 0, t = 0;
      if (!segments_cross_2d(a0, a1, b0, b1, &s, &t)) continue;
      const Eigen::Vector3d p = piece[i] + s * (piece[i + 1] - piece[i]);
      const Eigen::Vector3d q = fp.points[k] + t * (fp.points[(k + 1) % m] - fp.points[k]);
      const double gap = (p - q).norm();
      if (gap > eps) {
        r.crosses = true;
        r.crossed_edge = fp.edge_of[k];
        r.crossing_gap = gap;
        break;
      }
    }
  }
  return r;
}

std::vector<FaceIndex> faces_with(const PolylineMesh& mesh, VertexIndex va, VertexIndex vb) {
  std::set<FaceIndex> out;
  for (auto e : mesh.vertex(va).edges)
    for (auto f : mesh.edge(e).faces) {
      if (f == kNoIndex || out.count(f)) continue;
      const auto vs = mesh.face_vertices(f);
      if (std::find(vs.begin(), vs.end(), vb) != vs.end()) out.insert(f);
    }
  return {out.begin(), out.end()};
}

namespace {

std::vector<FaceEdge> reversed_piece(const std::vector<FaceEdge>& piece) {
  std::vector<FaceEdge> r(piece.rbegin(), piece.rend());
  for (auto& fe : r) fe.reversed = !fe.reversed;
  return r;
}

std::string rule1_text(const PolylineMesh& mesh, const std::vector<FaceEdge>& small) {
  if (small.empty())
    return "rule 1: the curve starts and ends at the same point of the network; start and end must lie on different "
           "polylines.";
  return "rule 1: the curve starts and ends on the same polyline (of " + curve_of_edge(mesh, small.front().edge) +
         "); the face between them would have only two sides. End it on another polyline.";
}

}  // namespace

FaceIndex split_face(PolylineMesh& mesh, FaceIndex f, VertexIndex va, VertexIndex vb,
                     const std::vector<FaceEdge>& piece, std::size_t min_face_edges) {
  const auto es = mesh.face(f).edges;
  const auto vs = mesh.face_vertices(f);
  const std::size_t n = es.size();
  const auto ia = static_cast<std::size_t>(std::find(vs.begin(), vs.end(), va) - vs.begin());
  const auto ib = static_cast<std::size_t>(std::find(vs.begin(), vs.end(), vb) - vs.begin());
  if (ia >= n || ib >= n || va == vb) throw IssRejection(rules::kRule1, rule1_text(mesh, {}));
  std::vector<FaceEdge> a_to_b, b_to_a;
  for (std::size_t i = ia; i != ib; i = (i + 1) % n) a_to_b.push_back(es[i]);
  for (std::size_t i = ib; i != ia; i = (i + 1) % n) b_to_a.push_back(es[i]);
  if (a_to_b.empty() || b_to_a.empty()) throw IssRejection(rules::kRule1, rule1_text(mesh, {}));
  if (a_to_b.size() + piece.size() < min_face_edges) throw IssRejection(rules::kRule1, rule1_text(mesh, a_to_b));
  if (b_to_a.size() + piece.size() < min_face_edges) throw IssRejection(rules::kRule1, rule1_text(mesh, b_to_a));
  std::vector<FaceEdge> l1 = a_to_b, l2 = b_to_a;
  const auto back = reversed_piece(piece);
  l1.insert(l1.end(), back.begin(), back.end());
  l2.insert(l2.end(), piece.begin(), piece.end());
  mesh.set_face_edges(f, std::move(l1));
  return mesh.add_face(std::move(l2));
}

std::size_t close_across(PolylineMesh& mesh, VertexIndex va, VertexIndex vb, const std::vector<FaceEdge>& piece,
                         const IssTolerances& tol) {
  const auto loops = mesh.boundary_loops();
  int la = -1, lb = -1;
  std::size_t ia = 0, ib = 0;
  for (std::size_t l = 0; l < loops.size(); ++l)
    for (std::size_t i = 0; i < loops[l].size(); ++i) {
      const VertexIndex s = mesh.start_vertex(loops[l][i]);
      if (s == va && la < 0) la = static_cast<int>(l), ia = i;
      if (s == vb && lb < 0) lb = static_cast<int>(l), ib = i;
    }
  if (la < 0 || lb < 0) return 0;
  if (la != lb)
    throw IssRejection(rules::kTwoBorders,
                       "the curve runs outside the surface from one border to another; joining two borders is border "
                       "gluing (the glue tool), not a closure.");
  const auto& loop = loops[static_cast<std::size_t>(la)];
  const std::size_t n = loop.size();
  std::vector<FaceEdge> a_to_b, b_to_a;
  for (std::size_t i = ia; i != ib; i = (i + 1) % n) a_to_b.push_back(loop[i]);
  for (std::size_t i = ib; i != ia; i = (i + 1) % n) b_to_a.push_back(loop[i]);
  std::vector<FaceEdge> f1 = a_to_b, f2 = b_to_a;
  const auto back = reversed_piece(piece);
  f1.insert(f1.end(), back.begin(), back.end());
  f2.insert(f2.end(), piece.begin(), piece.end());
  auto loop_points = [&](const std::vector<FaceEdge>& fes) {
    Points pts;
    for (const auto& fe : fes) {
      const auto d = mesh.directed_points(fe);
      pts.insert(pts.end(), d.begin(), d.end() - 1);
    }
    return pts;
  };
  // Which side(s) get a face (docs/iss.md "Closing a surface"): the flat candidate loops; when
  // neither is flat, the one of smaller spanning area, and both when their areas are close.
  const Points p1 = loop_points(f1), p2 = loop_points(f2);
  const double a1 = vector_area(p1).norm(), a2 = vector_area(p2).norm();
  auto flat = [&](const Points& pts, double area) {
    const Plane pl = fit_plane(pts);
    double h = 0.0;
    for (const auto& q : pts) h = std::max(h, std::abs(pl.height(q)));
    return h <= tol.closure_flatness * std::sqrt(area);
  };
  const bool flat1 = flat(p1, a1), flat2 = flat(p2, a2);
  bool fill1 = false, fill2 = false;
  if (flat1 || flat2) {
    fill1 = flat1;
    fill2 = flat2;
  } else {
    const bool both = std::max(a1, a2) <= tol.closure_ratio * std::min(a1, a2);
    fill1 = both || a1 <= a2;
    fill2 = both || a2 < a1;
  }
  std::vector<std::vector<FaceEdge>> faces;
  if (fill1) faces.push_back(f1);
  if (fill2) faces.push_back(f2);
  for (const auto& f : faces)
    if (f.size() < 3)
      throw IssRejection(rules::kRule1, rule1_text(mesh, f.size() == piece.size() ? std::vector<FaceEdge>{}
                                                                                  : std::vector<FaceEdge>{f.front()}));
  for (auto& f : faces) mesh.add_face(std::move(f));
  return faces.size();
}

std::size_t dissolve_split_points(PolylineMesh& mesh) {
  std::size_t count = 0;
  bool again = true;
  while (again) {
    again = false;
    for (VertexIndex v = 0; v < mesh.n_vertices(); ++v) {
      const auto& vx = mesh.vertex(v);
      if (vx.corner || vx.edges.size() != 2) continue;
      if (mesh.edge(vx.edges[0]).curve != mesh.edge(vx.edges[1]).curve) continue;
      if (!mesh.can_dissolve_vertex(v, 3)) continue;
      mesh.dissolve_vertex(v);
      ++count;
      again = true;
      break;
    }
  }
  return count;
}

FaceIndex add_boundary(PolylineMesh& mesh, const Points& loop, CurveId id, const IssTolerances& tol) {
  const std::size_t n = loop.size();
  // A closed curve that doubles back on itself spans no surface.
  const double L = polyline_length(loop) + (loop.back() - loop.front()).norm();
  const double area = vector_area(loop).norm();
  if (area < 0.02 * L * L / (4 * M_PI))
    throw IssRejection(rules::kBadCurve, "the closed curve encloses almost no area (" + mm(std::sqrt(area)) +
                                             " square side for " + mm(L) +
                                             " of length): it doubles back on itself and bounds no surface.");
  std::vector<std::size_t> corners = find_corners(loop, true, tol.corner_arm, tol.corner_angle);
  std::set<std::size_t> corner_set(corners.begin(), corners.end());
  std::vector<std::size_t> splits = corners;
  // Fewer than three corners: split points at even arc length (the loop is evenly sampled),
  // then halve the longest gap until there are three.
  if (splits.empty()) splits = {0, n / 3, (2 * n) / 3};
  if (splits.size() == 1) splits = {splits[0], (splits[0] + n / 3) % n, (splits[0] + (2 * n) / 3) % n};
  while (splits.size() < 3) {
    std::sort(splits.begin(), splits.end());
    std::size_t best = 0, gap = 0;
    for (std::size_t k = 0; k < splits.size(); ++k) {
      const std::size_t g = (splits[(k + 1) % splits.size()] + n - splits[k]) % n;
      const std::size_t gg = g == 0 ? n : g;
      if (gg > gap) gap = gg, best = k;
    }
    splits.push_back((splits[best] + gap / 2) % n);
  }
  std::sort(splits.begin(), splits.end());
  splits.erase(std::unique(splits.begin(), splits.end()), splits.end());
  std::vector<VertexIndex> vs;
  for (auto s : splits) vs.push_back(mesh.add_vertex(loop[s], corner_set.count(s) != 0));
  std::vector<FaceEdge> face;
  for (std::size_t k = 0; k < splits.size(); ++k) {
    const std::size_t a = splits[k], b = splits[(k + 1) % splits.size()];
    Points between;
    for (std::size_t i = (a + 1) % n; i != b; i = (i + 1) % n) between.push_back(loop[i]);
    Points fitted = fit_constrained_spline(between, loop[a], loop[b], tol.span, tol.spacing, 0.0, 0.0);
    const EdgeIndex e = mesh.add_edge(vs[k], vs[(k + 1) % vs.size()], make_polyline(std::move(fitted)), id);
    face.push_back({e, false});
  }
  return mesh.add_face(std::move(face));
}

PreparedCurve prepare_curve(const Points& raw, std::optional<bool> closed, const IssTolerances& tol) {
  Points pts = drop_close_points(raw, 1e-9);
  if (pts.size() < 2) throw IssRejection(rules::kBadCurve, "the curve has fewer than two distinct points.");
  PreparedCurve c;
  const double L = polyline_length(pts);
  c.closed = closed.value_or((pts.back() - pts.front()).norm() <= tol.intersect && L >= 6 * tol.intersect);
  if (c.closed) {
    // Trim the overshoot past the start: cut at the point of the second half nearest the start.
    const auto arc = arc_lengths(pts);
    std::size_t cut = pts.size() - 1;
    double best = (pts.back() - pts.front()).norm();
    for (std::size_t i = 1; i < pts.size(); ++i) {
      if (arc[i] < 0.5 * L) continue;
      const double d = (pts[i] - pts.front()).norm();
      if (d < best) best = d, cut = i;
    }
    if (best <= tol.intersect) pts.resize(cut + 1);
    if ((pts.back() - pts.front()).norm() > 1e-12) pts.push_back(pts.front());
    if (pts.size() < 4) throw IssRejection(rules::kTooShort, "the closed curve is too small to form a loop.");
    c.points = resample(pts, tol.spacing);
    c.points.pop_back();
    c.length = polyline_length(c.points) + (c.points.back() - c.points.front()).norm();
  } else {
    c.points = resample(pts, tol.spacing);
    c.length = polyline_length(c.points);
  }
  c.corners = find_corners(c.points, c.closed, tol.corner_arm, tol.corner_angle);
  return c;
}

Points points_between(const PreparedCurve& c, double a, double b, std::vector<std::size_t>* corners,
                      const IssTolerances& tol) {
  const std::size_t n = c.points.size();
  Points out;
  std::vector<std::size_t> idx;
  const long first = static_cast<long>(std::floor(a)) + 1;
  const long last = static_cast<long>(std::ceil(b)) - 1;
  for (long i = first; i <= last; ++i) {
    const std::size_t k = static_cast<std::size_t>(i % static_cast<long>(n));
    if (!c.closed && k >= n) break;
    out.push_back(c.points[k]);
    idx.push_back(k);
  }
  if (corners) {
    corners->clear();
    const auto arc = arc_lengths(out);
    const std::set<std::size_t> cs(c.corners.begin(), c.corners.end());
    for (std::size_t i = 0; i < idx.size(); ++i) {
      if (!cs.count(idx[i])) continue;
      if (arc[i] < tol.intersect || arc.back() - arc[i] < tol.intersect) continue;
      corners->push_back(i);
    }
  }
  return out;
}

void remove_unused(PolylineMesh& mesh, const char* rule, const std::string& what) {
  std::vector<EdgeIndex> faceless;
  for (EdgeIndex e = 0; e < mesh.n_edges(); ++e)
    if (mesh.edge(e).face_count() == 0) faceless.push_back(e);
  mesh.remove_edges(faceless);
  mesh.remove_isolated_vertices();
  for (VertexIndex v = 0; v < mesh.n_vertices(); ++v)
    if (mesh.vertex(v).edges.size() < 2)
      throw IssRejection(rule, what + " would leave " + curve_of_edge(mesh, mesh.vertex(v).edges.front()) +
                                   " dangling (it ends on nothing); delete that curve first.");
}

void check_result(const PolylineMesh& mesh, const std::string& tool) {
  const auto v = mesh.validate();
  if (!v.ok)
    throw IssRejection(rules::kInternal,
                       tool + " produced an invalid network (" + v.message + "); the operation was not applied.");
}

}  // namespace fires::geometry::iss::detail
