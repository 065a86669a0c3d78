#include "fires/geometry/remesh/regularization.hpp"

#include <Eigen/SparseCore>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "fires/geometry/coordinates.hpp"
#include "fires/geometry/curvature.hpp"
#include "fires/geometry/laplacian.hpp"
#include "fires/geometry/solvers.hpp"
#include <Eigen/IterativeLinearSolvers>
#include "fires/geometry/vertex_area.hpp"

namespace fires::geometry {

const char* to_string(RegularizationMethod m) { return m == RegularizationMethod::LF ? "lf" : "ar"; }
const char* to_string(Diffusivity d) { return d == Diffusivity::Printed ? "printed" : "rational"; }
const char* to_string(ArWeights w) { return w == ArWeights::Cotangent ? "cotangent" : "uniform"; }

namespace {

// One-ring adjacency in compressed rows: neighbours j of i with the edge index and the clipped
// cotangent weight w_ij = max(0, cot α_ij + cot β_ij).
struct Rings {
  std::vector<int> start, nbr, edge;
  std::vector<double> cot, raw;  // clipped and unclipped cot α_ij + cot β_ij
  int degree(int i) const { return start[i + 1] - start[i]; }
};

Rings build_rings(const TriMesh& mesh, bool uniform) {
  const int n = static_cast<int>(mesh.n_vertices());
  std::vector<double> edge_cot(mesh.n_edges(), 0.0);
  for (const auto f : mesh.faces()) {
    TriMesh::HalfedgeHandle h[3];
    h[0] = mesh.halfedge_handle(f);
    h[1] = mesh.next_halfedge_handle(h[0]);
    h[2] = mesh.next_halfedge_handle(h[1]);
    // Corner k is the from-vertex of h[k]; the edge opposite it is h[(k + 1) % 3].
    const auto c =
        triangle_cotangents(mesh.point(mesh.from_vertex_handle(h[0])), mesh.point(mesh.from_vertex_handle(h[1])),
                            mesh.point(mesh.from_vertex_handle(h[2])));
    for (int k = 0; k < 3; ++k) edge_cot[mesh.edge_handle(h[(k + 1) % 3]).idx()] += c[k];
  }
  Rings r;
  r.start.assign(n + 1, 0);
  for (const auto v : mesh.vertices()) r.start[v.idx() + 1] = static_cast<int>(mesh.valence(v));
  for (int i = 0; i < n; ++i) r.start[i + 1] += r.start[i];
  r.nbr.resize(r.start[n]);
  r.edge.resize(r.start[n]);
  r.cot.resize(r.start[n]);
  r.raw.resize(r.start[n]);
  for (const auto v : mesh.vertices()) {
    int k = r.start[v.idx()];
    for (const auto h : mesh.voh_range(v)) {
      r.nbr[k] = mesh.to_vertex_handle(h).idx();
      r.edge[k] = mesh.edge_handle(h).idx();
      r.raw[k] = edge_cot[r.edge[k]];
      r.cot[k] = uniform ? 1.0 : std::max(0.0, r.raw[k]);
      ++k;
    }
  }
  return r;
}

// Operator 2.39 from per-entry products w_ij·W_ij: row i = (1/Σ_j w_ij)·(w_ij W_ij off the
// diagonal, −Σ_j w_ij W_ij on it). A row whose cotangent weights all vanish uses w_ij = 1.
SparseMatrix operator_239(const Rings& r, const std::vector<double>& W) {
  const int n = static_cast<int>(r.start.size()) - 1;
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(r.nbr.size() + n);
  for (int i = 0; i < n; ++i) {
    double wsum = 0;
    for (int k = r.start[i]; k < r.start[i + 1]; ++k) wsum += r.cot[k];
    const bool uniform = !(wsum > 0);
    if (uniform) wsum = r.degree(i);
    double diag = 0;
    for (int k = r.start[i]; k < r.start[i + 1]; ++k) {
      const double w = (uniform ? 1.0 : r.cot[k]) * W[k] / wsum;
      t.emplace_back(i, r.nbr[k], w);
      diag -= w;
    }
    t.emplace_back(i, i, diag);
  }
  SparseMatrix L(n, n);
  L.setFromTriplets(t.begin(), t.end());
  return L;
}

// Writes positions without OpenMesh's normal update (the flows use their own normals).
void write_positions(TriMesh& mesh, const Coordinates& x) {
  if (!x.allFinite()) throw std::runtime_error("regularize: a step produced non-finite positions");
  for (const auto v : mesh.vertices()) mesh.set_point(v, Vec3(x(v.idx(), 0), x(v.idx(), 1), x(v.idx(), 2)));
}

// Signed mean curvature H_i = ±|Σ_j w_ij (X_i − X_j)| / (2 A_i) (eqs. 1.18, 1.28), + along N.
Eigen::VectorXd ring_mean_curvature(const Rings& r, const Coordinates& X, const Coordinates& N,
                                    const Eigen::VectorXd& A) {
  const int n = static_cast<int>(X.rows());
  Eigen::VectorXd H(n);
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d s = Eigen::Vector3d::Zero();
    for (int k = r.start[i]; k < r.start[i + 1]; ++k) s += r.raw[k] * (X.row(i) - X.row(r.nbr[k])).transpose();
    const double h = A[i] > 0 ? s.norm() / (2.0 * A[i]) : 0.0;
    H[i] = s.dot(N.row(i).transpose()) >= 0 ? h : -h;
  }
  return H;
}

double variance_sum(const Eigen::VectorXd& a) {
  if (a.size() == 0) return 0;
  return (a.array() - a.mean()).square().sum();
}

// Unnormalised face normals (twice the area times the unit normal), index = face idx().
std::vector<Vec3> face_cross(const TriMesh& mesh) {
  std::vector<Vec3> out(mesh.n_faces());
  for (const auto f : mesh.faces()) {
    auto h = mesh.halfedge_handle(f);
    const Vec3& a = mesh.point(mesh.from_vertex_handle(h));
    const Vec3& b = mesh.point(mesh.to_vertex_handle(h));
    const Vec3& c = mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h)));
    out[f.idx()] = OpenMesh::cross(b - a, c - a);
  }
  return out;
}

