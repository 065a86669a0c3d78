#include "document.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "fires/geometry/coordinates.hpp"
#include "fires/geometry/curvature.hpp"
#include "fires/geometry/mesh_io.hpp"
#include "fires/geometry/vertex_area.hpp"
#include "fires/render/mesh_fields.hpp"

namespace fires::meshviz {

using namespace fires::geometry;

OperatorSpec default_operator() {
  return {"L X (cotangent, D = 1/(2A))",
          [](const TriMesh& mesh) -> Eigen::MatrixXd { return laplacian(mesh).apply(vertex_positions(mesh)); }};
}

namespace {

PolygonSoup soup_of(const TriMesh& mesh, const std::vector<std::vector<int>>& polygons) {
  PolygonSoup s;
  s.points.reserve(mesh.n_vertices());
  for (auto v : mesh.vertices()) s.points.push_back(mesh.point(v));
  if (!polygons.empty()) {
    s.faces = polygons;
  } else {
    s.faces.reserve(mesh.n_faces());
    for (auto f : mesh.faces()) {
      std::vector<int> c;
      for (auto v : mesh.fv_range(f)) c.push_back(v.idx());
      s.faces.push_back(std::move(c));
    }
  }
  return s;
}

std::vector<float> row_norms(const Eigen::MatrixXd& m) {
  std::vector<float> out(m.rows());
  for (Eigen::Index i = 0; i < m.rows(); ++i) out[i] = static_cast<float>(m.row(i).norm());
  return out;
}

SparseRow row_of(const Eigen::SparseMatrix<double, Eigen::RowMajor>& m, int r) {
  SparseRow out;
  for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(m, r); it; ++it)
    out.emplace_back(static_cast<int>(it.col()), it.value());
  return out;
}

std::string problem_list(const ValidationReport& r) {
  std::string list;
  for (const auto& p : r.problems()) list += (list.empty() ? "" : ", ") + p;
  return list;
}

}  // namespace

MeshState::MeshState(TriMesh mesh, std::vector<std::vector<int>> polygons, std::string description,
                     const OperatorSpec& op)
    : description_(std::move(description)), operator_name_(op.name) {
  require_compact(mesh, "meshviz");
  mesh.update_normals();
  auto owned = std::make_shared<TriMesh>(std::move(mesh));
  mesh_ = owned;
  polygons_ = std::make_shared<const std::vector<std::vector<int>>>(std::move(polygons));
  auto display = std::make_shared<render::MeshData>(polygons_->empty() ? render::mesh_data(*mesh_)
                                                                       : render::mesh_data(*mesh_, *polygons_));
  const std::vector<float> op_values = row_norms(op.values(*mesh_));
  render::add_app_a_fields(*display, *mesh_, &op_values);
  display_ = display;

  const ValidationReport r = validate(soup_of(*mesh_, *polygons_));
  stats_.vertices = r.vertices;
  stats_.edges = r.edges;
  stats_.faces = r.faces;
  stats_.triangles = mesh_->n_faces();
  stats_.genus = r.genus;
  stats_.boundary_loops = r.boundary_loops;
  stats_.boundary_edges = r.boundary_edges;
  stats_.components = r.components;
  const std::vector<float>& h = display->fields.at(render::ScalarField::MeanCurvature);
  if (!h.empty()) {
    double sum = 0, sum2 = 0;
    stats_.mean_curvature_min = stats_.mean_curvature_max = h[0];
    for (float x : h) {
      stats_.mean_curvature_min = std::min<double>(stats_.mean_curvature_min, x);
      stats_.mean_curvature_max = std::max<double>(stats_.mean_curvature_max, x);
      sum += x;
      sum2 += static_cast<double>(x) * x;
    }
    const double n = static_cast<double>(h.size());
    stats_.mean_curvature_average = sum / n;
    stats_.mean_curvature_variance =
        std::max(0.0, sum2 / n - stats_.mean_curvature_average * stats_.mean_curvature_average);
  }
}

std::shared_ptr<const MeshState> MeshState::with_operator(const OperatorSpec& op) const {
  auto copy = std::shared_ptr<MeshState>(new MeshState());
  copy->mesh_ = mesh_;
  copy->polygons_ = polygons_;
  copy->stats_ = stats_;
  copy->description_ = description_;
  copy->operator_name_ = op.name;
  copy->operators_ = operators_;
  auto display = std::make_shared<render::MeshData>(*display_);
  display->fields[render::ScalarField::Operator] = row_norms(op.values(*mesh_));
  copy->display_ = display;
  return copy;
}

void MeshState::prepare_operators() const {
  Operators& ops = *operators_;
  std::call_once(ops.once, [&] {
    const TriMesh& mesh = *mesh_;
    ops.laplacian = laplacian(mesh).matrix();
    const VertexGradient w = vertex_gradient(mesh);
    ops.wx = w.Wx;
    ops.wy = w.Wy;
    ops.wz = w.Wz;
    ops.mean = mean_curvature(mesh);
    ops.gaussian = gaussian_curvature(mesh);
    ops.area = vertex_areas(mesh);
    ops.ready = true;
  });
}

