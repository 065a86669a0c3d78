#include "fires/geometry/simplify/multilevel_simplification.hpp"

#include <cmath>
#include <stdexcept>

namespace fires::geometry {

std::vector<double> level_percentages(int levels, double percentage) {
  if (levels < 1) throw std::invalid_argument("the number of levels must be at least 1");
  if (levels == 1) return {percentage};
  std::vector<double> per(levels);
  const double n = levels;
  for (int k = 0; k < levels; ++k) per[k] = (3.0 * (n - 1) - 2.0 * k) / (2.0 * n * (n - 1)) * percentage;  // eq. 2.99
  return per;
}

std::size_t target_edge_count(std::size_t edges, double percentage) {
  const double keep = static_cast<double>(edges) * (1.0 - percentage / 100.0);
  return static_cast<std::size_t>(std::llround(std::max(0.0, keep)));
}

MultilevelResult simplify_multilevel(TriMesh& mesh, const MultilevelParams& params,
                                     const std::function<std::vector<double>(const TriMesh&)>& mean_curvature) {
  if (!(params.percentage > 0 && params.percentage < 100))
    throw std::invalid_argument("the percentage of edges to remove must be in (0, 100)");
  const std::vector<double> per = level_percentages(params.levels, params.percentage);
  MultilevelResult result;
  result.edges_in = mesh.n_edges();
  result.faces_in = mesh.n_faces();
  result.vertices_in = mesh.n_vertices();
  result.target_edges = target_edge_count(result.edges_in, params.percentage);

  VertexFields fields;
  fields.quadrics = vertex_quadrics(mesh, params.decimate);
  const bool need_curvature = params.smoothing || params.decimate.exponents.curvature != 0 ||
                              params.decimate.exponents.curvdiff != 0;
  double removed = 0;
  for (int k = 0; k < params.levels; ++k) {
    LevelReport rep;
    rep.level = k;
    rep.percentage = per[k];
    removed += per[k];
    rep.target_edges = k + 1 == params.levels ? result.target_edges : target_edge_count(result.edges_in, removed);
    // H_k = MeanCurvature(X^(k)), or H_0 carried through the collapses (--keep-mc).
    if (need_curvature && (k == 0 || !params.keep_curvature || fields.curvature.size() != mesh.n_vertices())) {
      if (params.progress) params.progress("curvature", k, 0.0);
      fields.curvature = mean_curvature(mesh);
    }
    // X̃^(k) = Clusterize(X^(k), H_k).
    fields.guide.clear();
    if (params.smoothing) {
      if (params.progress) params.progress("clustering", k, 0.0);
      std::vector<Vec3> moved = p_laplacian_flow(mesh, fields.curvature, params.flow);
      if (params.clustering == ClusteringUse::move) {
        for (auto v : mesh.vertices()) mesh.set_point(v, moved[v.idx()]);
        mesh.update_normals();
      } else {
        fields.guide = std::move(moved);
      }
    }
    // X^(k+1) = Decimate(X̃^(k), PER, k, H_k).
    if (params.decimation) {
      DecimationParams dp = params.decimate;
      if (params.progress) {
        dp.progress = [&](double f) { params.progress("decimation", k, f); };
        params.progress("decimation", k, 0.0);
      }
      const DecimationResult d = decimate(mesh, rep.target_edges, dp, fields);
      rep.refused = d.refused;
      rep.reached_target = d.reached_target;
      if (params.progress) params.progress("decimation", k, 1.0);
    }
    if (!params.keep_curvature) fields.curvature.clear();
    rep.edges = mesh.n_edges();
    rep.faces = mesh.n_faces();
    rep.vertices = mesh.n_vertices();
    result.reached_target = result.reached_target && (rep.reached_target || !params.decimation);
    result.levels.push_back(rep);
    if (params.on_level) params.on_level(k, mesh);
  }
  return result;
}

}  // namespace fires::geometry
