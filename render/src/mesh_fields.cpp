#include "fires/render/mesh_fields.hpp"

#include <stdexcept>

#include "fires/geometry/coordinates.hpp"
#include "fires/geometry/curvature.hpp"
#include "fires/geometry/vertex_area.hpp"

namespace fires::render {

namespace {
void set_vertices(MeshData& d, const geometry::TriMesh& mesh) {
  geometry::require_compact(mesh, "render::mesh_data");
  d.positions.resize(mesh.n_vertices());
  for (auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    d.positions[v.idx()] = Vec3f(static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2]));
  }
  const geometry::Coordinates n = geometry::vertex_normals(mesh);
  d.normals.resize(mesh.n_vertices());
  for (Eigen::Index i = 0; i < n.rows(); ++i) d.normals[i] = n.row(i).transpose().cast<float>();
}
std::vector<float> to_float(const Eigen::VectorXd& v) {
  std::vector<float> out(v.size());
  for (Eigen::Index i = 0; i < v.size(); ++i) out[i] = static_cast<float>(v[i]);
  return out;
}
}  // namespace

MeshData mesh_data(const geometry::TriMesh& mesh) {
  MeshData d;
  set_vertices(d, mesh);
  d.face_indices.reserve(3 * mesh.n_faces());
  d.face_offsets.reserve(mesh.n_faces() + 1);
  for (auto f : mesh.faces()) {
    std::uint32_t c[3];
    int k = 0;
    for (auto v : mesh.fv_range(f)) c[k++] = static_cast<std::uint32_t>(v.idx());
    d.add_face(c, 3);
  }
  return d;
}

MeshData mesh_data(const geometry::TriMesh& mesh, const std::vector<std::vector<int>>& faces) {
  MeshData d;
  set_vertices(d, mesh);
  std::vector<std::uint32_t> c;
  for (const auto& face : faces) {
    c.clear();
    for (int v : face) {
      if (v < 0 || static_cast<std::size_t>(v) >= mesh.n_vertices())
        throw std::invalid_argument("a face refers to vertex " + std::to_string(v) + " of " +
                                    std::to_string(mesh.n_vertices()));
      c.push_back(static_cast<std::uint32_t>(v));
    }
    d.add_face(c.data(), c.size());
  }
  return d;
}

std::vector<float> operator_magnitude(const geometry::TriMesh& mesh, const geometry::LaplacianOptions& options) {
  const geometry::Laplacian L = geometry::laplacian(mesh, options);
  const Eigen::MatrixXd delta = L.apply(geometry::vertex_positions(mesh));
  std::vector<float> out(delta.rows());
  for (Eigen::Index i = 0; i < delta.rows(); ++i) out[i] = static_cast<float>(delta.row(i).norm());
  return out;
}

void add_app_a_fields(MeshData& d, const geometry::TriMesh& mesh, const std::vector<float>* operator_values) {
  d.fields[ScalarField::MeanCurvature] = to_float(geometry::mean_curvature(mesh));
  d.fields[ScalarField::GaussianCurvature] = to_float(geometry::gaussian_curvature(mesh));
  d.fields[ScalarField::Area] = to_float(geometry::vertex_areas(mesh));
  d.boundary.clear();
  bool open = false;
  for (const auto v : mesh.vertices()) open = open || mesh.is_boundary(v);
  if (open)
    for (const auto v : mesh.vertices()) d.boundary.push_back(mesh.is_boundary(v) ? 1 : 0);
  if (operator_values) {
    if (operator_values->size() != mesh.n_vertices())
      throw std::invalid_argument("the operator field has " + std::to_string(operator_values->size()) + " values for " +
                                  std::to_string(mesh.n_vertices()) + " vertices");
    d.fields[ScalarField::Operator] = *operator_values;
  } else {
    d.fields[ScalarField::Operator] = operator_magnitude(mesh);
  }
}

}  // namespace fires::render
