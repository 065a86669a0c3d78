#include "fires/geometry/reconstruction/catmull_clark.hpp"

#include <opensubdiv/far/error.h>
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include <Eigen/SparseLU>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>

#include "fires/geometry/solvers.hpp"

namespace fires::geometry {

namespace {

namespace Far = OpenSubdiv::Far;
namespace Sdc = OpenSubdiv::Sdc;

// A position as OpenSubdiv's primvar interface wants it.
// A position and one scalar carried along (a per-vertex value refined like a coordinate).
struct Point {
  double p[4];
  void Clear(void* = nullptr) { p[0] = p[1] = p[2] = p[3] = 0; }
  void AddWithWeight(const Point& s, double w) {
    p[0] += w * s.p[0];
    p[1] += w * s.p[1];
    p[2] += w * s.p[2];
    p[3] += w * s.p[3];
  }
};

// A control vertex as a source and a row of a stencil matrix as a destination, so applying a
// mask records its weights instead of mixing positions.
struct Basis {
  int index;
};
struct StencilRow {
  std::vector<std::pair<int, double>>* entries = nullptr;
  void Clear(void* = nullptr) { entries->clear(); }
  void AddWithWeight(const Basis& s, double w) { entries->emplace_back(s.index, w); }
};

thread_local std::string osd_error;
void record_error(Far::ErrorType, const char* message) { osd_error = message ? message : "unknown error"; }
void ignore_warning(const char*) {}

std::unique_ptr<Far::TopologyRefiner> make_refiner(const ControlMesh& cage, const CatmullClarkOptions& options) {
  static std::once_flag once;
  std::call_once(once, [] {
    Far::SetErrorCallback(record_error);
    Far::SetWarningCallback(ignore_warning);
  });
  std::vector<int> sizes(cage.num_faces());
  for (int f = 0; f < cage.num_faces(); ++f) sizes[f] = cage.face_size(f);
  std::vector<int> crease_pairs;
  std::vector<float> crease_weights;
  crease_pairs.reserve(cage.creases.size() * 2);
  for (const auto& c : cage.creases) {
    crease_pairs.push_back(c.a);
    crease_pairs.push_back(c.b);
    crease_weights.push_back(static_cast<float>(std::min(c.sharpness, kInfinitelySharp)));
  }
  std::vector<int> corner_vertices;
  std::vector<float> corner_weights;
  for (const auto& c : cage.corners) {
    corner_vertices.push_back(c.vertex);
    corner_weights.push_back(static_cast<float>(std::min(c.sharpness, kInfinitelySharp)));
  }
  Far::TopologyDescriptor desc;
  desc.numVertices = cage.num_vertices();
  desc.numFaces = cage.num_faces();
  desc.numVertsPerFace = sizes.data();
  desc.vertIndicesPerFace = cage.face_vertices.data();
  desc.numCreases = static_cast<int>(crease_weights.size());
  desc.creaseVertexIndexPairs = crease_pairs.data();
  desc.creaseWeights = crease_weights.data();
  desc.numCorners = static_cast<int>(corner_weights.size());
  desc.cornerVertexIndices = corner_vertices.data();
  desc.cornerWeights = corner_weights.data();

  Sdc::Options sdc;
  sdc.SetVtxBoundaryInterpolation(options.boundary_corners ? Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER
                                                           : Sdc::Options::VTX_BOUNDARY_EDGE_ONLY);
  sdc.SetCreasingMethod(options.chaikin_creases ? Sdc::Options::CREASE_CHAIKIN : Sdc::Options::CREASE_UNIFORM);
  sdc.SetTriangleSubdivision(Sdc::Options::TRI_SUB_CATMARK);
  using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
  osd_error.clear();
  std::unique_ptr<Far::TopologyRefiner> refiner(Factory::Create(desc, Factory::Options(Sdc::SCHEME_CATMARK, sdc)));
  if (!refiner) throw std::runtime_error("OpenSubdiv rejected the control mesh: " + osd_error);
  return refiner;
}

// The cage of one refiner level, with its sharp edges and corners.
ControlMesh level_mesh(const Far::TopologyLevel& level, const std::vector<Point>& positions) {
  ControlMesh out;
  out.points.resize(positions.size());
  for (std::size_t i = 0; i < positions.size(); ++i)
    out.points[i] = Vec3(positions[i].p[0], positions[i].p[1], positions[i].p[2]);
  const int nf = level.GetNumFaces();
  out.face_offsets.reserve(nf + 1);
  out.face_vertices.reserve(static_cast<std::size_t>(nf) * 4);
  for (int f = 0; f < nf; ++f) {
    const auto fv = level.GetFaceVertices(f);
    out.face_vertices.insert(out.face_vertices.end(), fv.begin(), fv.end());
    out.face_offsets.push_back(static_cast<int>(out.face_vertices.size()));
  }
  for (int e = 0; e < level.GetNumEdges(); ++e) {
    const float s = level.GetEdgeSharpness(e);
    if (s > 0 && !level.IsEdgeBoundary(e)) {
      const auto ev = level.GetEdgeVertices(e);
      out.creases.push_back({ev[0], ev[1], static_cast<double>(s)});
    }
  }
  for (int v = 0; v < level.GetNumVertices(); ++v) {
    const float s = level.GetVertexSharpness(v);
    if (s > 0) out.corners.push_back({v, static_cast<double>(s)});
  }
  return out;
}

}  // namespace

Refinement refine_catmull_clark(const ControlMesh& cage, int levels, const CatmullClarkOptions& options,
                                const std::vector<double>* vertex_values) {
  if (vertex_values && vertex_values->size() != cage.points.size())
    throw std::invalid_argument("Catmull-Clark: one value per cage vertex is needed");
  if (levels < 0) throw std::invalid_argument("Catmull-Clark: the number of levels must be >= 0");
  check_control_mesh(cage, "Catmull-Clark cage");
  if (options.project_to_limit && levels == 0 && !cage.all_quads())
    throw std::invalid_argument("Catmull-Clark: limit projection of an unrefined cage needs all quads");
  auto refiner = make_refiner(cage, options);
  if (levels > 0) {
    Far::TopologyRefiner::UniformOptions uniform(levels);
    uniform.fullTopologyInLastLevel = true;
    refiner->RefineUniform(uniform);
  }
  std::vector<Point> current(cage.points.size());
  for (std::size_t i = 0; i < cage.points.size(); ++i)
    current[i] = {{cage.points[i][0], cage.points[i][1], cage.points[i][2], vertex_values ? (*vertex_values)[i] : 0.0}};
  Far::PrimvarRefinerReal<double> primvar(*refiner);
  Refinement out;
  out.vertex_image.resize(cage.points.size());
  for (std::size_t i = 0; i < out.vertex_image.size(); ++i) out.vertex_image[i] = static_cast<int>(i);
  out.face_origin.resize(cage.num_faces());
  for (int f = 0; f < cage.num_faces(); ++f) out.face_origin[f] = f;
  if (options.track_edges)
    for (const auto& [a, b] : control_mesh_edges(cage)) out.edge_chains.push_back({a, b});
  for (int level = 1; level <= levels; ++level) {
    std::vector<Point> next(refiner->GetLevel(level).GetNumVertices());
    Point* dst = next.data();
    primvar.Interpolate(level, current.data(), dst);
    current.swap(next);
    const Far::TopologyLevel& parent = refiner->GetLevel(level - 1);
    for (int& v : out.vertex_image) v = parent.GetVertexChildVertex(v);
    for (auto& chain : out.edge_chains) {
      std::vector<int> next;
      next.reserve(chain.size() * 2);
      for (std::size_t k = 0; k + 1 < chain.size(); ++k) {
        next.push_back(parent.GetVertexChildVertex(chain[k]));
        next.push_back(parent.GetEdgeChildVertex(parent.FindEdge(chain[k], chain[k + 1])));
      }
      next.push_back(parent.GetVertexChildVertex(chain.back()));
      chain.swap(next);
    }
    const Far::TopologyLevel& child = refiner->GetLevel(level);
    std::vector<int> origin(child.GetNumFaces());
    for (int f = 0; f < child.GetNumFaces(); ++f) origin[f] = out.face_origin[child.GetFaceParentFace(f)];
    out.face_origin.swap(origin);
  }
  if (options.project_to_limit) {
    std::vector<Point> limit(current.size());
    osd_error.clear();
    Point* dst = limit.data();
    primvar.Limit(current.data(), dst);
    if (!osd_error.empty()) throw std::runtime_error("OpenSubdiv limit evaluation failed: " + osd_error);
    current.swap(limit);
  }
  out.mesh = level_mesh(refiner->GetLevel(levels), current);
  if (vertex_values) {
    out.values.resize(current.size());
    for (std::size_t i = 0; i < current.size(); ++i) out.values[i] = current[i].p[3];
  }
  if (levels == 0) {
    // Keep the caller's tags as they are (boundary edges were never creases there).
    out.mesh.creases = cage.creases;
    out.mesh.corners = cage.corners;
  }
  return out;
}

ControlMesh catmull_clark(const ControlMesh& cage, int levels, const CatmullClarkOptions& options) {
  return refine_catmull_clark(cage, levels, options).mesh;
}

SparseMatrix limit_matrix(const ControlMesh& cage, const CatmullClarkOptions& options) {
  check_control_mesh(cage, "Catmull-Clark cage");
  if (!cage.all_quads()) throw std::invalid_argument("Catmull-Clark limit masks: the cage must be all quads");
  auto refiner = make_refiner(cage, options);
  const int n = cage.num_vertices();
  std::vector<Basis> basis(n);
  for (int i = 0; i < n; ++i) basis[i].index = i;
  std::vector<std::vector<std::pair<int, double>>> rows(n);
  std::vector<StencilRow> stencil(n);
  for (int i = 0; i < n; ++i) stencil[i].entries = &rows[i];
  Far::PrimvarRefinerReal<double> primvar(*refiner);
  osd_error.clear();
  StencilRow* dst = stencil.data();
  primvar.Limit(basis.data(), dst);
  if (!osd_error.empty()) throw std::runtime_error("OpenSubdiv limit masks failed: " + osd_error);
  std::vector<Eigen::Triplet<double>> triplets;
  for (int i = 0; i < n; ++i)
    for (const auto& [j, w] : rows[i]) triplets.emplace_back(i, j, w);
  SparseMatrix M(n, n);
  M.setFromTriplets(triplets.begin(), triplets.end());
  return M;
}

std::vector<Vec3> limit_positions(const ControlMesh& cage, const CatmullClarkOptions& options) {
  const SparseMatrix M = limit_matrix(cage, options);
  Eigen::MatrixXd X(cage.num_vertices(), 3);
  for (int i = 0; i < cage.num_vertices(); ++i)
    for (int c = 0; c < 3; ++c) X(i, c) = cage.points[i][c];
  const Eigen::MatrixXd Y = M * X;
  std::vector<Vec3> out(cage.points.size());
  for (int i = 0; i < cage.num_vertices(); ++i) out[i] = Vec3(Y(i, 0), Y(i, 1), Y(i, 2));
  return out;
}

ControlMesh interpolating_cage(const ControlMesh& cage, const CatmullClarkOptions& options,
                               std::vector<double>* vertex_values) {
  if (vertex_values && vertex_values->size() != cage.points.size())
    throw std::invalid_argument("interpolating Catmull-Clark cage: one value per vertex is needed");
  const SparseMatrix M = limit_matrix(cage, options);
  Eigen::SparseLU<SparseMatrix> lu;
  lu.compute(M);
  if (lu.info() != Eigen::Success)
    throw SolverError("interpolating Catmull-Clark cage: the limit-mask matrix is singular");
  const int columns = vertex_values ? 4 : 3;
  Eigen::MatrixXd X(cage.num_vertices(), columns);
  for (int i = 0; i < cage.num_vertices(); ++i) {
    for (int c = 0; c < 3; ++c) X(i, c) = cage.points[i][c];
    if (vertex_values) X(i, 3) = (*vertex_values)[i];
  }
  const Eigen::MatrixXd P = lu.solve(X);
  if (lu.info() != Eigen::Success || !P.allFinite())
    throw SolverError("interpolating Catmull-Clark cage: the limit-mask system could not be solved");
  ControlMesh out = cage;
  for (int i = 0; i < cage.num_vertices(); ++i) out.points[i] = Vec3(P(i, 0), P(i, 1), P(i, 2));
  if (vertex_values)
    for (int i = 0; i < cage.num_vertices(); ++i) (*vertex_values)[i] = P(i, 3);
  return out;
}

}  // namespace fires::geometry
