#include "fires/vision/epipolar_match.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include "fires/vision/triangulation.hpp"

namespace fires::vision {

void MatcherParams::validate() const {
  auto pos = [](double v, const char* n) {
    if (!(v > 0) || !std::isfinite(v))
      throw std::invalid_argument(std::string("stereo matcher: ") + n + " must be > 0");
  };
  pos(max_epipolar_px, "max_epipolar_px");
  pos(chi2_gate, "chi2_gate");
  pos(min_depth, "min_depth");
  pos(max_depth, "max_depth");
  if (!(sigma_floor_px >= 0)) throw std::invalid_argument("stereo matcher: sigma_floor_px must be >= 0");
  if (!(order_mismatch_cost >= 0)) throw std::invalid_argument("stereo matcher: order_mismatch_cost must be >= 0");
  if (!(max_depth > min_depth)) throw std::invalid_argument("stereo matcher: max_depth must exceed min_depth");
}

std::vector<int> rank_along(const std::vector<Eigen::Vector2d>& pts, const Eigen::Vector2d& dir) {
  std::vector<int> idx(pts.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::stable_sort(idx.begin(), idx.end(), [&](int a, int b) {
    return pts[static_cast<std::size_t>(a)].dot(dir) < pts[static_cast<std::size_t>(b)].dot(dir);
  });
  std::vector<int> rank(pts.size());
  for (std::size_t r = 0; r < idx.size(); ++r) rank[static_cast<std::size_t>(idx[r])] = static_cast<int>(r);
  return rank;
}

std::optional<Eigen::Vector2d> image_direction(const CameraModel& cam, const Eigen::Matrix3d& R,
                                               const Eigen::Vector3d& T, const OrderPrior& prior) {
  const Eigen::Vector3d a = R * prior.point + T;
  const Eigen::Vector3d b = R * (prior.point + 0.05 * prior.direction.normalized()) + T;
  const auto pa = cam.project(a), pb = cam.project(b);
  if (!pa || !pb) return std::nullopt;
  const Eigen::Vector2d d = *pb - *pa;
  if (!(d.norm() > 1e-6)) return std::nullopt;
  return Eigen::Vector2d(d.normalized());
}

namespace {
struct Normalised {
  bool ok = false;
  Eigen::Vector3d m;  // homogeneous undistorted normalised coordinates
  Eigen::Matrix2d cov;
};

Normalised normalise(const CameraModel& cam, const BlobObs& b, double floor_px) {
  Normalised n;
  const auto m = cam.undistort(b.px);
  if (!m) return n;
  const Eigen::Matrix2d J = cam.undistort_jacobian(*m);
  const Eigen::Matrix2d S = b.cov + Eigen::Matrix2d::Identity() * floor_px * floor_px;
  n.ok = true;
  n.m = Eigen::Vector3d(m->x(), m->y(), 1.0);
  n.cov = J * S * J.transpose();
  return n;
}
}  // namespace

std::vector<Match> match(const StereoRig& g, const std::vector<BlobObs>& left, const std::vector<BlobObs>& right,
                         const MatcherParams& p, const std::optional<OrderPrior>& prior) {
  std::vector<Normalised> nl, nr;
  for (const auto& b : left) nl.push_back(normalise(g.left, b, p.sigma_floor_px));
  for (const auto& b : right) nr.push_back(normalise(g.right, b, p.sigma_floor_px));

  std::vector<int> rank_l(left.size(), -1), rank_r(right.size(), -1);
  if (prior) {
    const auto dl = image_direction(g.left, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), *prior);
    const auto dr = image_direction(g.right, g.R, g.T, *prior);
    if (dl && dr) {
      std::vector<Eigen::Vector2d> pl, pr;
      for (const auto& b : left) pl.push_back(b.px);
      for (const auto& b : right) pr.push_back(b.px);
      rank_l = rank_along(pl, *dl);
      rank_r = rank_along(pr, *dr);
    }
  }

  const Eigen::Matrix3d E = g.essential();
  const double fl = 0.5 * (g.left.fx + g.left.fy), fr = 0.5 * (g.right.fx + g.right.fy);
  std::vector<Match> out;
  for (std::size_t i = 0; i < left.size(); ++i) {
    if (!nl[i].ok) continue;
    for (std::size_t j = 0; j < right.size(); ++j) {
      if (!nr[j].ok) continue;
      const Eigen::Vector3d line_r = E * nl[i].m;              // epipolar line of m_l in the right image
      const Eigen::Vector3d line_l = E.transpose() * nr[j].m;  // and of m_r in the left image
      const double r = nr[j].m.dot(line_r);
      const Eigen::Vector2d ar = line_r.head<2>(), al = line_l.head<2>();
      if (!(ar.norm() > 0) || !(al.norm() > 0)) continue;
      const double dist_px = 0.5 * (std::abs(r) / ar.norm() * fr + std::abs(r) / al.norm() * fl);
      const double var = ar.dot(nr[j].cov * ar) + al.dot(nl[i].cov * al);
      const double chi2 = var > 0 ? r * r / var : std::numeric_limits<double>::infinity();
      if (dist_px > p.max_epipolar_px || chi2 > p.chi2_gate) continue;
      const auto X =
          triangulate_normalised(TriangulationMethod::Midpoint, nl[i].m.head<2>(), nr[j].m.head<2>(), g.R, g.T);
      if (!X) continue;
      const double zl = X->z(), zr = g.to_right(*X).z();
      if (zl < p.min_depth || zl > p.max_depth || zr < p.min_depth || zr > p.max_depth) continue;
      Match m;
      m.left = static_cast<int>(i);
      m.right = static_cast<int>(j);
      m.epipolar_px = dist_px;
      m.chi2 = chi2;
      m.order_left = rank_l[i];
      m.order_right = rank_r[j];
      // Ranks are comparable only when both cameras see the same number of blobs (an occlusion in
      // one camera shifts every rank after it).
      const bool comparable = m.order_left >= 0 && left.size() == right.size();
      m.cost = chi2 + ((comparable && m.order_left != m.order_right) ? p.order_mismatch_cost : 0.0);
      m.score = std::exp(-0.5 * m.cost);
      m.depth = zl;
      out.push_back(m);
    }
  }
  std::sort(out.begin(), out.end(), [](const Match& a, const Match& b) { return a.cost < b.cost; });
  return out;
}

}  // namespace fires::vision
