#include "fires/geometry/reconstruction/basic_refinement.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "fires/geometry/coons_patch.hpp"

namespace fires::geometry {

namespace {

Eigen::Vector3d point_at_arc_fraction(const std::vector<Eigen::Vector3d>& pts, double fraction) {
  double total = 0;
  for (std::size_t i = 1; i < pts.size(); ++i) total += (pts[i] - pts[i - 1]).norm();
  const double target = fraction * total;
  double acc = 0;
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const double l = (pts[i] - pts[i - 1]).norm();
    if (acc + l >= target && l > 0) return pts[i - 1] + (target - acc) / l * (pts[i] - pts[i - 1]);
    acc += l;
  }
  return pts.back();
}

// A line of the patch, x(i/(n+1), ½) or x(½, i/(n+1)), split at the centre into the polylines from
// the centre to the start and from the centre to the end.
std::pair<Polyline, Polyline> patch_line(const CoonsPatch& patch, bool along_u, int n) {
  const int count = n + 2, centre = (n + 1) / 2;
  std::vector<Eigen::Vector3d> pts(count);
  for (int i = 0; i < count; ++i) {
    const double s = static_cast<double>(i) / (n + 1);
    pts[i] = along_u ? patch.evaluate(s, 0.5) : patch.evaluate(0.5, s);
  }
  Polyline to_start, to_end;
  for (int i = centre; i >= 0; --i) {
    to_start.points.push_back(pts[i]);
    to_start.params.push_back(static_cast<double>(centre - i) / centre);
  }
  for (int i = centre; i < count; ++i) {
    to_end.points.push_back(pts[i]);
    to_end.params.push_back(static_cast<double>(i - centre) / (count - 1 - centre));
  }
  return {to_start, to_end};
}

Polyline point_polyline(const Eigen::Vector3d& p) { return Polyline{{p, p}, {0.0, 1.0}}; }

}  // namespace

std::vector<double> refined_face_angles(const RefinedMesh& mesh, int f, double tangent_fraction) {
  const auto& edges = mesh.faces.at(f).edges;
  const int n = static_cast<int>(edges.size());
  std::vector<double> out(n);
  for (int k = 0; k < n; ++k) {
    const auto out_pts = mesh.directed_polyline(edges[k]).points;
    auto in_pts = mesh.directed_polyline(edges[(k + n - 1) % n]).points;
    std::reverse(in_pts.begin(), in_pts.end());
    const Eigen::Vector3d v = out_pts.front();
    const Eigen::Vector3d a = point_at_arc_fraction(out_pts, tangent_fraction) - v;
    const Eigen::Vector3d b = point_at_arc_fraction(in_pts, tangent_fraction) - v;
    out[k] = std::atan2(a.cross(b).norm(), a.dot(b));
  }
  return out;
}

