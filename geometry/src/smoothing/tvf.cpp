#include "fires/geometry/smoothing/tvf.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "fires/geometry/differential_operators.hpp"
#include "fires/geometry/mesh_measures.hpp"
#include "fires/geometry/vertex_area.hpp"
#include "flow_system.hpp"

namespace fires::geometry {

SmoothingReport total_variation_flow(TriMesh& mesh, const TvfOptions& o) {
  detail::require_steps("TVF", o.iterations, o.tau);
  if (o.outer_iterations < 1) throw std::invalid_argument("TVF: outer_iterations must be at least 1");
  require_compact(mesh, "TVF");
  detail::Stopwatch clock;
  SmoothingReport rep;
  rep.method = "tvf";
  const double tau = o.tau > 0 ? o.tau : 1.0;
  rep.tau_auto = o.tau == 0;
  const double e_mean = edge_lengths(mesh).mean;
  if (!(e_mean > 0)) throw std::invalid_argument("TVF: the mesh has no edges");
  const double mu = 1.0 / (tau * e_mean * e_mean);  // fidelity of eq. 2.16
  const std::vector<int> fixed = detail::fixed_vertices(mesh, o.fix_boundary);
  const Eigen::Index nf = static_cast<Eigen::Index>(mesh.n_faces());
  Eigen::MatrixXd x = vertex_positions(mesh);
  Eigen::MatrixXd V = Eigen::MatrixXd::Zero(3 * nf, 3);  // dual field: per face, the 3×3 block of ∇X
  double tau_dual_first = 0;
  for (int outer = 0; outer < o.outer_iterations; ++outer) {
    const SparseMatrix G = face_gradient_matrix(mesh);
    const SparseMatrix Gt = G.transpose();
    const Eigen::VectorXd area = face_areas(mesh);
    const Eigen::VectorXd mass = vertex_areas(mesh, VertexAreaKind::Barycentric);
    Eigen::VectorXd row_area(3 * nf);
    for (Eigen::Index f = 0; f < nf; ++f) row_area.segment<3>(3 * f).setConstant(area[f]);
    // div V = −M⁻¹ Gᵀ (A ⊙ V): the negative adjoint of G in the area-weighted inner products.
    auto div = [&](const Eigen::MatrixXd& W) -> Eigen::MatrixXd {
      return -(mass.cwiseInverse().asDiagonal() * (Gt * (row_area.asDiagonal() * W)));
    };
    // ‖div‖² = λ_max(M⁻¹ Gᵀ A G), by power iteration.
    double lmax = 0;
    {
      Eigen::VectorXd v(x.rows());
      for (Eigen::Index i = 0; i < v.size(); ++i) v[i] = std::sin(1.0 + 12.9898 * static_cast<double>(i));
      v.normalize();
      for (int k = 0; k < 40; ++k) {
        Eigen::VectorXd w = mass.cwiseInverse().asDiagonal() * (Gt * (row_area.asDiagonal() * (G * v)));
        const double nrm = w.norm();
        if (!(nrm > 0)) break;
        lmax = nrm;
        v = w / nrm;
      }
    }
    if (!(lmax > 0)) throw std::invalid_argument("TVF: the mesh has no non-degenerate face");
    const double tau_dual = 0.9 / (1.05 * lmax);  // 5 % margin on the power-iteration estimate
    if (outer == 0) tau_dual_first = tau_dual;
    V.setZero();  // V⁰ = 0 for every ROF solve
    const Eigen::MatrixXd f = x;
    for (int k = 0; k < o.iterations; ++k) {
      const Eigen::MatrixXd g = G * (div(V) - mu * f);  // ∇(div V − μ f)
      for (Eigen::Index t = 0; t < nf; ++t) {
        const auto block = g.middleRows<3>(3 * t);
        const double norm = block.norm();  // Frobenius: couples x, y, z
        V.middleRows<3>(3 * t) = (V.middleRows<3>(3 * t) + tau_dual * block) / (1.0 + tau_dual * norm);
      }
      if (o.progress && (k + 1) % 10 == 0) o.progress(outer * o.iterations + k + 1, o.outer_iterations * o.iterations);
    }
    x = f - div(V) / mu;
    for (int i : fixed) x.row(i) = f.row(i);
    if (!x.allFinite()) throw SolverError("TVF produced non-finite positions");
    set_vertex_positions(mesh, x);
  }
  std::ostringstream s;
  s << "fidelity mu = " << mu << " (1/(tau e^2)), dual step " << tau_dual_first << " (0.9/||div||^2)";
  rep.notes.push_back(s.str());
  rep.tau = tau;
  rep.iterations = o.iterations;
  rep.seconds = clock.seconds();
  return rep;
}

}  // namespace fires::geometry
