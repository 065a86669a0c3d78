// Natural cubic spline through (t_i, y_i), y in R^N: C², zero second derivative at both ends.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <stdexcept>
#include <vector>

namespace fires::motion::detail {

template <std::size_t N>
class NaturalSpline {
 public:
  using Value = std::array<double, N>;

  /// Precondition: t strictly increasing, t.size() == y.size() ≥ 2.
  NaturalSpline(std::vector<double> t, std::vector<Value> y) : t_(std::move(t)), y_(std::move(y)) {
    const std::size_t n = t_.size();
    if (n < 2 || y_.size() != n) throw std::invalid_argument("spline: needs ≥ 2 knots with one value each");
    m_.assign(n, Value{});
    if (n == 2) return;
    // Tridiagonal system for the second derivatives M_1..M_{n-2} (M_0 = M_{n-1} = 0).
    std::vector<double> a(n, 0), b(n, 0), c(n, 0);
    std::vector<Value> r(n, Value{});
    for (std::size_t i = 1; i + 1 < n; ++i) {
      const double h0 = t_[i] - t_[i - 1], h1 = t_[i + 1] - t_[i];
      a[i] = h0 / 6;
      b[i] = (h0 + h1) / 3;
      c[i] = h1 / 6;
      for (std::size_t k = 0; k < N; ++k) r[i][k] = (y_[i + 1][k] - y_[i][k]) / h1 - (y_[i][k] - y_[i - 1][k]) / h0;
    }
    // Thomas algorithm over rows 1..n-2.
    for (std::size_t i = 2; i + 1 < n; ++i) {
      const double w = a[i] / b[i - 1];
      b[i] -= w * c[i - 1];
      for (std::size_t k = 0; k < N; ++k) r[i][k] -= w * r[i - 1][k];
    }
    for (std::size_t i = n - 2; i >= 1; --i) {
      for (std::size_t k = 0; k < N; ++k) {
        const double next = (i + 2 < n) ? m_[i + 1][k] : 0.0;
        m_[i][k] = (r[i][k] - c[i] * next) / b[i];
      }
      if (i == 1) break;
    }
  }

  /// Value, first and second derivative at u (clamped to [t_0, t_{n-1}]).
  void eval(double u, Value& f, Value& d1, Value& d2) const {
    u = std::clamp(u, t_.front(), t_.back());
    auto it = std::upper_bound(t_.begin(), t_.end(), u);
    std::size_t i = static_cast<std::size_t>(std::distance(t_.begin(), it));
    i = std::clamp<std::size_t>(i, 1, t_.size() - 1) - 1;
    const double h = t_[i + 1] - t_[i];
    const double A = (t_[i + 1] - u) / h, B = (u - t_[i]) / h;
    for (std::size_t k = 0; k < N; ++k) {
      const double m0 = m_[i][k], m1 = m_[i + 1][k], y0 = y_[i][k], y1 = y_[i + 1][k];
      f[k] = A * y0 + B * y1 + ((A * A * A - A) * m0 + (B * B * B - B) * m1) * h * h / 6;
      d1[k] = (y1 - y0) / h + (-(3 * A * A - 1) * m0 + (3 * B * B - 1) * m1) * h / 6;
      d2[k] = A * m0 + B * m1;
    }
  }

 private:
  std::vector<double> t_;
  std::vector<Value> y_;
  std::vector<Value> m_;
};

}  // namespace fires::motion::detail
