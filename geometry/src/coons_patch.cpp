// Bilinearly blended Coons patch, Q′ of an n-sided face, hybrid Newton closest parameters
// (thesis §6.1, §6.1.2, §5.2.2).
#include "fires/geometry/coons_patch.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace fires::geometry {

namespace {

// Segment j with params[j] <= t <= params[j+1]; at a polyline vertex the following segment.
std::size_t segment_at(const Polyline& p, double t) {
  const auto& ts = p.params;
  auto it = std::upper_bound(ts.begin(), ts.end(), t);
  std::size_t j1 = static_cast<std::size_t>(it - ts.begin());
  j1 = std::clamp<std::size_t>(j1, 1, ts.size() - 1);
  return j1 - 1;
}

Eigen::Vector3d derivative(const Polyline& p, double t) {
  t = std::clamp(t, 0.0, 1.0);
  const std::size_t j = segment_at(p, t);
  const double span = p.params[j + 1] - p.params[j];
  if (!(span > 0.0)) return Eigen::Vector3d::Zero();
  return (p.points[j + 1] - p.points[j]) / span;
}

void check_side(const Polyline& p, const char* name) {
  if (p.points.size() < 2 || p.params.size() != p.points.size())
    throw std::invalid_argument(std::string("CoonsPatch: the ") + name +
                                " side needs at least two points and one parameter per point.");
}

Polyline reversed(Polyline p) {
  std::reverse(p.points.begin(), p.points.end());
  std::reverse(p.params.begin(), p.params.end());
  for (auto& t : p.params) t = 1.0 - t;
  p.params.front() = 0.0;
  p.params.back() = 1.0;
  return p;
}

// The point at `fraction` of the arc length of a point sequence, from its first point.
Eigen::Vector3d point_at_fraction(const std::vector<Eigen::Vector3d>& pts, double fraction) {
  double total = 0.0;
  for (std::size_t i = 1; i < pts.size(); ++i) total += (pts[i] - pts[i - 1]).norm();
  const double target = fraction * total;
  double acc = 0.0;
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const double l = (pts[i] - pts[i - 1]).norm();
    if (acc + l >= target && l > 0.0) return pts[i - 1] + (target - acc) / l * (pts[i] - pts[i - 1]);
    acc += l;
  }
  return pts.back();
}

}  // namespace

CoonsPatch::CoonsPatch(Polyline bottom, Polyline right, Polyline top, Polyline left) {
  check_side(bottom, "bottom");
  check_side(right, "right");
  check_side(top, "top");
  check_side(left, "left");
  sides_ = {std::move(bottom), std::move(right), std::move(top), std::move(left)};
  c00_ = sides_[0].points.front();
  c10_ = sides_[0].points.back();
  c01_ = sides_[2].points.front();
  c11_ = sides_[2].points.back();
  Eigen::Vector3d lo = c00_, hi = c00_;
  for (const auto& s : sides_)
    for (const auto& q : s.points) {
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
  const double tol = 1e-9 * std::max(1.0, (hi - lo).norm());
  const bool meet = (sides_[1].points.front() - c10_).norm() <= tol && (sides_[1].points.back() - c11_).norm() <= tol &&
                    (sides_[3].points.front() - c00_).norm() <= tol && (sides_[3].points.back() - c01_).norm() <= tol;
  if (!meet) throw std::invalid_argument("CoonsPatch: the four sides do not form a closed loop at the corners.");
}

Eigen::Vector3d CoonsPatch::evaluate(double u, double v) const {
  u = std::clamp(u, 0.0, 1.0);
  v = std::clamp(v, 0.0, 1.0);
  const Eigen::Vector3d b = sides_[0].evaluate(u), t = sides_[2].evaluate(u);
  const Eigen::Vector3d l = sides_[3].evaluate(v), r = sides_[1].evaluate(v);
  return (1 - u) * l + u * r + (1 - v) * b + v * t -
         ((1 - u) * (1 - v) * c00_ + (1 - u) * v * c01_ + u * (1 - v) * c10_ + u * v * c11_);
}

Eigen::Vector3d CoonsPatch::du(double u, double v) const {
  u = std::clamp(u, 0.0, 1.0);
  v = std::clamp(v, 0.0, 1.0);
  return -sides_[3].evaluate(v) + sides_[1].evaluate(v) + (1 - v) * derivative(sides_[0], u) +
         v * derivative(sides_[2], u) - (-(1 - v) * c00_ - v * c01_ + (1 - v) * c10_ + v * c11_);
}

Eigen::Vector3d CoonsPatch::dv(double u, double v) const {
  u = std::clamp(u, 0.0, 1.0);
  v = std::clamp(v, 0.0, 1.0);
  return (1 - u) * derivative(sides_[3], v) + u * derivative(sides_[1], v) - sides_[0].evaluate(u) +
         sides_[2].evaluate(u) - (-(1 - u) * c00_ + (1 - u) * c01_ - u * c10_ + u * c11_);
}

Eigen::Vector3d CoonsPatch::duv(double u, double v) const {
  u = std::clamp(u, 0.0, 1.0);
  v = std::clamp(v, 0.0, 1.0);
  return -derivative(sides_[3], v) + derivative(sides_[1], v) - derivative(sides_[0], u) + derivative(sides_[2], u) -
         (c00_ - c01_ - c10_ + c11_);
}

Eigen::Vector2d CoonsPatch::closest_parameters(const Eigen::Vector3d& p, const ClosestParametersOptions& o) const {
  const int g = std::max(1, o.grid);
  Eigen::Vector2d best(0, 0);
  double best_d = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= g; ++i)
    for (int j = 0; j <= g; ++j) {
      const double u = static_cast<double>(i) / g, v = static_cast<double>(j) / g;
      const double d = (evaluate(u, v) - p).squaredNorm();
      if (d < best_d) {
        best_d = d;
        best = {u, v};
      }
    }
  return closest_parameters_from(p, best, o);
}

