#include "fires/geometry/smoothing/amcf.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "fires/geometry/curvature.hpp"
#include "fires/geometry/mesh_measures.hpp"
#include "flow_system.hpp"

namespace fires::geometry {
namespace {

// eq. 2.9 in the Perona–Malik form (see amcf.hpp): 1 on flat parts, → 0 for s ≫ v.
double edge_stop(double s, double v) {
  const double r = s / v;
  return 1.0 / (1.0 + r * r);
}

// S_ij = 2 Σ_T A_T ∇φ_iᵀ F_T ∇φ_j, with F_T = I giving −L̄ of the cotangent weights.
SparseMatrix anisotropic_stiffness(const TriMesh& mesh, const FaceCurvature& fc, double v, bool anisotropic) {
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(mesh.n_faces() * 9);
  for (const auto fh : mesh.faces()) {
    Eigen::Vector3d p[3];
    int idx[3], k = 0;
    for (const auto vh : mesh.fv_range(fh)) {
      idx[k] = vh.idx();
      p[k++] = to_eigen(mesh.point(vh));
    }
    const Eigen::Vector3d n = (p[1] - p[0]).cross(p[2] - p[0]);
    const double twice = n.norm();
    const double scale = (p[1] - p[0]).squaredNorm() + (p[2] - p[0]).squaredNorm();
    if (!(twice > 1e-14 * scale)) continue;  // zero-area face: no gradient, no diffusion
    const Eigen::Vector3d nu = n / twice;
    Eigen::Vector3d grad[3];
    for (int c = 0; c < 3; ++c) grad[c] = nu.cross(p[(c + 2) % 3] - p[(c + 1) % 3]) / twice;
    const auto f = fh.idx();
    Eigen::Matrix3d F;
    if (anisotropic) {
      F = edge_stop(std::abs(fc.k1[f]), v) * fc.e1[f] * fc.e1[f].transpose() +
          edge_stop(std::abs(fc.k2[f]), v) * fc.e2[f] * fc.e2[f].transpose();
    } else {
      const double s = std::sqrt(0.5 * (fc.k1[f] * fc.k1[f] + fc.k2[f] * fc.k2[f]));
      F = edge_stop(s, v) * (Eigen::Matrix3d::Identity() - nu * nu.transpose());
    }
    const double area = 0.5 * twice;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) t.emplace_back(idx[a], idx[b], 2.0 * area * grad[a].dot(F * grad[b]));
  }
  SparseMatrix S(static_cast<Eigen::Index>(mesh.n_vertices()), static_cast<Eigen::Index>(mesh.n_vertices()));
  S.setFromTriplets(t.begin(), t.end());
  return S;
}

}  // namespace

SmoothingReport anisotropic_mean_curvature_flow(TriMesh& mesh, const AmcfOptions& o) {
  detail::require_steps("AMCF", o.iterations, o.tau);
  if (!(o.threshold >= 0) || !std::isfinite(o.threshold))
    throw std::invalid_argument("AMCF: threshold must be non-negative");
  require_compact(mesh, "AMCF");
  detail::Stopwatch clock;
  SmoothingReport rep;
  rep.method = "amcf";
  const TriMesh original = mesh;
  const std::vector<int> fixed = detail::fixed_vertices(mesh, o.fix_boundary);
  const double e_mean = edge_lengths(mesh).mean;
  double tau = o.tau;
  if (tau == 0) {
    tau = geometric_time_step(mesh, laplacian(mesh, {LaplacianWeights::Cotangent, LaplacianNormalization::Identity}),
                              fixed);
    rep.tau_auto = true;
  }
  double v_rel = o.threshold;
  if (v_rel == 0) {
    const FaceCurvature fc = face_curvatures(mesh);
    std::vector<double> k(fc.k1.size());
    for (Eigen::Index i = 0; i < fc.k1.size(); ++i) k[i] = std::max(std::abs(fc.k1[i]), std::abs(fc.k2[i])) * e_mean;
    std::nth_element(k.begin(), k.begin() + k.size() / 2, k.end());
    v_rel = k.empty() ? 1.0 : 1.5 * k[k.size() / 2];
    if (!(v_rel > 0)) v_rel = 1.0;
    std::ostringstream s;
    s << "threshold v = " << v_rel << "/mean edge length (1.5 x the median principal curvature)";
    rep.notes.push_back(s.str());
  }
  const double v = v_rel / e_mean;
  SolverOptions so = o.solver;
  if (so.kind == SolverKind::Auto) so.kind = SolverKind::JacobiCG;  // a new matrix every step: no factorisation
  Eigen::MatrixXd x = vertex_positions(mesh);
  try {
    for (int it = 0; it < o.iterations; ++it) {
      const FaceCurvature fc = face_curvatures(mesh);
      SparseMatrix A = tau * anisotropic_stiffness(mesh, fc, v, o.anisotropic);
      SparseMatrix I(A.rows(), A.cols());
      I.setIdentity();
      A += I;  // (I + τS) X̃ = X^n  (D = I as in the other flows)
      detail::ConstrainedSystem system(A, fixed, true, so);
      Eigen::MatrixXd xt = system.solve(x, x);
      rep.max_solver_iterations = std::max(rep.max_solver_iterations, system.solver().last_iterations());
      rep.solver = system.solver().kind();
      if (o.project_on_normal) {
        const Coordinates n = vertex_normals(mesh);
        for (Eigen::Index i = 0; i < x.rows(); ++i) {
          const double d = (xt.row(i) - x.row(i)).dot(n.row(i));
          xt.row(i) = x.row(i) + d * n.row(i);
        }
      }
      x = xt;
      set_vertex_positions(mesh, x);
      if (o.progress) o.progress(it + 1, o.iterations);
    }
  } catch (...) {
    mesh = original;
    throw;
  }
  rep.tau = tau;
  rep.iterations = o.iterations;
  rep.seconds = clock.seconds();
  return rep;
}

}  // namespace fires::geometry