double diffusivity(double s, const RegularizationOptions& o) {
  if (o.diffusivity == Diffusivity::Printed) return 1.0 / std::pow(1.0 + std::pow(s, o.alpha), o.alpha);
  const double q = s / o.alpha;
  return 1.0 / (1.0 + q * q);
}

}  // namespace

RegularizationReport regularize(TriMesh& mesh, const RegularizationOptions& o, const RegularizationConstraints& c) {
  require_compact(mesh, "regularize");
  if (o.iterations < 1 || o.steps < 1) throw std::invalid_argument("regularize: iterations and steps must be >= 1");
  if (!(o.alpha > 0) || !(o.sigma_curvature > 0) || !(o.sigma_equalization > 0) || !(o.step_fraction > 0) ||
      !(o.area_step > 0))
    throw std::invalid_argument("regularize: alpha, the sigmas and the step factors must be positive");
  if (!(o.lambda1 >= 0 && o.lambda1 <= 1) || !(o.lambda2 >= 0 && o.lambda2 <= 1))
    throw std::invalid_argument("regularize: lambda1 and lambda2 must lie in [0, 1]");
  if (!(o.tolerance >= 0)) throw std::invalid_argument("regularize: the tolerance must be non-negative");
  if (!(o.curvature_quantile > 0 && o.curvature_quantile <= 1))
    throw std::invalid_argument("regularize: the curvature quantile must lie in (0, 1]");
  const int n = static_cast<int>(mesh.n_vertices());
  if (!c.role.empty() && c.role.size() != mesh.n_vertices())
    throw std::invalid_argument("regularize: one role per vertex is needed");
  const bool any_slide = std::find(c.role.begin(), c.role.end(), FeatureRole::Slide) != c.role.end();
  if (c.desired_area.size() != 0 && c.desired_area.size() != n)
    throw std::invalid_argument("regularize: one desired area per vertex is needed");
  if (any_slide && c.feature_edge.size() != mesh.n_edges())
    throw std::invalid_argument("regularize: sliding vertices need the feature edges");
  const auto t0 = std::chrono::steady_clock::now();

  // 0 moves freely, 1 slides, 2 stays.
  std::vector<std::uint8_t> mode(n, 0);
  for (const auto v : mesh.vertices()) {
    const int i = v.idx();
    if (!c.role.empty()) {
      mode[i] = c.role[i] == FeatureRole::Free ? 0 : (c.role[i] == FeatureRole::Slide ? 1 : 2);
    } else if (o.fix_boundary && mesh.is_boundary(v)) {
      mode[i] = 2;
    }
  }

  RegularizationReport rep;
  Eigen::VectorXd areas = vertex_areas(mesh);
  rep.area_variance.push_back(variance_sum(areas));
  const double var0 = rep.area_variance.front();
  // STEP 1's matrix I − τ L_wH is a strictly diagonally dominant M-matrix: BiCGSTAB with the
  // diagonal preconditioner converges in a few iterations.
  Eigen::BiCGSTAB<SparseMatrix, Eigen::DiagonalPreconditioner<double>> step1;
  step1.setTolerance(1e-8);

  for (int it = 0; it < o.iterations; ++it) {
    const Rings r = build_rings(mesh, o.weights == ArWeights::Uniform);
    const Coordinates X0 = vertex_positions(mesh);
    const Coordinates N = vertex_normals(mesh);
    const Eigen::VectorXd A = areas;
    const double Abar = A.mean();
    std::vector<double> elen(mesh.n_edges());
    double Ebar = 0;
    for (const auto e : mesh.edges()) Ebar += (elen[e.idx()] = mesh.calc_edge_length(e));
    Ebar /= std::max<std::size_t>(1, mesh.n_edges());

    // Per-vertex line direction for sliding vertices (through its two feature neighbours).
    std::vector<Eigen::Vector3d> line(n, Eigen::Vector3d::Zero());
    std::vector<std::array<int, 2>> ends(n, {-1, -1});
    for (int i = 0; i < n; ++i) {
      if (mode[i] != 1) continue;
      int found = 0;
      for (int k = r.start[i]; k < r.start[i + 1] && found < 3; ++k)
        if (c.feature_edge[r.edge[k]]) {
          if (found < 2) ends[i][found] = r.nbr[k];
          ++found;
        }
      if (found != 2) {
        mode[i] = 2;  // not on a simple polyline any more: keep it
        continue;
      }
      const Eigen::Vector3d d = X0.row(ends[i][1]) - X0.row(ends[i][0]);
      if (d.norm() > 0) line[i] = d.normalized();
    }

    SparseMatrix L;
    Eigen::VectorXd g = Eigen::VectorXd::Ones(n);
    if (o.method == RegularizationMethod::LF) {
      // L_w X_i = Σ_j A_j (X_j − X_i) / Σ_j A_j (eq. 2.47): built directly (no cotangents).
      std::vector<Eigen::Triplet<double>> t;
      t.reserve(r.nbr.size() + n);
      for (int i = 0; i < n; ++i) {
        double sum = 0;
        for (int k = r.start[i]; k < r.start[i + 1]; ++k) sum += A[r.nbr[k]];
        if (!(sum > 0)) continue;
        for (int k = r.start[i]; k < r.start[i + 1]; ++k) t.emplace_back(i, r.nbr[k], A[r.nbr[k]] / sum);
        t.emplace_back(i, i, -1.0);
      }
      L.resize(n, n);
      L.setFromTriplets(t.begin(), t.end());
    } else {
      // Mean curvature "normalised to one" (eq. 2.30); boundary rows are not curvatures.
      Eigen::VectorXd H = ring_mean_curvature(r, X0, N, A);
      for (const auto v : mesh.vertices())
        if (mesh.is_boundary(v)) H[v.idx()] = 0;
      double hmax = H.cwiseAbs().maxCoeff();
      if (o.curvature_quantile < 1 && n > 0) {
        std::vector<double> a(H.data(), H.data() + n);
        for (double& x : a) x = std::abs(x);
        const auto k =
            std::min(a.size() - 1, static_cast<std::size_t>(o.curvature_quantile * static_cast<double>(a.size())));
        std::nth_element(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(k), a.end());
        hmax = a[k];
      }
      if (hmax > 0) H = (H / hmax).cwiseMax(-1.0).cwiseMin(1.0);
      // STEP 1: area diffusion with the similarity weights of eq. 2.30.
      std::vector<double> W(r.nbr.size());
      for (int i = 0; i < n; ++i) {
        double sum = 0;
        for (int k = r.start[i]; k < r.start[i + 1]; ++k) {
          const double d = H[i] - H[r.nbr[k]];
          sum += (W[k] = std::exp(-d * d / o.sigma_curvature));
        }
        for (int k = r.start[i]; k < r.start[i + 1]; ++k) W[k] = sum > 0 ? W[k] / sum : 0.0;
      }
      const SparseMatrix LH = operator_239(r, W);
      Eigen::VectorXd A1 = A;
      if (c.desired_area.size() == n && c.desired_area.sum() > 0)
        A1 = c.desired_area * (A.sum() / c.desired_area.sum());
      const Eigen::VectorXd LA = LH * A1;
      const double lamax = LA.cwiseAbs().maxCoeff();
      Eigen::VectorXd Ad = A1;
      if (lamax > 0) {
        // When the areas are nearly even, L_wH A → 0 and the printed τ grows without bound; a
        // hundred times the largest stable explicit step is plenty (guard, not in the thesis).
        const double dmax = (-LH.diagonal()).maxCoeff();
        const double tau1 = std::min(o.area_step * Abar / lamax, dmax > 0 ? 100.0 / dmax : 1e300);
        SparseMatrix M = -tau1 * LH;
        M.diagonal().array() += 1.0;
        step1.compute(M);
        Ad = step1.solveWithGuess(A1, A1);
        if (step1.info() != Eigen::Success || !Ad.allFinite()) {
          LinearSolver lu(SolverOptions{SolverKind::SparseLU});
          lu.compute(M, false);
          Ad = lu.solve(A1);
        }
      }
      // STEP 2 weights (eqs. 2.43, 2.44).
      std::vector<double> Ei(n, 0.0);
      for (int i = 0; i < n; ++i) {
        for (int k = r.start[i]; k < r.start[i + 1]; ++k) Ei[i] += elen[r.edge[k]];
        if (r.degree(i)) Ei[i] /= r.degree(i);
      }
      for (int i = 0; i < n; ++i) {
        double sum = 0;
        const double dAi = A[i] - Ad[i];
        for (int k = r.start[i]; k < r.start[i + 1]; ++k) {
          const int j = r.nbr[k];
          const double f = o.lambda1 * ((A[j] - Ad[j]) - dAi) / Abar + o.lambda2 * (elen[r.edge[k]] - Ei[i]) / Ebar;
          sum += (W[k] = 1.0 / (1.0 + std::exp(-f / o.sigma_equalization)));
        }
        for (int k = r.start[i]; k < r.start[i + 1]; ++k) W[k] = sum > 0 ? W[k] / sum : 0.0;
      }
      L = operator_239(r, W);
      for (int i = 0; i < n; ++i) g[i] = diffusivity(std::abs(H[i]), o);
    }

    // The explicit steps; τ from eq. 2.48 at the first step, so the largest move is
    // step_fraction · Ē.
    auto displacement = [&](const Coordinates& X) {
      Coordinates D = L * X;
      for (int i = 0; i < n; ++i) {
        Eigen::Vector3d d = D.row(i).transpose() * g[i];
        if (mode[i] == 0) {
          const Eigen::Vector3d nn = N.row(i).transpose();
          d -= nn * nn.dot(d);
        } else if (mode[i] == 1) {
          d = line[i] * line[i].dot(d);
        } else {
          d.setZero();
        }
        D.row(i) = d.transpose();
      }
      return D;
    };
    Coordinates X = X0;
    double tau = 0;
    std::vector<Vec3> before = face_cross(mesh);
    for (int step = 0; step < o.steps; ++step) {
      const Coordinates D = displacement(X);
      if (step == 0) {
        const double dmax = D.rowwise().norm().maxCoeff();
        if (!(dmax > 0)) break;
        tau = o.step_fraction * Ebar / dmax;
        // On a nearly regular mesh L X is tiny and eq. 2.48 gives a large τ; the n_MAX steps with
        // the weights of the iteration's start then overshoot the balance those weights stand
        // for, and the areas oscillate from one iteration to the next. Capping the iteration's
        // total time n_MAX·τ at 1/(2 max|L_ii|) — half way to the weighted centroid — prevents
        // it (guard, not printed).
        const double lmax = (-L.diagonal()).maxCoeff();
        if (o.limit_step && lmax > 0) tau = std::min(tau, 0.5 / (lmax * o.steps));
      }
      Coordinates Xn = X + tau * D;
      // A sliding vertex never passes its feature neighbours: keep it inside the segment.
      for (int i = 0; i < n; ++i) {
        if (mode[i] != 1) continue;
        const Eigen::Vector3d a = X.row(ends[i][0]).transpose(), b = X.row(ends[i][1]).transpose();
        const Eigen::Vector3d ab = b - a;
        const double l2 = ab.squaredNorm();
        if (!(l2 > 0)) continue;
        const double u = std::clamp((Xn.row(i).transpose() - a).dot(ab) / l2, 0.1, 0.9);
        const Eigen::Vector3d on = X.row(i).transpose() + line[i] * line[i].dot(a + u * ab - X.row(i).transpose());
        Xn.row(i) = on.transpose();
      }
      write_positions(mesh, Xn);
      const bool last = step + 1 == o.steps;
      if (c.project && (last || (step + 1) % std::max(1, c.project_every) == 0)) c.project(mesh);
      // No flipped or collapsed face: put back the vertices of offending faces until none is left.
      std::vector<char> reverted(n, 0);
      std::vector<Vec3> after;
      for (bool again = true; again;) {
        again = false;
        after = face_cross(mesh);
        for (const auto f : mesh.faces()) {
          const Vec3& b0 = before[f.idx()];
          const Vec3& a0 = after[f.idx()];
          // Nor turned against its vertices' normals at the iteration's start: small turns
          // would otherwise add up over the steps.
          Eigen::Vector3d nv = Eigen::Vector3d::Zero();
          for (const auto v : mesh.fv_range(f)) nv += N.row(v.idx()).transpose();
          const bool facing =
              a0[0] * nv[0] + a0[1] * nv[1] + a0[2] * nv[2] > 0 || b0[0] * nv[0] + b0[1] * nv[1] + b0[2] * nv[2] <= 0;
          if (OpenMesh::dot(a0, b0) > 0 && a0.sqrnorm() > 1e-24 * b0.sqrnorm() && facing) continue;
          for (const auto v : mesh.fv_range(f)) {
            if (reverted[v.idx()]) continue;
            reverted[v.idx()] = 1;
            mesh.set_point(v, to_vec3(X.row(v.idx()).transpose()));
            again = true;
            ++rep.reverted_vertices;
          }
        }
      }
      X = vertex_positions(mesh);
      before = std::move(after);
    }
    rep.iterations = it + 1;
    areas = vertex_areas(mesh);
    rep.area_variance.push_back(variance_sum(areas));
    if (o.progress) o.progress(it + 1, o.iterations);
    if (o.cancel && it + 1 < o.iterations && o.cancel()) {
      rep.cancelled = true;
      break;
    }
    if (o.tolerance > 0 && var0 > 0) {
      const double change = std::abs(rep.area_variance[it + 1] - rep.area_variance[it]) / var0;
      if (change < o.tolerance) {
        rep.converged = true;
        break;
      }
    }
  }
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

}  // namespace fires::geometry
