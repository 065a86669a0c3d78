// The alignment procedure (§5.3): PCA candidates (proper rotations only) then ICP.
#include "fires/geometry/iss/align.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "network_edit.hpp"

namespace fires::geometry::iss {

namespace {

using detail::mm;

struct Frame {
  Eigen::Vector3d centroid;
  Eigen::Matrix3d axes;  // columns, descending eigenvalue, right-handed
  Eigen::Vector3d eigenvalues;
};

Frame pca(const Points& pts) {
  Frame f;
  f.centroid = Eigen::Vector3d::Zero();
  for (const auto& p : pts) f.centroid += p;
  f.centroid /= static_cast<double>(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) cov += (p - f.centroid) * (p - f.centroid).transpose();
  cov /= static_cast<double>(pts.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d v = es.eigenvectors().col(2 - k);
    // Deterministic sign: the largest component positive.
    Eigen::Index i = 0;
    v.cwiseAbs().maxCoeff(&i);
    if (v(i) < 0) v = -v;
    f.axes.col(k) = v;
    f.eigenvalues(k) = es.eigenvalues()(2 - k);
  }
  f.axes.col(2) = f.axes.col(0).cross(f.axes.col(1));
  return f;
}

// Closest points of the reference curve's polylines, through a grid (cells of 1/40 of the curve's
// extent): most ICP queries are near the curve; a far one widens the search.
struct Reference {
  std::vector<Points> polylines;
  std::unique_ptr<detail::SegmentGrid> grid;
  double cell = 0.0;
  void index() {
    Eigen::Vector3d lo = polylines.front().front(), hi = lo;
    std::vector<const Points*> ptrs;
    for (const auto& pl : polylines) {
      ptrs.push_back(&pl);
      for (const auto& q : pl) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
    }
    cell = std::max(0.002, (hi - lo).maxCoeff() / 40.0);
    grid = std::make_unique<detail::SegmentGrid>(ptrs, cell);
  }
  double closest(const Eigen::Vector3d& p, Eigen::Vector3d* q, Eigen::Vector3d* tangent = nullptr) const {
    auto hit = grid->nearest(p, 2 * cell);  // 125 cells
    if (!std::isfinite(hit.distance)) hit = grid->nearest(p, std::numeric_limits<double>::infinity());
    *q = hit.point;
    if (tangent) {
      const Points& pl = polylines[hit.polyline];
      *tangent = (pl[hit.segment + 1] - pl[hit.segment]).normalized();
    }
    return hit.distance;
  }
};

// One ICP run from M (reference -> objective): closest points on the reference, then a
// Gauss-Newton step on the residuals across the reference curve (point-to-line, which does not
// stall when the curves slide along each other), accepted only when the score falls (halving
// the step up to 6 times). Returns the final mean squared distance on `obj`.
double icp(const Reference& ref, const Points& obj, Eigen::Isometry3d& M, int max_iterations, double rel_tol,
           int* iterations) {
  auto msd = [&](const Eigen::Isometry3d& T) {
    const Eigen::Isometry3d inv = T.inverse();
    double sum = 0.0;
    Eigen::Vector3d q;
    for (const auto& o : obj) {
      const double d = ref.closest(inv * o, &q);
      sum += d * d;
    }
    return sum / static_cast<double>(obj.size());
  };
  double current = msd(M);
  int it = 0;
  for (; it < max_iterations; ++it) {
    const Eigen::Isometry3d inv = M.inverse();
    Eigen::Matrix<double, 6, 6> JtJ = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> Jtr = Eigen::Matrix<double, 6, 1>::Zero();
    for (const auto& o : obj) {
      const Eigen::Vector3d p = inv * o;
      Eigen::Vector3d q = Eigen::Vector3d::Zero(), t = Eigen::Vector3d::UnitX();
      ref.closest(p, &q, &t);
      const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - t * t.transpose();
      Eigen::Matrix<double, 3, 6> J;
      Eigen::Matrix3d skew;
      skew << 0, -p.z(), p.y(), p.z(), 0, -p.x(), -p.y(), p.x(), 0;
      J.leftCols<3>() = -P * skew;  // d(ω × p)/dω = −[p]×
      J.rightCols<3>() = P;
      const Eigen::Vector3d r = P * (p - q);
      JtJ += J.transpose() * J;
      Jtr += J.transpose() * r;
    }
    JtJ += 1e-12 * JtJ.trace() * Eigen::Matrix<double, 6, 6>::Identity();
    const Eigen::Matrix<double, 6, 1> x = -JtJ.ldlt().solve(Jtr);
    if (!x.allFinite()) break;
    bool accepted = false;
    double step = 1.0, next = current;
    Eigen::Isometry3d candidate = M;
    for (int h = 0; h < 7 && !accepted; ++h, step *= 0.5) {
      const Eigen::Vector3d w = step * x.head<3>();
      Eigen::Isometry3d delta = Eigen::Isometry3d::Identity();
      if (w.norm() > 0) delta.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
      delta.translation() = step * x.tail<3>();
      candidate = (delta * inv).inverse();
      next = msd(candidate);
      accepted = next < current;
    }
    if (!accepted) break;
    const double gain = current - next;
    M = candidate;
    current = next;
    if (gain <= rel_tol * current) {
      ++it;
      break;
    }
  }
  if (iterations) *iterations = it;
  return current;
}

// Mean squared distance of `obj` from M·ref, and the closest points (in the reference frame).
double score(const Reference& ref, const Points& obj, const Eigen::Isometry3d& M, Points* closest) {
  const Eigen::Isometry3d inv = M.inverse();
  double sum = 0.0;
  if (closest) closest->resize(obj.size());
  for (std::size_t i = 0; i < obj.size(); ++i) {
    Eigen::Vector3d q = Eigen::Vector3d::Zero();
    const double d = ref.closest(inv * obj[i], &q);
    sum += d * d;
    if (closest) (*closest)[i] = q;
  }
  return sum / static_cast<double>(obj.size());
}

}  // namespace

Eigen::Isometry3d kabsch(const Points& a, const Points& b) {
  Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) ca += a[i], cb += b[i];
  ca /= static_cast<double>(a.size());
  cb /= static_cast<double>(b.size());
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) H += (a[i] - ca) * (b[i] - cb).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) D(2, 2) = -1;
  const Eigen::Matrix3d R = svd.matrixV() * D * svd.matrixU().transpose();
  Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
  M.linear() = R;
  M.translation() = cb - R * ca;
  return M;
}

