#include "fires/render/color_map.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fires::render {

ColorMap::ColorMap(std::string name, std::vector<Color> stops) : name_(std::move(name)), stops_(std::move(stops)) {
  if (stops_.size() < 2) throw std::invalid_argument("a colour map needs at least two stops");
}

const ColorMap& ColorMap::rainbow() {
  static const ColorMap map("blue-red",
                            {{0, 0, 1}, {0, 1, 1}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}});  // blue cyan green yellow red
  return map;
}

Color ColorMap::at(double t) const {
  if (!(t > 0)) t = 0;  // also NaN
  if (t > 1) t = 1;
  const double x = t * static_cast<double>(stops_.size() - 1);
  const std::size_t i = std::min(static_cast<std::size_t>(x), stops_.size() - 2);
  const double f = x - static_cast<double>(i);
  const Color& a = stops_[i];
  const Color& b = stops_[i + 1];
  auto mix = [f](float u, float v) { return static_cast<float>(u + (v - u) * f); };
  return {mix(a.r, b.r), mix(a.g, b.g), mix(a.b, b.b), 1};
}

std::array<int, 3> ColorMap::at_8bit(double t) const {
  const Color c = at(t);
  auto q = [](float v) { return static_cast<int>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); };
  return {q(c.r), q(c.g), q(c.b)};
}

double ScalarRange::fraction(double v) const {
  const double t = (v - lo) / (hi - lo);
  return std::clamp(std::isnan(t) ? 0.0 : t, 0.0, 1.0);
}

namespace {
double quantile(const std::vector<double>& sorted, double q) {
  const double x = q * static_cast<double>(sorted.size() - 1);
  const std::size_t i = static_cast<std::size_t>(x);
  if (i + 1 >= sorted.size()) return sorted.back();
  const double f = x - static_cast<double>(i);
  return sorted[i] + (sorted[i + 1] - sorted[i]) * f;
}
}  // namespace

ScalarRange robust_range(const std::vector<float>& values, const RangeRule& rule) {
  std::vector<double> v;
  v.reserve(values.size());
  for (float x : values)
    if (std::isfinite(x)) v.push_back(x);
  ScalarRange r;
  r.count = v.size();
  if (v.empty()) {
    r.constant = true;
    return r;
  }
  std::sort(v.begin(), v.end());
  r.p_lo = quantile(v, rule.lower_quantile);
  r.p_hi = quantile(v, rule.upper_quantile);
  r.median = quantile(v, 0.5);
  const double magnitude = std::max({std::abs(r.p_lo), std::abs(r.p_hi), rule.negligible});
  if (r.p_hi - r.p_lo <= rule.constant_ratio * magnitude) {
    r.constant = true;
    const double m = std::max(std::abs(r.median), rule.negligible);
    if (m > 0) {
      r.lo = r.median - m;
      r.hi = r.median + m;
    } else {
      r.lo = -1;
      r.hi = 1;
    }
    return r;
  }
  r.lo = r.p_lo;
  r.hi = r.p_hi;
  return r;
}

ScalarRange fixed_range(double lo, double hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi))
    throw std::invalid_argument("a colour range needs finite MIN < MAX");
  ScalarRange r;
  r.lo = lo;
  r.hi = hi;
  r.fixed = true;
  return r;
}

}  // namespace fires::render