RefinedMesh basic_refinement_step(const RefinedMesh& mesh, int samples) {
  if (samples < 1 || samples % 2 == 0)
    throw std::invalid_argument("basic refinement: the sample count n_s must be odd and at least 1");
  RefinedMesh out;
  out.vertices = mesh.vertices;
  // Every edge split at parameter ½ into two children walked forwards.
  std::vector<int> mid(mesh.edges.size());
  std::vector<std::array<int, 2>> child(mesh.edges.size());
  for (std::size_t e = 0; e < mesh.edges.size(); ++e) {
    const RefinedEdge& edge = mesh.edges[e];
    auto [first, second] = split_polyline(edge.polyline, 0.5);
    mid[e] = out.add_vertex(first.points.back());
    child[e][0] = out.add_edge(edge.vertices[0], mid[e], std::move(first), edge.sharpness, edge.drawn, edge.original);
    child[e][1] = out.add_edge(mid[e], edge.vertices[1], std::move(second), edge.sharpness, edge.drawn, edge.original);
  }
  // The two halves of a face entry in its walking direction.
  auto first_half = [&](const FaceEdge& fe) {
    return FaceEdge{static_cast<EdgeIndex>(child[fe.edge][fe.reversed ? 1 : 0]), fe.reversed};
  };
  auto second_half = [&](const FaceEdge& fe) {
    return FaceEdge{static_cast<EdgeIndex>(child[fe.edge][fe.reversed ? 0 : 1]), fe.reversed};
  };
  auto forward = [](int e) { return FaceEdge{static_cast<EdgeIndex>(e), false}; };
  auto backward = [](int e) { return FaceEdge{static_cast<EdgeIndex>(e), true}; };

  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const auto& fes = mesh.faces[f].edges;
    const int n = static_cast<int>(fes.size());
    if (n == 2) {
      out.faces.push_back({{first_half(fes[0]), second_half(fes[0]), first_half(fes[1]), second_half(fes[1])}});
      continue;
    }
    if (n != 3 && n != 4)
      throw std::invalid_argument("basic refinement: face " + std::to_string(f) + " has " + std::to_string(n) +
                                  " edges (triquadrify first)");
    if (n == 4) {
      const CoonsPatch patch(mesh.directed_polyline(fes[0]), mesh.directed_polyline(fes[1]),
                             reversed_polyline(mesh.directed_polyline(fes[2])),
                             reversed_polyline(mesh.directed_polyline(fes[3])));
      auto [to_left, to_right] = patch_line(patch, true, samples);
      auto [to_bottom, to_top] = patch_line(patch, false, samples);
      const int c = out.add_vertex(patch.evaluate(0.5, 0.5));
      const int m0 = mid[fes[0].edge], m1 = mid[fes[1].edge], m2 = mid[fes[2].edge], m3 = mid[fes[3].edge];
      const int E0 = out.add_edge(c, m0, std::move(to_bottom), 0.0f, false, false);
      const int E1 = out.add_edge(c, m1, std::move(to_right), 0.0f, false, false);
      const int E2 = out.add_edge(c, m2, std::move(to_top), 0.0f, false, false);
      const int E3 = out.add_edge(c, m3, std::move(to_left), 0.0f, false, false);
      out.faces.push_back({{first_half(fes[0]), backward(E0), forward(E3), second_half(fes[3])}});
      out.faces.push_back({{first_half(fes[1]), backward(E1), forward(E0), second_half(fes[0])}});
      out.faces.push_back({{first_half(fes[2]), backward(E2), forward(E1), second_half(fes[1])}});
      out.faces.push_back({{first_half(fes[3]), backward(E3), forward(E2), second_half(fes[2])}});
      continue;
    }
    // Triangle: rotate so that the corner with the largest internal angle is the third (d2).
    const auto angles = refined_face_angles(mesh, static_cast<int>(f));
    const int big = static_cast<int>(std::max_element(angles.begin(), angles.end()) - angles.begin());
    const FaceEdge e0 = fes[(big + 1) % 3], e1 = fes[(big + 2) % 3], e2 = fes[big];  // d0→d1, d1→d2, d2→d0
    const Polyline left = reversed_polyline(mesh.directed_polyline(e2));             // d0 → d2
    const CoonsPatch patch(mesh.directed_polyline(e0), mesh.directed_polyline(e1), point_polyline(left.points.back()),
                           left);
    auto [to_m2, to_m1] = patch_line(patch, true, samples);  // x(·, ½): centre → x(0,½) and → x(1,½)
    auto [to_m0, to_degenerate] = patch_line(patch, false, samples);
    (void)to_degenerate;
    const int c = out.add_vertex(patch.evaluate(0.5, 0.5));
    const int E0 = out.add_edge(c, mid[e0.edge], std::move(to_m0), 0.0f, false, false);
    const int E1 = out.add_edge(c, mid[e1.edge], std::move(to_m1), 0.0f, false, false);
    const int E2 = out.add_edge(c, mid[e2.edge], std::move(to_m2), 0.0f, false, false);
    out.faces.push_back({{first_half(e0), backward(E0), forward(E2), second_half(e2)}});
    out.faces.push_back({{first_half(e1), backward(E1), forward(E0), second_half(e0)}});
    out.faces.push_back({{first_half(e2), backward(E2), forward(E1), second_half(e1)}});
  }
  return out;
}

RefinedMesh basic_refinement(const RefinedMesh& base, int steps) {
  if (steps < 0) throw std::invalid_argument("basic refinement: the number of steps must be >= 0");
  RefinedMesh mesh = base;
  for (int s = 1; s <= steps; ++s) mesh = basic_refinement_step(mesh, (1 << (steps - s + 1)) - 1);
  return mesh;
}

int automatic_basic_refinement_steps(const RefinedMesh& base) {
  std::vector<std::size_t> segments;
  for (const auto& e : base.edges)
    if (e.original) segments.push_back(e.polyline.points.size() - 1);
  if (segments.empty()) return 2;
  std::nth_element(segments.begin(), segments.begin() + segments.size() / 2, segments.end());
  const std::size_t median = segments[segments.size() / 2];
  int s = 0;
  while ((std::size_t{2} << s) <= median) ++s;  // ⌊log2(median)⌋
  return std::clamp(s, 2, 3);
}

}  // namespace fires::geometry