Eigen::Vector2d CoonsPatch::closest_parameters_from(const Eigen::Vector3d& p, Eigen::Vector2d x,
                                                    const ClosestParametersOptions& o) const {
  auto f = [&](const Eigen::Vector2d& q) { return 0.5 * (evaluate(q.x(), q.y()) - p).squaredNorm(); };
  auto project = [](Eigen::Vector2d q) {
    return Eigen::Vector2d(std::clamp(q.x(), 0.0, 1.0), std::clamp(q.y(), 0.0, 1.0));
  };
  x = project(x);
  double fx = f(x);
  double mu = 0.0;
  for (int it = 0; it < o.max_iterations; ++it) {
    const Eigen::Vector3d r = evaluate(x.x(), x.y()) - p;
    const Eigen::Vector3d xu = du(x.x(), x.y()), xv = dv(x.x(), x.y()), xuv = duv(x.x(), x.y());
    Eigen::Vector2d g(r.dot(xu), r.dot(xv));
    Eigen::Matrix2d H;
    H << xu.dot(xu), xu.dot(xv) + r.dot(xuv), xu.dot(xv) + r.dot(xuv), xv.dot(xv);
    // Coordinates held at a bound by a gradient pushing outwards stay fixed (projected Newton).
    bool fix_u = (x.x() <= 0.0 && g.x() > 0.0) || (x.x() >= 1.0 && g.x() < 0.0);
    bool fix_v = (x.y() <= 0.0 && g.y() > 0.0) || (x.y() >= 1.0 && g.y() < 0.0);
    if (fix_u && fix_v) break;
    const double scale = std::max(1e-30, H.diagonal().cwiseAbs().maxCoeff());
    bool improved = false;
    for (int attempt = 0; attempt < 30; ++attempt) {
      Eigen::Matrix2d Hd = H + mu * scale * Eigen::Matrix2d::Identity();
      Eigen::Vector2d step(0, 0);
      if (fix_u && !fix_v) {
        if (Hd(1, 1) > 0) step.y() = -g.y() / Hd(1, 1);
      } else if (fix_v && !fix_u) {
        if (Hd(0, 0) > 0) step.x() = -g.x() / Hd(0, 0);
      } else {
        const double det = Hd.determinant();
        if (det > 0 && Hd(0, 0) > 0) step = -Hd.inverse() * g;
      }
      const Eigen::Vector2d xn = project(x + step);
      const double fn = f(xn);
      if (step.allFinite() && step.norm() > 0 && fn <= fx) {
        const double moved = (xn - x).norm();
        x = xn;
        fx = fn;
        mu = mu * 0.3;
        improved = true;
        if (moved < o.step_tolerance) it = o.max_iterations;
        break;
      }
      mu = mu == 0.0 ? 1e-6 : mu * 10.0;
    }
    if (!improved) break;
  }
  return x;
}

std::vector<Eigen::Vector3d> CoonsPatch::sample_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                                        std::size_t n_points) const {
  n_points = std::max<std::size_t>(2, n_points);
  std::vector<Eigen::Vector3d> out;
  out.reserve(n_points);
  for (std::size_t i = 0; i < n_points; ++i) {
    const double s = static_cast<double>(i) / static_cast<double>(n_points - 1);
    const Eigen::Vector2d q = a + s * (b - a);
    out.push_back(evaluate(q.x(), q.y()));
  }
  return out;
}

Polyline join_polylines(const std::vector<std::vector<Eigen::Vector3d>>& pieces,
                        const std::vector<std::vector<double>>& piece_params, std::vector<double>* piece_starts) {
  if (pieces.empty()) throw std::invalid_argument("join_polylines: no pieces.");
  std::vector<double> lengths;
  double total = 0.0;
  for (const auto& pc : pieces) {
    double l = 0.0;
    for (std::size_t i = 1; i < pc.size(); ++i) l += (pc[i] - pc[i - 1]).norm();
    lengths.push_back(l);
    total += l;
  }
  Polyline out;
  double start = 0.0;
  if (piece_starts) piece_starts->clear();
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    const auto& pc = pieces[k];
    if (pc.size() < 2) throw std::invalid_argument("join_polylines: a piece has fewer than two points.");
    const std::vector<double> own = (k < piece_params.size() && piece_params[k].size() == pc.size())
                                        ? piece_params[k]
                                        : chord_length_parameters(pc);
    const double share = total > 0.0 ? lengths[k] / total : 1.0 / static_cast<double>(pieces.size());
    if (piece_starts) piece_starts->push_back(start);
    for (std::size_t i = (k == 0 ? 0 : 1); i < pc.size(); ++i) {
      out.points.push_back(pc[i]);
      out.params.push_back(start + share * own[i]);
    }
    start += share;
  }
  out.params.front() = 0.0;
  out.params.back() = 1.0;
  return out;
}

