// fires/vision/spot_renderer.hpp — renders bright spots (IR LEDs, reflections, lamps) into an
// 8-bit image with the sensor noise of docs/architecture.md §7: background (black level), Gaussian read noise,
// shot noise on the signal, rounding and saturation.
//
// Each spot is a 2D Gaussian of standard deviation σ (px) and integrated signal `flux` (DN)
// centred on `centre` (px, origin at the centre of the top-left pixel). A pixel receives the
// Gaussian integrated over its area,
//   s(x, y) = flux · [Φ((x+½−u)/σ) − Φ((x−½−u)/σ)] · [Φ((y+½−v)/σ) − Φ((y−½−v)/σ)],
// not a point sample, so the noise-free image holds exactly the flux and its intensity-weighted
// centroid is the spot centre up to the pixel grid's aliasing term (√2/π)·e^(−2π²σ²): 4e-4 px at
// σ = 0.6 px (an LED at 1 m), 1e-12 px at σ = 1.2 px. Ground truth is the spot centre.
//
// Noise: a pixel with signal s becomes round(background + s + n), n ~ N(0, read² + s/e_per_dn),
// clamped to [0, 2^bits − 1]. Pixels without signal are drawn from the exact distribution of
// round(background + N(0, read²)) through a 64 Ki-entry inverse-CDF table (4 pixels per 64-bit
// random number), which is what makes 640×480 frames cheap to render.
//
//   SpotRenderer r(640, 480, rig.sensor, /*seed*/ 7);
//   std::vector<std::uint8_t> img(640 * 480);
//   r.render({{{320.3, 240.7}, 1.2, 2000}}, img.data(), 640);
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "fires/vision/rig.hpp"

namespace fires::vision {

struct Spot {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double sigma = 1.0;
  double flux = 0;
};

/// xoshiro256++ (Blackman & Vigna): a small, fast generator with a 2^256 period; satisfies
/// UniformRandomBitGenerator so it drives <random> distributions too.
class FastRng {
 public:
  using result_type = std::uint64_t;
  explicit FastRng(std::uint64_t seed = 1);
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return ~result_type{0}; }
  result_type operator()();

 private:
  std::uint64_t s_[4];
};

class SpotRenderer {
 public:
  /// Throws std::invalid_argument for a non-positive size or a sensor model with negative noise.
  SpotRenderer(int width, int height, const SensorModel& sensor, std::uint64_t seed);

  int width() const { return width_; }
  int height() const { return height_; }
  const SensorModel& sensor() const { return sensor_; }

  /// Renders background, noise and `spots` into `out` (width × height bytes, rows `stride` apart).
  /// Spots partly or wholly outside the image are clipped. noise = false renders the exact
  /// expected value (rounded) for tests.
  void render(const std::vector<Spot>& spots, std::uint8_t* out, int stride, bool noise = true);

  /// Adds the noise-free pixel-integrated signal of one spot to a float image (DN).
  static void accumulate(const Spot& spot, float* signal, int width, int height, int stride);

  /// Half-width of the window a spot is rendered in, px (5σ + 1: the signal beyond is < 4e-6 flux).
  static int window_radius(double sigma);

 private:
  int width_, height_;
  SensorModel sensor_;
  FastRng rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::vector<std::uint8_t> background_lut_;  // 65536 inverse-CDF entries
  std::vector<float> signal_;                 // width × height, zero outside rendered spots
};

/// Φ, the standard normal CDF.
double normal_cdf(double x);

}  // namespace fires::vision
