// fires/geometry/simplify/quadric.hpp — Garland–Heckbert error quadrics (thesis §2.4.2).
//
// A quadric Q stores the symmetric 4×4 matrix of a sum of squared point–plane distances,
// Q(x) = Σ w_k (n_k·x + d_k)², as its 10 distinct coefficients. The decimation accumulates one
// quadric per vertex from the planes of its original faces and evaluates p_Q = x̄ᵀ(Q_i+Q_j)x̄ at
// the optimal collapse position x̄ (the quadric term of eq. 2.100).
#pragma once

#include "fires/geometry/mesh.hpp"

namespace fires::geometry {

class Quadric {
 public:
  Quadric() = default;

  /// The quadric of the plane {x : n·x + d = 0} scaled by `weight`. `n` must be a unit vector
  /// for Q(x) to be a squared distance (times weight).
  static Quadric plane(const Vec3& n, double d, double weight = 1.0);
  /// The quadric of the plane through `point` with unit normal `n`, scaled by `weight`.
  static Quadric plane_through(const Vec3& point, const Vec3& n, double weight = 1.0);

  Quadric& operator+=(const Quadric& o);
  Quadric& operator*=(double s);
  friend Quadric operator+(Quadric a, const Quadric& b) { return a += b; }

  /// Q(x) = xᵀ A x + 2 bᵀ x + c; clamped at 0 (it is a sum of squares, rounding can go below).
  double evaluate(const Vec3& x) const;

  /// Minimiser of Q. Solves A x = −b exactly when A is well conditioned; directions in which A
  /// is (nearly) singular — a plane, a crease — are resolved toward `fallback` (the midpoint of
  /// the edge, say) with a truncated pseudo-inverse about it, so the result stays near the
  /// edge instead of running off along a flat direction. `relative_eps` is the eigenvalue
  /// cut-off relative to the largest eigenvalue. Returns `fallback` when A is zero.
  Vec3 minimizer(const Vec3& fallback, double relative_eps = 1e-6) const;

  /// Coefficient access (row-major upper triangle of [A b; bᵀ c]).
  double a00() const { return m_[0]; }
  double a01() const { return m_[1]; }
  double a02() const { return m_[2]; }
  double b0() const { return m_[3]; }
  double a11() const { return m_[4]; }
  double a12() const { return m_[5]; }
  double b1() const { return m_[6]; }
  double a22() const { return m_[7]; }
  double b2() const { return m_[8]; }
  double c() const { return m_[9]; }

 private:
  double m_[10] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
};

}  // namespace fires::geometry
