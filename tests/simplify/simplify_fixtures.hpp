// Small generated meshes for the simplification tests.
#pragma once

#include <map>
#include <tuple>

#include "fires/geometry/mesh.hpp"

namespace fires::test {

/// The surface of the cube [−1, 1]³ as an n×n grid of split squares per side (closed,
/// outward-oriented, 6n² + 2 vertices).
inline geometry::TriMesh make_cube_grid(int n) {
  using geometry::TriMesh;
  using geometry::Vec3;
  TriMesh m;
  std::map<std::tuple<int, int, int>, TriMesh::VertexHandle> index;
  auto vertex = [&](int x, int y, int z) -> TriMesh::VertexHandle {
    const auto key = std::make_tuple(x, y, z);
    auto it = index.find(key);
    if (it != index.end()) return it->second;
    const auto v = m.add_vertex(Vec3(2.0 * x / n - 1, 2.0 * y / n - 1, 2.0 * z / n - 1));
    index.emplace(key, v);
    return v;
  };
  for (int a = 0; a < 3; ++a) {
    const int u = (a + 1) % 3, w = (a + 2) % 3;  // e_u × e_w = e_a
    for (int side : {0, n}) {
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          auto p = [&](int di, int dj) {
            int c[3];
            c[a] = side;
            c[u] = i + di;
            c[w] = j + dj;
            return vertex(c[0], c[1], c[2]);
          };
          auto q00 = p(0, 0), q10 = p(1, 0), q11 = p(1, 1), q01 = p(0, 1);
          if (side == n) {
            m.add_face(q00, q10, q11);
            m.add_face(q00, q11, q01);
          } else {
            m.add_face(q00, q11, q10);
            m.add_face(q00, q01, q11);
          }
        }
      }
    }
  }
  m.update_normals();
  return m;
}

}  // namespace fires::test