VertexInfo MeshState::vertex_info(int vertex, const OperatorSpec& op) const {
  const TriMesh& mesh = *mesh_;
  if (vertex < 0 || static_cast<std::size_t>(vertex) >= mesh.n_vertices())
    throw std::out_of_range("vertex " + std::to_string(vertex) + " is not in the mesh (" +
                            std::to_string(mesh.n_vertices()) + " vertices)");
  prepare_operators();
  Operators& ops = *operators_;
  VertexInfo info;
  info.vertex = vertex;
  const auto vh = mesh.vertex_handle(vertex);
  const Vec3& p = mesh.point(vh);
  info.position = {p[0], p[1], p[2]};
  info.mean_curvature = ops.mean[vertex];
  info.gaussian_curvature = ops.gaussian[vertex];
  info.area = ops.area[vertex];
  for (auto f : mesh.vf_range(vh)) info.faces.push_back(f.idx());
  for (auto e : mesh.ve_range(vh)) info.edges.push_back(e.idx());
  for (auto v : mesh.vv_range(vh)) info.vertices.push_back(v.idx());
  for (auto* ids : {&info.faces, &info.edges, &info.vertices}) std::sort(ids->begin(), ids->end());
  info.laplacian_row = row_of(ops.laplacian, vertex);
  info.gradient_rows[0] = row_of(ops.wx, vertex);
  info.gradient_rows[1] = row_of(ops.wy, vertex);
  info.gradient_rows[2] = row_of(ops.wz, vertex);
  info.operator_name = op.name;
  std::lock_guard lock(ops.mutex);
  if (ops.values_name != op.name || ops.values.rows() != static_cast<Eigen::Index>(mesh.n_vertices())) {
    ops.values = op.values(mesh);
    ops.values_name = op.name;
  }
  info.operator_value = ops.values.row(vertex).transpose();
  return info;
}

Loaded load_mesh(const std::string& path, const OperatorSpec& op, const LoadOptions& options) {
  PolygonSoup soup;
  try {
    soup = read_polygon_soup(path);
  } catch (const MeshInputError& e) {
    throw LoadError(e.what(), "");
  }
  Loaded out;
  out.input = validate(soup);
  // Points no face refers to change nothing about the surface (scans carry them): dropped, as
  // geometry::load_trimesh does; the vertex ids are then those of the remaining points.
  if (const std::size_t dropped = drop_unreferenced_vertices(soup)) {
    out.notes.push_back("dropped " + std::to_string(dropped) +
                        " points no face refers to (vertex ids count the remaining points)");
    out.input = validate(soup);
  }
  if (!out.input.ok() && !options.repair)
    throw LoadError(path + ": refused: " + problem_list(out.input) +
                        " (File > Open and repair fixes it, as does meshproc repair IN OUT).",
                    out.input.text());
  if (!out.input.ok()) {
    const RepairReport rep = repair(soup);
    for (const auto& c : rep.changes) out.notes.push_back("repaired: " + c);
    const ValidationReport after = validate(soup);
    if (!after.ok())
      throw LoadError(path + ": nothing usable is left after repair: " + problem_list(after) + ".", after.text());
  }
  for (const auto& w : validate(soup).warnings()) out.notes.push_back(w);
  // Display the file's polygons; the operators work on their fan triangulation (same vertices).
  const bool polygons = std::any_of(soup.faces.begin(), soup.faces.end(), [](const auto& f) { return f.size() > 3; });
  std::vector<std::vector<int>> faces = polygons ? soup.faces : std::vector<std::vector<int>>();
  if (polygons) {
    triangulate(soup);
    const ValidationReport tri = validate(soup);
    if (!tri.ok()) {
      if (!options.repair)
        throw LoadError(path + ": refused: " + problem_list(tri) + " after triangulating its polygons.", tri.text());
      repair(soup);
      faces.clear();  // the repaired triangles no longer match the polygons
    }
  }
  TriMesh mesh;
  try {
    mesh = build_trimesh(soup, path);
  } catch (const MeshInputError& e) {
    throw LoadError(e.what(), validate(soup).text());
  }
  if (!faces.empty() && mesh.n_vertices() != soup.points.size()) faces.clear();
  out.state = std::make_shared<MeshState>(std::move(mesh), std::move(faces), "opened " + path, op);
  return out;
}

Document::Document(std::string path, std::shared_ptr<const MeshState> initial, std::size_t max_undo)
    : path_(std::move(path)), current_(std::move(initial)), max_undo_(std::max<std::size_t>(1, max_undo)) {}

void Document::push(std::shared_ptr<const MeshState> next) {
  undo_.push_back(std::move(current_));
  if (undo_.size() > max_undo_) undo_.erase(undo_.begin());
  current_ = std::move(next);
  redo_.clear();
  ++revision_;
}

void Document::replace_current(std::shared_ptr<const MeshState> same) {
  current_ = std::move(same);
  ++revision_;
}

bool Document::undo() {
  if (undo_.empty()) return false;
  redo_.push_back(std::move(current_));
  current_ = std::move(undo_.back());
  undo_.pop_back();
  ++revision_;
  return true;
}

bool Document::redo() {
  if (redo_.empty()) return false;
  undo_.push_back(std::move(current_));
  current_ = std::move(redo_.back());
  redo_.pop_back();
  ++revision_;
  return true;
}

}  // namespace fires::meshviz
