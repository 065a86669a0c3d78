#include "fires/geometry/closest_point.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace fires::geometry {

Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = OpenMesh::dot(ab, ap), d2 = OpenMesh::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = OpenMesh::dot(ab, bp), d4 = OpenMesh::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double den = d1 - d3;
    return den > 0 ? a + (d1 / den) * ab : a;
  }
  const Vec3 cp = p - c;
  const double d5 = OpenMesh::dot(ab, cp), d6 = OpenMesh::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double den = d2 - d6;
    return den > 0 ? a + (d2 / den) * ac : a;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double den = (d4 - d3) + (d5 - d6);
    return den > 0 ? b + ((d4 - d3) / den) * (c - b) : b;
  }
  const double sum = va + vb + vc;
  if (!(std::abs(sum) > 0)) {
    // Degenerate triangle that slipped through the region tests: best of its three edges.
    auto seg = [&](const Vec3& s, const Vec3& t) {
      const Vec3 d = t - s;
      const double l2 = d.sqrnorm();
      const double u = l2 > 0 ? std::clamp(OpenMesh::dot(p - s, d) / l2, 0.0, 1.0) : 0.0;
      return s + u * d;
    };
    Vec3 best = seg(a, b);
    for (const Vec3& q : {seg(b, c), seg(c, a)})
      if ((q - p).sqrnorm() < (best - p).sqrnorm()) best = q;
    return best;
  }
  const double v = vb / sum, w = vc / sum;
  return a + v * ab + w * ac;
}

struct TriangleTree::Node {
  Vec3 lo, hi;
  int left = -1, right = -1;  // children, or -1 for a leaf
  int begin = 0, end = 0;     // leaf range into face_/a_/b_/c_
};

TriangleTree::TriangleTree(const TriMesh& mesh) {
  if (mesh.n_faces() == 0) throw std::invalid_argument("TriangleTree: the mesh has no faces");
  for (const auto fh : mesh.faces()) {
    if (mesh.has_face_status() && mesh.status(fh).deleted()) continue;
    Vec3 p[3];
    int k = 0;
    for (const auto vh : mesh.fv_range(fh)) p[k++] = mesh.point(vh);
    a_.push_back(p[0]);
    b_.push_back(p[1]);
    c_.push_back(p[2]);
    face_.push_back(fh.idx());
  }
  nodes_.reserve(2 * face_.size() / 4 + 8);
  nodes_.emplace_back();
  build(0, 0, static_cast<int>(face_.size()));
}

TriangleTree::~TriangleTree() = default;
TriangleTree::TriangleTree(TriangleTree&&) noexcept = default;

void TriangleTree::build(int node, int begin, int end) {
  Vec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  for (int i = begin; i < end; ++i)
    for (const Vec3* q : {&a_[i], &b_[i], &c_[i]}) {
      lo.minimize(*q);
      hi.maximize(*q);
    }
  nodes_[node].lo = lo;
  nodes_[node].hi = hi;
  nodes_[node].begin = begin;
  nodes_[node].end = end;
  if (end - begin <= 4) return;
  const Vec3 ext = hi - lo;
  const int axis = ext[0] > ext[1] ? (ext[0] > ext[2] ? 0 : 2) : (ext[1] > ext[2] ? 1 : 2);
  const int mid = (begin + end) / 2;
  // Median split on the centroid coordinate: permute the four parallel arrays together.
  std::vector<int> order(end - begin);
  std::iota(order.begin(), order.end(), begin);
  std::nth_element(order.begin(), order.begin() + (mid - begin), order.end(), [&](int x, int y) {
    return a_[x][axis] + b_[x][axis] + c_[x][axis] < a_[y][axis] + b_[y][axis] + c_[y][axis];
  });
  std::vector<Vec3> na, nb, nc;
  std::vector<int> nf;
  na.reserve(order.size());
  nb.reserve(order.size());
  nc.reserve(order.size());
  nf.reserve(order.size());
  for (int i : order) {
    na.push_back(a_[i]);
    nb.push_back(b_[i]);
    nc.push_back(c_[i]);
    nf.push_back(face_[i]);
  }
  std::copy(na.begin(), na.end(), a_.begin() + begin);
  std::copy(nb.begin(), nb.end(), b_.begin() + begin);
  std::copy(nc.begin(), nc.end(), c_.begin() + begin);
  std::copy(nf.begin(), nf.end(), face_.begin() + begin);
  const int left = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  const int right = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  nodes_[node].left = left;
  nodes_[node].right = right;
  build(left, begin, mid);
  build(right, mid, end);
}

TriangleTree::Hit TriangleTree::closest(const Vec3& p) const {
  auto box_dist2 = [&](const Node& n) {
    double d = 0;
    for (int k = 0; k < 3; ++k) {
      const double v = p[k] < n.lo[k] ? n.lo[k] - p[k] : (p[k] > n.hi[k] ? p[k] - n.hi[k] : 0.0);
      d += v * v;
    }
    return d;
  };
  double best = std::numeric_limits<double>::infinity();
  Hit hit;
  int stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top) {
    const Node& n = nodes_[stack[--top]];
    if (box_dist2(n) >= best) continue;
    if (n.left < 0) {
      for (int i = n.begin; i < n.end; ++i) {
        const Vec3 q = closest_point_on_triangle(p, a_[i], b_[i], c_[i]);
        const double d2 = (q - p).sqrnorm();
        if (d2 < best) {
          best = d2;
          hit.point = q;
          hit.face = face_[i];
        }
      }
      continue;
    }
    const double dl = box_dist2(nodes_[n.left]), dr = box_dist2(nodes_[n.right]);
    // Push the farther child first so the nearer one is searched first.
    if (dl < dr) {
      if (dr < best) stack[top++] = n.right;
      if (dl < best) stack[top++] = n.left;
    } else {
      if (dl < best) stack[top++] = n.left;
      if (dr < best) stack[top++] = n.right;
    }
  }
  hit.distance = std::sqrt(best);
  return hit;
}

}  // namespace fires::geometry
