#include "fires/vision/triangulation.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>

namespace fires::vision {

TriangulationMethod parse_triangulation_method(std::string_view name) {
  if (name == "depth-ls") return TriangulationMethod::DepthLeastSquares;
  if (name == "linear") return TriangulationMethod::Linear;
  if (name == "midpoint") return TriangulationMethod::Midpoint;
  throw std::invalid_argument("unknown triangulation method '" + std::string(name) +
                              "' (expected depth-ls, linear or midpoint)");
}

const char* triangulation_method_name(TriangulationMethod m) {
  switch (m) {
    case TriangulationMethod::DepthLeastSquares: return "depth-ls";
    case TriangulationMethod::Linear: return "linear";
    case TriangulationMethod::Midpoint: return "midpoint";
  }
  return "?";
}

namespace {

// eqs. 4.3–4.5: [m_r  −R m_l] [z_r z_l]ᵀ = T (since −R C_r = T), normal equations.
std::optional<Eigen::Vector3d> depth_least_squares(const Eigen::Vector3d& ml, const Eigen::Vector3d& mr,
                                                   const Eigen::Matrix3d& R, const Eigen::Vector3d& T) {
  Eigen::Matrix<double, 3, 2> A;
  A.col(0) = mr;
  A.col(1) = -R * ml;
  const Eigen::Matrix2d AtA = A.transpose() * A;
  const double det = AtA.determinant();
  if (!(std::abs(det) > 1e-14 * AtA.squaredNorm())) return std::nullopt;
  const Eigen::Vector2d z = AtA.inverse() * (A.transpose() * T);  // eq. 4.5
  return Eigen::Vector3d(z(1) * ml);                              // eq. 4.2: M̃_l = z_l m_l
}

// eq. 4.6 with P_l = [I | 0], P_r = [R | T] (normalised coordinates), solved by SVD.
std::optional<Eigen::Vector3d> linear(const Eigen::Vector3d& ml, const Eigen::Vector3d& mr, const Eigen::Matrix3d& R,
                                      const Eigen::Vector3d& T) {
  Eigen::Matrix<double, 3, 4> Pl = Eigen::Matrix<double, 3, 4>::Zero();
  Pl.leftCols<3>().setIdentity();
  Eigen::Matrix<double, 3, 4> Pr;
  Pr.leftCols<3>() = R;
  Pr.col(3) = T;
  Eigen::Matrix4d A;
  A.row(0) = ml.x() * Pl.row(2) - Pl.row(0);
  A.row(1) = ml.y() * Pl.row(2) - Pl.row(1);
  A.row(2) = mr.x() * Pr.row(2) - Pr.row(0);
  A.row(3) = mr.y() * Pr.row(2) - Pr.row(1);
  const Eigen::JacobiSVD<Eigen::Matrix4d> svd(A, Eigen::ComputeFullV);
  const Eigen::Vector4d X = svd.matrixV().col(3);
  if (!(std::abs(X(3)) > 1e-12 * X.head<3>().norm())) return std::nullopt;
  return Eigen::Vector3d(X.head<3>() / X(3));
}

// eqs. 4.7–4.10.
std::optional<Eigen::Vector3d> midpoint(const Eigen::Vector3d& ml, const Eigen::Vector3d& mr, const Eigen::Matrix3d& R,
                                        const Eigen::Vector3d& T) {
  const Eigen::Vector3d Cl = Eigen::Vector3d::Zero();
  const Eigen::Vector3d Cr = -R.transpose() * T;
  const Eigen::Vector3d l = ml.normalized();
  const Eigen::Vector3d r = (R.transpose() * mr).normalized();
  const Eigen::Vector3d d = l.cross(r);
  if (!(d.norm() > 1e-12)) return std::nullopt;
  const Eigen::Vector3d nl = l.cross(d);                                // eq. 4.7
  const Eigen::Vector3d nr = r.cross(d);                                // eq. 4.8
  const Eigen::Vector3d p1 = Cr + ((Cl - Cr).dot(nl) / r.dot(nl)) * r;  // eq. 4.9
  const Eigen::Vector3d p2 = Cl + ((Cr - Cl).dot(nr) / l.dot(nr)) * l;  // eq. 4.10
  return Eigen::Vector3d(0.5 * (p1 + p2));
}

std::optional<Eigen::Vector3d> from_pixels(const StereoRig& g, TriangulationMethod method, const Eigen::Vector2d& pl,
                                           const Eigen::Vector2d& pr) {
  const auto ml = g.left.undistort(pl);
  const auto mr = g.right.undistort(pr);
  if (!ml || !mr) return std::nullopt;
  return triangulate_normalised(method, *ml, *mr, g.R, g.T);
}

}  // namespace

std::optional<Eigen::Vector3d> triangulate_normalised(TriangulationMethod method, const Eigen::Vector2d& ml,
                                                      const Eigen::Vector2d& mr, const Eigen::Matrix3d& R,
                                                      const Eigen::Vector3d& T) {
  const Eigen::Vector3d hl(ml.x(), ml.y(), 1.0), hr(mr.x(), mr.y(), 1.0);
  std::optional<Eigen::Vector3d> p;
  switch (method) {
    case TriangulationMethod::DepthLeastSquares: p = depth_least_squares(hl, hr, R, T); break;
    case TriangulationMethod::Linear: p = linear(hl, hr, R, T); break;
    case TriangulationMethod::Midpoint: p = midpoint(hl, hr, R, T); break;
  }
  if (p && !p->allFinite()) return std::nullopt;
  return p;
}

std::optional<TriangulatedPoint> triangulate(const StereoRig& g, TriangulationMethod method, const PixelPair& obs) {
  const auto p = from_pixels(g, method, obs.left, obs.right);
  if (!p) return std::nullopt;
  TriangulatedPoint out;
  out.position = *p;
  out.depth_left = p->z();
  out.depth_right = g.to_right(*p).z();

  const auto rl = g.project_left(*p);
  const auto rr = g.project_right(*p);
  if (rl && rr)
    out.reprojection_error_px = std::sqrt(0.5 * ((*rl - obs.left).squaredNorm() + (*rr - obs.right).squaredNorm()));
  else
    out.reprojection_error_px = std::numeric_limits<double>::infinity();

  // First-order propagation of the centroid covariances through the whole pixel → point map.
  constexpr double h = 1e-3;  // px; the map is smooth, central differences are accurate to O(h²)
  Eigen::Matrix<double, 3, 4> J;
  for (int k = 0; k < 4; ++k) {
    Eigen::Vector2d lp = obs.left, rp = obs.right, lm = obs.left, rm = obs.right;
    if (k < 2) {
      lp(k) += h;
      lm(k) -= h;
    } else {
      rp(k - 2) += h;
      rm(k - 2) -= h;
    }
    const auto a = from_pixels(g, method, lp, rp);
    const auto b = from_pixels(g, method, lm, rm);
    if (!a || !b) return std::nullopt;
    J.col(k) = (*a - *b) / (2 * h);
  }
  Eigen::Matrix4d S = Eigen::Matrix4d::Zero();
  S.topLeftCorner<2, 2>() = obs.left_cov;
  S.bottomRightCorner<2, 2>() = obs.right_cov;
  out.covariance = J * S * J.transpose();
  return out;
}

}  // namespace fires::vision