AlignResult align_network(const PolylineMesh& mesh, CurveId reference, const Points& objective,
                          const IssTolerances& tol, const AlignOptions& opt) {
  const auto edges = mesh.curve_edges(reference);
  if (edges.empty())
    throw IssRejection(rules::kNothingSelected, "there is no " + detail::curve_name(reference) + " to align on.");
  detail::check_points(objective, "the objective curve");
  const Points obj = resample(drop_close_points(objective, 1e-9), tol.spacing);
  if (obj.size() < 3 || polyline_length(obj) < 4 * tol.intersect)
    throw IssRejection(rules::kAlign, "the objective curve is " + mm(polyline_length(obj)) + " long; draw at least " +
                                          mm(4 * tol.intersect) + " of the reference curve.");
  Reference ref;
  Points ref_points;
  for (auto e : edges) {
    const auto& p = mesh.edge_polyline(e).points;
    ref.polylines.push_back(p);
    ref_points.insert(ref_points.end(), p.begin() + (ref_points.empty() ? 0 : 1), p.end());
  }
  ref.index();
  // Objective points for ICP iterations (evenly strided).
  Points icp_obj;
  const std::size_t stride = std::max<std::size_t>(1, (obj.size() + opt.max_icp_points - 1) / opt.max_icp_points);
  for (std::size_t i = 0; i < obj.size(); i += stride) icp_obj.push_back(obj[i]);

  const Frame fr = pca(ref_points), fo = pca(obj);
  AlignResult r;
  // The 8 sign choices; det(F_obj S F_ref^T) = det S: the four with an odd number of flips are
  // reflections.
  const int proper_signs[4][3] = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  int reflections = 0;
  for (int s0 : {1, -1})
    for (int s1 : {1, -1})
      for (int s2 : {1, -1})
        if (s0 * s1 * s2 < 0) ++reflections;
  r.reflections_rejected = reflections;
  std::vector<Eigen::Isometry3d> starts;
  double best_pca = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d s(proper_signs[k][0], proper_signs[k][1], proper_signs[k][2]);
    Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
    M.linear() = fo.axes * s.asDiagonal() * fr.axes.transpose();
    M.translation() = fo.centroid - M.linear() * fr.centroid;
    const double msd = score(ref, obj, M, nullptr);
    r.pca_candidate_rms[static_cast<std::size_t>(k)] = std::sqrt(msd);
    if (msd < best_pca) best_pca = msd, r.pca_sign_case = k, r.pca_motion = M;
    starts.push_back(M);
  }
  r.pca_rms = std::sqrt(best_pca);
  // Degenerate PCA: rotated starts about the distinct axis.
  auto close = [](double a, double b) { return b > 0.8 * a; };
  const bool deg12 = close(fr.eigenvalues(0), fr.eigenvalues(1)) || close(fo.eigenvalues(0), fo.eigenvalues(1));
  const bool deg23 = close(fr.eigenvalues(1), fr.eigenvalues(2)) || close(fo.eigenvalues(1), fo.eigenvalues(2));
  r.degenerate = deg12 || deg23;
  Points coarse;
  const std::size_t cstride = std::max<std::size_t>(1, (icp_obj.size() + 59) / 60);
  for (std::size_t i = 0; i < icp_obj.size(); i += cstride) coarse.push_back(icp_obj[i]);
  if (r.degenerate) {
    // Rotations about the distinct axis in 30° steps; the four that fit best join the starts.
    const int axis = deg12 ? 2 : 0;
    std::vector<std::pair<double, Eigen::Isometry3d>> rotated;
    for (int k = 0; k < 4; ++k)
      for (int step = 1; step < 12; ++step) {
        Eigen::Isometry3d M = starts[static_cast<std::size_t>(k)];
        const Eigen::Vector3d ax = fo.axes.col(axis);
        const Eigen::Matrix3d Rz = Eigen::AngleAxisd(step * M_PI / 6.0, ax).toRotationMatrix();
        M.linear() = Rz * M.linear();
        M.translation() = fo.centroid - M.linear() * fr.centroid;
        rotated.push_back({score(ref, coarse, M, nullptr), M});
      }
    std::sort(rotated.begin(), rotated.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (std::size_t k = 0; k < 4 && k < rotated.size(); ++k) starts.push_back(rotated[k].second);
  }
  // ICP from every start (a few iterations on a coarse sample of C_obj: enough to tell the
  // basins apart), then the best one to convergence on the full sample.
  double best = std::numeric_limits<double>::infinity();
  Eigen::Isometry3d best_motion = r.pca_motion;
  for (std::size_t k = 0; k < starts.size(); ++k) {
    Eigen::Isometry3d M = starts[k];
    int its = 0;
    const double s = icp(ref, coarse, M, opt.max_icp_iterations, 1e-4, &its);
    if (s < best) {
      best = s;
      best_motion = M;
      r.icp_start = static_cast<int>(k);
      r.icp_iterations = its;
    }
  }
  int more = 0;
  icp(ref, icp_obj, best_motion, 30 * opt.max_icp_iterations, opt.icp_relative_tolerance, &more);
  r.icp_iterations += more;
  r.motion = best_motion;
  best = score(ref, obj, best_motion, nullptr);
  // ICP never ends worse than PCA (each start only improves on the sampled points; guard the
  // full-sample score too).
  if (best > best_pca) {
    best = best_pca;
    r.motion = r.pca_motion;
    r.icp_start = r.pca_sign_case;
    r.icp_iterations = 0;
  }
  r.rms = std::sqrt(best);
  if (r.rms > tol.align_max_rms)
    throw IssRejection(rules::kAlign, "the objective curve does not match " + detail::curve_name(reference) +
                                          ": after alignment it is " + mm(r.rms) + " RMS from it (at most " +
                                          mm(tol.align_max_rms) + "); redraw the same curve.");
  r.mesh = mesh;
  r.mesh.transform(r.motion);
  detail::check_result(r.mesh, "alignment");
  return r;
}

}  // namespace fires::geometry::iss
