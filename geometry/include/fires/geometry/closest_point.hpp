// fires/geometry/closest_point.hpp — closest points on a triangle mesh (AABB tree).
#pragma once

#include <memory>
#include <vector>

#include "fires/geometry/mesh.hpp"

namespace fires::geometry {

/// Closest point on triangle (a, b, c) to p (Ericson, Real-Time Collision Detection §5.1.5);
/// exact for degenerate triangles too.
Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

/// A bounding-volume hierarchy over the faces of a triangle mesh, built once; queries are
/// thread-safe. The mesh's geometry is copied, so the tree stays valid if the mesh changes.
class TriangleTree {
 public:
  /// Throws std::invalid_argument for a mesh without faces.
  explicit TriangleTree(const TriMesh& mesh);
  ~TriangleTree();
  TriangleTree(TriangleTree&&) noexcept;

  struct Hit {
    double distance = 0;
    int face = -1;
    Vec3 point;
  };
  /// The closest surface point to p.
  Hit closest(const Vec3& p) const;

 private:
  struct Node;
  std::vector<Vec3> a_, b_, c_;
  std::vector<int> face_;
  std::vector<Node> nodes_;
  void build(int node, int begin, int end);
};

}  // namespace fires::geometry
