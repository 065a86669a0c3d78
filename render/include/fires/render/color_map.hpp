// fires/render/color_map.hpp — false colours of scalar fields and the rule that picks their range.
//
// The map (thesis App. A conventions: curvature and area red = high, blue = low) runs
// blue → cyan → green → yellow → red, piecewise linear in RGB between equally spaced stops. The
// shaders evaluate the same map (in closed form, checked against at() by the tests), so the
// legend's colour of a value is the colour a surface with that value is drawn in (up to 8-bit
// rounding).
//
// Range rule (robust_range), documented in docs/rendering.md:
//  1. lo, hi = the 2nd and 98th percentiles of the finite values (linear interpolation between
//     order statistics), so a few spikes do not wash out the map;
//  2. if the robust span hi − lo is at most 5 % of the robust magnitude max(|lo|, |hi|, ε) — a
//     field that is constant but for discretisation noise, like a sphere's mean curvature — the
//     field is "constant": the range becomes [m − s, m + s] around its median m with
//     s = max(|m|, ε) (or [−1, 1] when both are 0), which puts every value at the map's centre
//     colour to within 1.25 % of the scale, i.e. one colour. ε (RangeRule::negligible, default 0)
//     is the magnitude below which a value counts as zero: the renderer sets it for the curvature
//     fields from the mesh's size, so a plane's H (rounding noise around 0) is one colour too;
//  3. a fixed range given by the user replaces both (values outside are clamped to the ends).
// The curvature fields of an open mesh leave their boundary vertices out (automatic_range and
// shown_values in scene.hpp).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace fires::render {

struct Color {
  float r = 0, g = 0, b = 0, a = 1;
};

class ColorMap {
 public:
  ColorMap(std::string name, std::vector<Color> stops);
  /// The blue–cyan–green–yellow–red map of every scalar mode.
  static const ColorMap& rainbow();

  const std::string& name() const { return name_; }
  const std::vector<Color>& stops() const { return stops_; }
  /// Colour at t ∈ [0, 1] (clamped; NaN gives the t = 0 colour).
  Color at(double t) const;
  /// at(t) rounded to 8 bits per channel, as an 8-bit framebuffer stores the shader's output.
  std::array<int, 3> at_8bit(double t) const;

 private:
  std::string name_;
  std::vector<Color> stops_;
};

struct ScalarRange {
  double lo = -1, hi = 1;                 ///< values mapped to t = 0 and t = 1
  bool fixed = false;                     ///< given by the user
  bool constant = false;                  ///< rule 2 applied (the field is drawn as one colour)
  double p_lo = 0, p_hi = 0, median = 0;  ///< the robust statistics (0 for a fixed range)
  std::size_t count = 0;                  ///< finite values seen
  /// (v − lo)/(hi − lo), clamped to [0, 1].
  double fraction(double v) const;
};

struct RangeRule {
  double lower_quantile = 0.02;
  double upper_quantile = 0.98;
  /// Rule 2's threshold on span / magnitude.
  double constant_ratio = 0.05;
  /// Rule 2's ε: magnitudes below it count as zero (0: none do).
  double negligible = 0;
};

/// The robust range of `values` by the rule above. Non-finite values are ignored; no finite
/// value gives the constant range [−1, 1].
ScalarRange robust_range(const std::vector<float>& values, const RangeRule& rule = {});

/// A user range; throws std::invalid_argument unless lo < hi are finite.
ScalarRange fixed_range(double lo, double hi);

}  // namespace fires::render
