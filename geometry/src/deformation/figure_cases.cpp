#include "fires/geometry/deformation/figure_cases.hpp"

#include <cmath>
#include <stdexcept>

#include "fires/geometry/deformation/vertex_selection.hpp"
#include "fires/geometry/primitives.hpp"

namespace fires::geometry {

TriMesh make_bumpy_plane(int n, double size, int bumps_per_side, double amplitude) {
  if (n < 3 || bumps_per_side < 1 || !(size > 0))
    throw std::invalid_argument("make_bumpy_plane: needs n >= 3, bumps_per_side >= 1 and size > 0");
  TriMesh mesh = make_grid(n, n, size, size);
  const double sigma = size / (5.0 * bumps_per_side);
  for (const auto v : mesh.vertices()) {
    Vec3 p = mesh.point(v) - Vec3(size / 2, size / 2, 0);
    double z = 0;
    for (int a = 0; a < bumps_per_side; ++a)
      for (int b = 0; b < bumps_per_side; ++b) {
        const double cx = -size / 2 + size * (a + 0.5) / bumps_per_side;
        const double cy = -size / 2 + size * (b + 0.5) / bumps_per_side;
        const double r2 = (p[0] - cx) * (p[0] - cx) + (p[1] - cy) * (p[1] - cy);
        z += amplitude * std::exp(-r2 / (2 * sigma * sigma));
      }
    p[2] = z;
    mesh.set_point(v, p);
  }
  mesh.update_normals();
  return mesh;
}

TriMesh make_cylinder(double radius, double length, int around, int along, int cap_rings) {
  if (around < 3 || along < 1 || cap_rings < 0 || !(radius > 0) || !(length > 0))
    throw std::invalid_argument(
        "make_cylinder: needs around >= 3, along >= 1, cap_rings >= 0, radius > 0 and length > 0");
  TriMesh mesh;
  std::vector<std::vector<TriMesh::VertexHandle>> rings;
  auto ring = [&](double z, double r, double phase) {
    std::vector<TriMesh::VertexHandle> vs;
    for (int j = 0; j < around; ++j) {
      const double t = 2 * M_PI * (j + phase) / around;
      vs.push_back(mesh.add_vertex(Vec3(r * std::cos(t), r * std::sin(t), z)));
    }
    return vs;
  };
  for (int k = 0; k <= along; ++k) rings.push_back(ring(length * k / along, radius, 0.5 * (k % 2)));
  // side: ring k (phase 0.5·(k%2)) to ring k+1, counter-clockwise seen from outside
  for (int k = 0; k < along; ++k) {
    const auto& a = rings[static_cast<std::size_t>(k)];
    const auto& b = rings[static_cast<std::size_t>(k) + 1];
    for (int j = 0; j < around; ++j) {
      const int j1 = (j + 1) % around;
      if (k % 2 == 0) {  // b[j] sits between a[j] and a[j+1]
        mesh.add_face(a[static_cast<std::size_t>(j)], a[static_cast<std::size_t>(j1)], b[static_cast<std::size_t>(j)]);
        mesh.add_face(b[static_cast<std::size_t>(j)], a[static_cast<std::size_t>(j1)], b[static_cast<std::size_t>(j1)]);
      } else {  // a[j] sits between b[j] and b[j+1]
        mesh.add_face(a[static_cast<std::size_t>(j)], b[static_cast<std::size_t>(j1)], b[static_cast<std::size_t>(j)]);
        mesh.add_face(a[static_cast<std::size_t>(j)], a[static_cast<std::size_t>(j1)], b[static_cast<std::size_t>(j1)]);
      }
    }
  }
  if (cap_rings > 0) {
    // each cap: concentric rings inwards, the same vertex count, then the centre
    for (int side = 0; side < 2; ++side) {
      const int k = side == 0 ? 0 : along;
      const double z = side == 0 ? 0.0 : length;
      const double phase = 0.5 * (k % 2);
      std::vector<TriMesh::VertexHandle> outer = rings[static_cast<std::size_t>(k)];
      for (int c = 1; c <= cap_rings; ++c) {
        const double r = radius * (1.0 - static_cast<double>(c) / (cap_rings + 1));
        const double ph = phase + 0.5 * (c % 2);
        std::vector<TriMesh::VertexHandle> inner = ring(z, r, ph);
        const bool shifted = (c % 2) == 1;  // inner[j] between outer[j] and outer[j+1]
        for (int j = 0; j < around; ++j) {
          const int j1 = (j + 1) % around;
          const auto o0 = outer[static_cast<std::size_t>(j)], o1 = outer[static_cast<std::size_t>(j1)];
          const auto i0 = inner[static_cast<std::size_t>(j)], i1 = inner[static_cast<std::size_t>(j1)];
          // the bottom cap faces −z, the top cap +z
          if (shifted) {
            if (side == 0) {
              mesh.add_face(o1, o0, i0);
              mesh.add_face(i0, i1, o1);
            } else {
              mesh.add_face(o0, o1, i0);
              mesh.add_face(i1, i0, o1);
            }
          } else {  // outer[j] between inner[j−1] and inner[j]: inner[j] between outer[j], outer[j+1] shifted back
            if (side == 0) {
              mesh.add_face(o1, o0, i1);
              mesh.add_face(o0, i0, i1);
            } else {
              mesh.add_face(o0, o1, i1);
              mesh.add_face(i0, o0, i1);
            }
          }
        }
        outer = inner;
      }
      const auto centre = mesh.add_vertex(Vec3(0, 0, z));
      for (int j = 0; j < around; ++j) {
        const auto o0 = outer[static_cast<std::size_t>(j)], o1 = outer[static_cast<std::size_t>((j + 1) % around)];
        if (side == 0)
          mesh.add_face(o1, o0, centre);
        else
          mesh.add_face(o0, o1, centre);
      }
    }
  }
  mesh.update_normals();
  return mesh;
}

DeformationCase bumpy_plane_case(double resolution) {
  DeformationCase c;
  c.name = "bumpy-plane";
  const int n = std::max(5, static_cast<int>(std::lround(61 * resolution)));
  c.mesh = make_bumpy_plane(n);
  for (const auto v : c.mesh.vertices()) {
    const Vec3& p = c.mesh.point(v);
    if (std::max(std::abs(p[0]), std::abs(p[1])) >= 0.85 - 1e-9) c.fixed.push_back(v.idx());
    if (p[0] * p[0] + p[1] * p[1] <= 0.2 * 0.2) c.handle.push_back(v.idx());
  }
  c.transform = Eigen::Translation3d(0, 0, 0.4);
  c.description = "F: |x| or |y| >= 0.85 of [-1,1]^2; H: disk r <= 0.2; H lifted by 0.4 along z";
  return c;
}

DeformationCase cylinder_case(double resolution) {
  DeformationCase c;
  c.name = "cylinder";
  const double radius = 0.05, length = 2.0;
  const int around = std::max(6, static_cast<int>(std::lround(16 * resolution)));
  const int along = std::max(10, static_cast<int>(std::lround(102 * resolution)));
  c.mesh = make_cylinder(radius, length, around, along, 2);
  const double z0 = 0.1 * length, z1 = 0.9 * length;
  for (const auto v : c.mesh.vertices()) {
    const double z = c.mesh.point(v)[2];
    if (z <= z0 + 1e-9) c.fixed.push_back(v.idx());
    if (z >= z1 - 1e-9) c.handle.push_back(v.idx());
  }
  const double ell = z1 - z0, R = 2 * ell / M_PI;
  const Eigen::Vector3d pivot(R * (1 - M_PI / 4), 0, z0 + ell / 2);
  c.transform = Eigen::Translation3d(pivot) * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()) *
                Eigen::Translation3d(-pivot);
  c.description =
      "F: z <= 0.2 (bottom tenth); H: z >= 1.8 (top tenth); H rotated 90 deg about y around the "
      "quarter-circle-bend pivot";
  return c;
}

DeformationCase cube_case(double resolution) {
  DeformationCase c;
  c.name = "cube";
  c.mesh = make_cube_grid(std::max(2, static_cast<int>(std::lround(16 * resolution))));
  for (const auto v : c.mesh.vertices()) {
    const double z = c.mesh.point(v)[2];
    if (z <= -1 + 1e-9) c.fixed.push_back(v.idx());
    if (z >= 1 - 1e-9) c.handle.push_back(v.idx());
  }
  c.transform = Eigen::Translation3d(0, 0, 0.3) * Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitZ());
  c.description = "F: the bottom face z = -1; H: the top face z = 1, twisted 45 deg about z and lifted by 0.3";
  return c;
}

}  // namespace fires::geometry
