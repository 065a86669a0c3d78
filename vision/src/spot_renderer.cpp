#include "fires/vision/spot_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace fires::vision {

namespace {
std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
inline std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

struct Rect {
  int x0, y0, x1, y1;  // inclusive
};
}  // namespace

double normal_cdf(double x) { return 0.5 * std::erfc(-x * M_SQRT1_2); }

FastRng::FastRng(std::uint64_t seed) {
  std::uint64_t x = seed;
  for (auto& s : s_) s = splitmix64(x);
}

FastRng::result_type FastRng::operator()() {
  const std::uint64_t result = rotl(s_[0] + s_[3], 23) + s_[0];
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

SpotRenderer::SpotRenderer(int width, int height, const SensorModel& sensor, std::uint64_t seed)
    : width_(width), height_(height), sensor_(sensor), rng_(seed) {
  if (width <= 0 || height <= 0) throw std::invalid_argument("spot renderer: image size must be positive");
  if (sensor.read_noise_dn < 0 || sensor.electrons_per_dn < 0 || sensor.background_dn < 0)
    throw std::invalid_argument("spot renderer: noise parameters must be ≥ 0");
  signal_.assign(static_cast<std::size_t>(width) * height, 0.f);
  // Inverse CDF of the discrete output round(bg + N(0, read²)) clamped to [0, max].
  background_lut_.resize(65536);
  const double maxv = sensor_.max_dn();
  const double bg = sensor_.background_dn, sd = sensor_.read_noise_dn;
  auto cdf_of_value = [&](int k) {  // P(output ≤ k)
    if (k >= static_cast<int>(maxv)) return 1.0;
    if (sd == 0) return bg < k + 0.5 ? 1.0 : 0.0;
    return normal_cdf((k + 0.5 - bg) / sd);
  };
  int k = 0;
  for (int i = 0; i < 65536; ++i) {
    const double q = (i + 0.5) / 65536.0;
    while (k < static_cast<int>(maxv) && cdf_of_value(k) < q) ++k;
    background_lut_[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(k);
  }
}

int SpotRenderer::window_radius(double sigma) { return static_cast<int>(std::ceil(5.0 * sigma)) + 1; }

void SpotRenderer::accumulate(const Spot& spot, float* signal, int width, int height, int stride) {
  if (!(spot.flux > 0) || !(spot.sigma > 0) || !spot.centre.allFinite()) return;
  const int r = window_radius(spot.sigma);
  const int cx = static_cast<int>(std::lround(spot.centre.x())), cy = static_cast<int>(std::lround(spot.centre.y()));
  const int x0 = std::max(0, cx - r), x1 = std::min(width - 1, cx + r);
  const int y0 = std::max(0, cy - r), y1 = std::min(height - 1, cy + r);
  if (x0 > x1 || y0 > y1) return;
  const double inv = 1.0 / spot.sigma;
  // Separable: the pixel integral of an isotropic Gaussian is the product of 1D integrals.
  thread_local std::vector<double> ex, ey;
  const int nx = x1 - x0 + 1, ny = y1 - y0 + 1;
  ex.resize(static_cast<std::size_t>(nx));
  ey.resize(static_cast<std::size_t>(ny));
  double prev = normal_cdf((x0 - 0.5 - spot.centre.x()) * inv);
  for (int i = 0; i < nx; ++i) {
    const double next = normal_cdf((x0 + i + 0.5 - spot.centre.x()) * inv);
    ex[static_cast<std::size_t>(i)] = next - prev;
    prev = next;
  }
  prev = normal_cdf((y0 - 0.5 - spot.centre.y()) * inv);
  for (int j = 0; j < ny; ++j) {
    const double next = normal_cdf((y0 + j + 0.5 - spot.centre.y()) * inv);
    ey[static_cast<std::size_t>(j)] = next - prev;
    prev = next;
  }
  for (int j = 0; j < ny; ++j) {
    float* row = signal + static_cast<std::ptrdiff_t>(y0 + j) * stride + x0;
    const double fy = spot.flux * ey[static_cast<std::size_t>(j)];
    for (int i = 0; i < nx; ++i) row[i] += static_cast<float>(fy * ex[static_cast<std::size_t>(i)]);
  }
}

void SpotRenderer::render(const std::vector<Spot>& spots, std::uint8_t* out, int stride, bool noise) {
  const double maxv = sensor_.max_dn();
  const double bg = sensor_.background_dn;
  // Background: 4 pixels per random draw.
  if (noise) {
    const std::uint8_t* lut = background_lut_.data();
    for (int y = 0; y < height_; ++y) {
      std::uint8_t* row = out + static_cast<std::ptrdiff_t>(y) * stride;
      int x = 0;
      for (; x + 4 <= width_; x += 4) {
        const std::uint64_t r = rng_();
        row[x] = lut[r & 0xFFFF];
        row[x + 1] = lut[(r >> 16) & 0xFFFF];
        row[x + 2] = lut[(r >> 32) & 0xFFFF];
        row[x + 3] = lut[r >> 48];
      }
      if (x < width_) {
        std::uint64_t r = rng_();
        for (; x < width_; ++x, r >>= 16) row[x] = lut[r & 0xFFFF];
      }
    }
  } else {
    const auto b = static_cast<std::uint8_t>(std::clamp(std::lround(bg), 0l, static_cast<long>(maxv)));
    for (int y = 0; y < height_; ++y)
      std::memset(out + static_cast<std::ptrdiff_t>(y) * stride, b, static_cast<std::size_t>(width_));
  }
  // Signal: accumulate all spots (they may overlap), then replace the touched pixels.
  std::vector<Rect> rects;
  rects.reserve(spots.size());
  for (const auto& s : spots) {
    if (!(s.flux > 0) || !(s.sigma > 0) || !s.centre.allFinite()) continue;
    const int r = window_radius(s.sigma);
    const int cx = static_cast<int>(std::lround(s.centre.x())), cy = static_cast<int>(std::lround(s.centre.y()));
    const Rect rc{std::max(0, cx - r), std::max(0, cy - r), std::min(width_ - 1, cx + r),
                  std::min(height_ - 1, cy + r)};
    if (rc.x0 > rc.x1 || rc.y0 > rc.y1) continue;
    accumulate(s, signal_.data(), width_, height_, width_);
    rects.push_back(rc);
  }
  const double read2 = sensor_.read_noise_dn * sensor_.read_noise_dn;
  const double inv_gain = sensor_.electrons_per_dn > 0 ? 1.0 / sensor_.electrons_per_dn : 0.0;
  for (const auto& rc : rects) {
    for (int y = rc.y0; y <= rc.y1; ++y) {
      float* sig = signal_.data() + static_cast<std::ptrdiff_t>(y) * width_;
      std::uint8_t* row = out + static_cast<std::ptrdiff_t>(y) * stride;
      for (int x = rc.x0; x <= rc.x1; ++x) {
        const double s = sig[x];
        if (s <= 0) continue;  // untouched (or already written by an overlapping window)
        sig[x] = 0.f;
        double v = bg + s;
        if (noise) v += std::sqrt(read2 + s * inv_gain) * normal_(rng_);
        row[x] = static_cast<std::uint8_t>(std::clamp(std::nearbyint(v), 0.0, maxv));
      }
    }
  }
}

}  // namespace fires::vision