std::vector<double> face_internal_angles(const PolylineMesh& mesh, FaceIndex f, double tangent_fraction) {
  const auto& es = mesh.face(f).edges;
  const std::size_t n = es.size();
  std::vector<double> angles(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const auto in = mesh.directed_points(es[(i + n - 1) % n]);
    const auto out = mesh.directed_points(es[i]);
    const Eigen::Vector3d v = out.front();
    std::vector<Eigen::Vector3d> back(in.rbegin(), in.rend());
    const Eigen::Vector3d a = point_at_fraction(back, tangent_fraction) - v;
    const Eigen::Vector3d b = point_at_fraction(out, tangent_fraction) - v;
    const double na = a.norm(), nb = b.norm();
    angles[i] = (na > 0 && nb > 0) ? std::acos(std::clamp(a.dot(b) / (na * nb), -1.0, 1.0)) : M_PI;
  }
  return angles;
}

QuadFace quad_face(const PolylineMesh& mesh, FaceIndex f, double tangent_fraction) {
  const auto& es = mesh.face(f).edges;
  const std::size_t n = es.size();
  if (n < 3) throw std::invalid_argument("quad_face: face " + std::to_string(f) + " has fewer than three edges.");
  const auto angles = face_internal_angles(mesh, f, tangent_fraction);
  QuadFace q;
  q.face = f;
  if (n == 3) {
    std::size_t widest = 0;
    for (std::size_t i = 1; i < 3; ++i)
      if (angles[i] > angles[widest]) widest = i;
    q.corners = {(widest + 1) % 3, (widest + 2) % 3, widest, widest};
  } else {
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return angles[a] < angles[b]; });
    std::array<std::size_t, 4> c = {order[0], order[1], order[2], order[3]};
    std::sort(c.begin(), c.end());
    q.corners = c;
  }
  // Side k: the face entries from corner k to corner k+1, in walking order.
  std::array<Polyline, 4> walked;
  std::array<std::vector<std::size_t>, 4> side_vertices;
  std::array<std::vector<double>, 4> side_starts;
  for (int k = 0; k < 4; ++k) {
    const std::size_t from = q.corners[static_cast<std::size_t>(k)];
    const std::size_t to = q.corners[static_cast<std::size_t>((k + 1) % 4)];
    const std::size_t count = (to + n - from) % n;  // corners are distinct except a triangle's doubled one
    if (n == 3 && k == 2) {
      const Eigen::Vector3d p = mesh.vertex(mesh.start_vertex(es[from])).position;
      walked[2] = Polyline{{p, p}, {0.0, 1.0}};
      side_vertices[2] = {from};
      side_starts[2] = {0.0};
      continue;
    }
    std::vector<std::vector<Eigen::Vector3d>> pieces;
    std::vector<std::vector<double>> params;
    for (std::size_t s = 0; s < count; ++s) {
      const auto& fe = es[(from + s) % n];
      pieces.push_back(mesh.directed_points(fe));
      std::vector<double> t = mesh.edge_polyline(fe.edge).params;
      if (fe.reversed) {
        std::reverse(t.begin(), t.end());
        for (auto& x : t) x = 1.0 - x;
      }
      params.push_back(std::move(t));
      side_vertices[static_cast<std::size_t>(k)].push_back((from + s) % n);
    }
    walked[static_cast<std::size_t>(k)] = join_polylines(pieces, params, &side_starts[static_cast<std::size_t>(k)]);
  }
  q.patch = CoonsPatch(walked[0], walked[1], reversed(walked[2]), reversed(walked[3]));
  q.vertex_params.assign(n, Eigen::Vector2d::Zero());
  for (int k = 0; k < 4; ++k) {
    const auto& sv = side_vertices[static_cast<std::size_t>(k)];
    for (std::size_t i = 0; i < sv.size(); ++i) {
      const double s = side_starts[static_cast<std::size_t>(k)][i];
      Eigen::Vector2d uv;
      switch (k) {
        case 0: uv = {s, 0.0}; break;
        case 1: uv = {1.0, s}; break;
        case 2: uv = {1.0 - s, 1.0}; break;
        default: uv = {0.0, 1.0 - s}; break;
      }
      q.vertex_params[sv[i]] = uv;
    }
  }
  if (n == 3) q.vertex_params[q.corners[2]] = {0.5, 1.0};  // the degenerate top side is this one vertex
  return q;
}

}  // namespace fires::geometry
