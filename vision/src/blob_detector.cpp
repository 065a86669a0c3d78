#include "fires/vision/blob_detector.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

namespace fires::vision {

namespace {

constexpr double kMinSigma = 0.35, kMaxSigma = 8.0;
constexpr double kMinRadius = 2.0, kMaxRadius = 12.0;
constexpr double kConverged = 1e-4;  // px
constexpr int kFreezeRadiusAfter = 12;
/// Split by elongation only when (λ₁ − λ₂) / (λ₁ + λ₂) exceeds this (two equal spots 3 px apart: 0.43 at σ 1.2 px).
constexpr double kSplitMinRatio = 0.25;

/// A spot's flux must stand 5 σ above the noise summed over its aperture.
bool significant_flux(double flux, double radius, double noise) {
  return flux >= 5.0 * std::max(noise, 0.5) * std::sqrt(M_PI * radius * radius);
}

double aperture_radius(double sigma) { return std::clamp(3.0 * sigma + 1.0, kMinRadius, kMaxRadius); }

/// Soft-edged aperture weight: 1 inside R − ½, 0 beyond R + ½, linear in between.
inline double aperture(double r, double R) { return std::clamp(R + 0.5 - r, 0.0, 1.0); }

/// Principal variances (λ₁ ≥ λ₂) and major axis of a symmetric 2×2 matrix.
void principal(const Eigen::Matrix2d& m, double* l1, double* l2, Eigen::Vector2d* major) {
  const double a = m(0, 0), b = m(0, 1), d = m(1, 1);
  const double tr = 0.5 * (a + d), det = a * d - b * b;
  const double disc = std::sqrt(std::max(0.0, tr * tr - det));
  *l1 = tr + disc;
  *l2 = tr - disc;
  if (major) {
    Eigen::Vector2d v =
        std::abs(b) > 1e-15 ? Eigen::Vector2d(*l1 - d, b) : (a >= d ? Eigen::Vector2d(1, 0) : Eigen::Vector2d(0, 1));
    *major = v.normalized();
  }
}

}  // namespace

void BlobDetectorParams::validate() const {
  auto bad = [](const std::string& what) { throw std::invalid_argument("blob detector: " + what); };
  if (!(threshold >= 0 && threshold < 256)) bad("threshold must be in [0, 256) DN (0 = automatic)");
  if (!(threshold_sigma > 0)) bad("threshold_sigma must be > 0");
  if (!(min_contrast >= 0)) bad("min_contrast must be ≥ 0");
  if (min_area < 1 || max_area < min_area) bad("need 1 ≤ min_area ≤ max_area");
  if (!(max_aspect >= 1)) bad("max_aspect must be ≥ 1");
  if (!(min_peak >= 0)) bad("min_peak must be ≥ 0");
  if (!(min_compactness >= 0 && min_compactness <= 1)) bad("min_compactness must be in [0, 1]");
  if (max_blobs < 1) bad("max_blobs must be ≥ 1");
  if (!(electrons_per_dn >= 0)) bad("electrons_per_dn must be ≥ 0");
  if (!(split_excess > 0)) bad("split_excess must be > 0");
  if (!(split_min_separation > 0)) bad("split_min_separation must be > 0");
  if (refine_iterations < 0 || refine_iterations > 1000) bad("refine_iterations must be in [0, 1000]");
}

BlobDetector::BlobDetector(BlobDetectorParams params) : p_(params) { p_.validate(); }

void BlobDetector::estimate_background(const std::uint8_t* img, int w, int h, int stride, double* background,
                                       double* noise) {
  // Four interleaved histograms avoid store-to-load stalls on runs of equal values.
  std::array<std::array<std::uint32_t, 256>, 4> hist{};
  std::uint64_t n = 0;
  const int y0 = std::min(2, h - 1);
  for (int y = y0; y < h; y += 4) {
    const std::uint8_t* row = img + static_cast<std::ptrdiff_t>(y) * stride;
    int x = 0;
    for (; x + 8 <= w; x += 8) {
      ++hist[0][row[x]];
      ++hist[1][row[x + 2]];
      ++hist[2][row[x + 4]];
      ++hist[3][row[x + 6]];
    }
    for (; x < w; x += 2) ++hist[0][row[x]];
    n += static_cast<std::uint64_t>((w + 1) / 2);
  }
  std::array<double, 256> cum{};
  double total = 0;
  for (int v = 0; v < 256; ++v) {
    total += static_cast<double>(hist[0][v] + hist[1][v] + hist[2][v] + hist[3][v]);
    cum[static_cast<std::size_t>(v)] = total;
  }
  // Quantile with bin v spread uniformly over [v − ½, v + ½).
  auto quantile = [&](double q) {
    const double target = q * total;
    double below = 0;
    for (int v = 0; v < 256; ++v) {
      const double c = cum[static_cast<std::size_t>(v)];
      if (c >= target) {
        const double in_bin = c - below;
        return v - 0.5 + (in_bin > 0 ? (target - below) / in_bin : 0.5);
      }
      below = c;
    }
    return 255.0;
  };
  (void)n;
  *background = quantile(0.5);
  *noise = std::max(0.0, (quantile(0.75) - quantile(0.25)) / 1.349);
}

Detection BlobDetector::detect(const cv::Mat& gray8) {
  if (gray8.type() != CV_8UC1) throw std::invalid_argument("blob detector: the image must be 8-bit single channel");
  return detect(gray8.ptr(), gray8.cols, gray8.rows, static_cast<int>(gray8.step));
}

Detection BlobDetector::detect(const std::uint8_t* img, int w, int h, int stride) {
  Detection out;
  if (w <= 0 || h <= 0) return out;
  double bg = 0, noise = 0;
  estimate_background(img, w, h, stride, &bg, &noise);
  out.background = bg;
  out.noise = noise;
  const double thr = p_.threshold > 0 ? p_.threshold : bg + std::max(p_.threshold_sigma * noise, p_.min_contrast);
  out.threshold = thr;
  if (thr >= 255) return out;
  const auto t8 = static_cast<std::uint8_t>(std::floor(thr));  // candidate ⇔ value > t8
  last_threshold_ = t8;

  // Rows holding a candidate.
  rowmax_.resize(static_cast<std::size_t>(h));
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* row = img + static_cast<std::ptrdiff_t>(y) * stride;
    std::uint8_t m = 0;
    for (int x = 0; x < w; ++x) m = std::max(m, row[x]);  // vectorised by the compiler
    rowmax_[static_cast<std::size_t>(y)] = m;
  }
  std::vector<SpotModel> spots;
  std::vector<double> comp_area;
  std::vector<char> comp_saturated;
  std::vector<int> spot_comp;
  colmax_.resize(static_cast<std::size_t>(w));

  for (int ya = 0; ya < h;) {
    if (rowmax_[static_cast<std::size_t>(ya)] <= t8) {
      ++ya;
      continue;
    }
    int yb = ya;
    while (yb + 1 < h && rowmax_[static_cast<std::size_t>(yb + 1)] > t8) ++yb;
    // Columns of this band holding a candidate.
    std::fill(colmax_.begin(), colmax_.end(), 0);
    for (int y = ya; y <= yb; ++y) {
      const std::uint8_t* row = img + static_cast<std::ptrdiff_t>(y) * stride;
      for (int x = 0; x < w; ++x)
        colmax_[static_cast<std::size_t>(x)] = std::max(colmax_[static_cast<std::size_t>(x)], row[x]);
    }
    for (int xa = 0; xa < w;) {
      if (colmax_[static_cast<std::size_t>(xa)] <= t8) {
        ++xa;
        continue;
      }
      int xb = xa;
      while (xb + 1 < w && colmax_[static_cast<std::size_t>(xb + 1)] > t8) ++xb;
      const cv::Mat roi(yb - ya + 1, xb - xa + 1, CV_8UC1,
                        const_cast<std::uint8_t*>(img) + static_cast<std::ptrdiff_t>(ya) * stride + xa,
                        static_cast<std::size_t>(stride));
      cv::threshold(roi, bin_, t8, 255, cv::THRESH_BINARY);
      const int n = cv::connectedComponentsWithStats(bin_, labels_, stats_, centroids_, 8, CV_32S);
      for (int l = 1; l < n; ++l) {
        ++out.components;
        const int* st = stats_.ptr<int>(l);
        const int first_spot = static_cast<int>(spots.size());
        process_component(img, w, h, stride, labels_, l, xa, ya, st, bg, noise, out);
        // process_component appended its seeds to pending_.
        for (auto& s : pending_) {
          spots.push_back(s);
          spot_comp.push_back(static_cast<int>(comp_area.size()));
        }
        if (static_cast<int>(spots.size()) > first_spot) {
          comp_area.push_back(pending_area_);
          comp_saturated.push_back(pending_saturated_);
        }
      }
      xa = xb + 1;
    }
    ya = yb + 1;
  }
  if (spots.empty()) return out;

  refine(img, w, h, stride, spots, bg, noise, p_.refine_iterations);

  // Deblending by elongation: split a spot in two along its major axis when its weighted
  // covariance is stretched by more than split_excess; keep the split only when it holds up.
  if (p_.deblend && p_.refine_iterations > 0) {
    std::vector<char> tried(spots.size(), 0);
    for (int round = 0; round < 8; ++round) {
      bool changed = false;
      for (std::size_t j = 0; j < spots.size() && static_cast<int>(spots.size()) < 64; ++j) {
        if (tried[j]) continue;
        tried[j] = 1;
        const SpotModel s = spots[j];
        if (s.c.x() - s.radius < 0 || s.c.y() - s.radius < 0 || s.c.x() + s.radius > w - 1 ||
            s.c.y() + s.radius > h - 1)
          continue;  // clipped by the border: its shape says nothing about blending
        double l1, l2;
        Eigen::Vector2d e;
        principal(s.shape, &l1, &l2, &e);
        // Elongated both absolutely and relative to the spot's size (a large, clipped, saturated
        // spot is never perfectly round), and not saturated (its flat top hides the dip).
        if (!(l1 - l2 > p_.split_excess) || !((l1 - l2) > kSplitMinRatio * (l1 + l2))) continue;
        if (comp_saturated[static_cast<std::size_t>(spot_comp[j])]) continue;
        const double off = std::sqrt(l1 - l2);
        std::vector<SpotModel> trial = spots;
        SpotModel a = s, b = s;
        a.c = s.c + off * e;
        b.c = s.c - off * e;
        a.sigma = b.sigma = std::clamp(std::sqrt(std::max(l2, 0.0)), kMinSigma, kMaxSigma);
        a.radius = b.radius = aperture_radius(a.sigma);
        a.fixed_radius = b.fixed_radius = false;
        a.flux = b.flux = 0.5 * s.flux;
        trial[j] = a;
        trial.push_back(b);
        refine(img, w, h, stride, trial, bg, noise, p_.refine_iterations);
        const SpotModel& ta = trial[j];
        const SpotModel& tb = trial.back();
        const double total = ta.flux + tb.flux;
        const bool ok = ta.valid && tb.valid && (ta.c - tb.c).norm() >= p_.split_min_separation &&
                        ta.flux >= 0.05 * total && tb.flux >= 0.05 * total &&
                        significant_flux(ta.flux, ta.radius, noise) && significant_flux(tb.flux, tb.radius, noise);
        if (ok) {
          spots = std::move(trial);
          spot_comp.push_back(spot_comp[j]);
          tried[j] = 0;  // the parts may split again
          tried.push_back(0);
          changed = true;
        }
      }
      if (!changed) break;
    }
  }

  // Outputs.
  std::vector<int> per_comp(comp_area.size(), 0);
  for (std::size_t j = 0; j < spots.size(); ++j)
    if (spots[j].valid) ++per_comp[static_cast<std::size_t>(spot_comp[j])];
  for (std::size_t j = 0; j < spots.size(); ++j) {
    const SpotModel& s = spots[j];
    if (!s.valid || !significant_flux(s.flux, s.radius, noise)) {
      ++out.rejected;
      continue;
    }
    DetectedBlob b;
    b.centroid = s.c;
    b.covariance = s.centroid_cov;
    const auto comp = static_cast<std::size_t>(spot_comp[j]);
    b.blended = per_comp[comp] > 1 || s.neighbours > 0;
    b.area = per_comp[comp] > 1 ? s.owned_area : comp_area[comp];
    b.peak = s.peak;
    b.flux = s.flux;
    double l1, l2;
    principal(s.shape, &l1, &l2, nullptr);
    b.sigma = std::sqrt(std::max(0.0, 0.5 * (l1 + l2)));
    b.background = s.background;
    b.saturated = comp_saturated[comp] != 0 && s.peak + s.background >= 254.5;
    b.iterations = s.iterations;
    if (p_.min_peak > 0 && b.peak < p_.min_peak) {
      ++out.rejected;
      continue;
    }
    out.blobs.push_back(b);
  }
  std::stable_sort(out.blobs.begin(), out.blobs.end(),
                   [](const DetectedBlob& a, const DetectedBlob& b) { return a.flux > b.flux; });
  if (static_cast<int>(out.blobs.size()) > p_.max_blobs) {
    out.truncated = static_cast<unsigned>(out.blobs.size() - static_cast<std::size_t>(p_.max_blobs));
    out.blobs.resize(static_cast<std::size_t>(p_.max_blobs));
  }
  return out;
}

void BlobDetector::process_component(const std::uint8_t* img, int w, int h, int stride, const cv::Mat& labels,
                                     int label, int roi_x, int roi_y, const int* st, double bg, double noise,
                                     Detection& out) {
  pending_.clear();
  const int bx = st[cv::CC_STAT_LEFT], by = st[cv::CC_STAT_TOP], bw = st[cv::CC_STAT_WIDTH],
            bh = st[cv::CC_STAT_HEIGHT];
  const int area = st[cv::CC_STAT_AREA];
  if (area < p_.min_area || area > p_.max_area) {
    ++out.rejected;
    return;
  }
  pixels_.clear();
  double peak = 0;
  int maxv = 0;
  double mx = 0, my = 0;
  for (int y = by; y < by + bh; ++y) {
    const int* lrow = labels.ptr<int>(y);
    const std::uint8_t* row = img + static_cast<std::ptrdiff_t>(y + roi_y) * stride + roi_x;
    for (int x = bx; x < bx + bw; ++x)
      if (lrow[x] == label) {
        pixels_.push_back({x + roi_x, y + roi_y, static_cast<float>(row[x])});
        maxv = std::max<int>(maxv, row[x]);
        mx += x + roi_x;
        my += y + roi_y;
      }
  }
  peak = maxv - bg;
  mx /= area;
  my /= area;
  // Shape of the thresholded pixels (each pixel a unit square: + 1/12).
  double sxx = 1.0 / 12, syy = 1.0 / 12, sxy = 0;
  for (const auto& p : pixels_) {
    sxx += (p.x - mx) * (p.x - mx) / area;
    syy += (p.y - my) * (p.y - my) / area;
    sxy += (p.x - mx) * (p.y - my) / area;
  }
  double l1, l2;
  Eigen::Matrix2d shape;
  shape << sxx, sxy, sxy, syy;
  principal(shape, &l1, &l2, nullptr);
  if (area >= 5) {
    const double aspect = std::sqrt(l1 / std::max(l2, 1e-12));
    const double compactness = area / (4.0 * M_PI * std::sqrt(std::max(l1 * l2, 1e-12)));
    if (aspect > p_.max_aspect || compactness < p_.min_compactness) {
      ++out.rejected;
      return;
    }
  }
  if (p_.min_peak > 0 && peak < p_.min_peak) {
    ++out.rejected;
    return;
  }
  // Seeds: local maxima with a significant dip to every brighter accepted one.
  struct Seed {
    int x, y;
    double v;
  };
  std::vector<Seed> seeds;
  auto at = [&](int x, int y) -> int {
    if (x < 0 || y < 0 || x >= w || y >= h) return -1;
    return img[static_cast<std::ptrdiff_t>(y) * stride + x];
  };
  if (p_.deblend && area >= 3) {
    for (const auto& p : pixels_) {
      const int v = static_cast<int>(p.v);
      bool is_max = true;
      for (int dy = -1; dy <= 1 && is_max; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (!dx && !dy) continue;
          const int q = at(p.x + dx, p.y + dy);
          const bool earlier = dy < 0 || (dy == 0 && dx < 0);
          if (earlier ? q >= v : q > v) {
            is_max = false;
            break;
          }
        }
      if (is_max) seeds.push_back({p.x, p.y, static_cast<double>(v)});
    }
    std::sort(seeds.begin(), seeds.end(), [](const Seed& a, const Seed& b) { return a.v > b.v; });
    const double inv_gain = p_.electrons_per_dn > 0 ? 1.0 / p_.electrons_per_dn : 0.0;
    // Prominence: a maximum is a separate spot only when every path to a brighter kept one dips
    // by more than `need` — flood the component from it over pixels ≥ v − need; reaching a kept
    // seed means no such dip (this also merges the maxima of one saturated plateau).
    std::vector<Seed> kept;
    const int bx0 = bx + roi_x, by0 = by + roi_y;
    std::vector<std::int8_t> mark(static_cast<std::size_t>(bw) * bh);
    std::vector<int> stack;
    for (const auto& s : seeds) {
      if (kept.empty()) {
        kept.push_back(s);
        continue;
      }
      const double sig = std::max(0.0, s.v - bg);
      const double need = std::max({3.0, 3.0 * std::sqrt(noise * noise + sig * inv_gain), 0.05 * sig});
      const double floor_v = s.v - need;
      std::fill(mark.begin(), mark.end(), 0);
      for (const auto& k : kept) mark[static_cast<std::size_t>((k.y - by0) * bw + (k.x - bx0))] = 2;
      bool reached = false;
      stack.assign(1, (s.y - by0) * bw + (s.x - bx0));
      mark[static_cast<std::size_t>(stack[0])] = 1;
      while (!stack.empty() && !reached) {
        const int q = stack.back();
        stack.pop_back();
        const int qx = q % bw, qy = q / bw;
        for (int dy = -1; dy <= 1 && !reached; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int nx = qx + dx, ny = qy + dy;
            if ((!dx && !dy) || nx < 0 || ny < 0 || nx >= bw || ny >= bh) continue;
            auto& mk = mark[static_cast<std::size_t>(ny * bw + nx)];
            if (mk == 1) continue;
            if (labels.ptr<int>(by + ny)[bx + nx] != label) continue;
            if (at(nx + bx0, ny + by0) < floor_v) continue;
            if (mk == 2) {
              reached = true;
              break;
            }
            mk = 1;
            stack.push_back(ny * bw + nx);
          }
      }
      if (!reached) kept.push_back(s);
    }
    seeds = std::move(kept);
  }
  if (seeds.size() <= 1) {
    SpotModel s;
    // Intensity-weighted centroid of the thresholded pixels: the (biased) starting point.
    double sw = 0, sx = 0, sy = 0;
    for (const auto& p : pixels_) {
      const double wv = p.v - bg;
      sw += wv;
      sx += wv * p.x;
      sy += wv * p.y;
    }
    s.c = sw > 0 ? Eigen::Vector2d(sx / sw, sy / sw) : Eigen::Vector2d(mx, my);
    s.sigma = std::clamp(std::sqrt(0.5 * (l1 + l2)), kMinSigma, kMaxSigma);
    // The aperture follows the thresholded area, not the noisy second moments of faint spots.
    s.radius = std::clamp(std::sqrt(area / M_PI) + 1.5, kMinRadius, kMaxRadius);
    s.fixed_radius = true;
    s.flux = std::max(sw, 1.0);
    pending_.push_back(s);
  } else {
    for (const auto& sd : seeds) {
      SpotModel s;
      s.c = {static_cast<double>(sd.x), static_cast<double>(sd.y)};
      s.sigma = 1.0;
      s.radius = aperture_radius(s.sigma);
      s.flux = std::max(1.0, (sd.v - bg) * 2 * M_PI);
      pending_.push_back(s);
    }
  }
  pending_area_ = area;
  pending_saturated_ = maxv >= 255;
}

void BlobDetector::refine(const std::uint8_t* img, int w, int h, int stride, std::vector<SpotModel>& spots,
                          double bg_global, double noise, int max_iter) {
  const std::size_t n = spots.size();
  const double inv_gain = p_.electrons_per_dn > 0 ? 1.0 / p_.electrons_per_dn : 0.0;
  std::vector<std::vector<std::size_t>> nbrs(n);
  auto update_neighbours = [&] {
    for (std::size_t j = 0; j < n; ++j) {
      nbrs[j].clear();
      for (std::size_t k = 0; k < n; ++k)
        if (k != j && spots[k].valid && (spots[j].c - spots[k].c).norm() < spots[j].radius + spots[k].radius + 3.0)
          nbrs[j].push_back(k);
      spots[j].neighbours = static_cast<int>(nbrs[j].size());
    }
  };
  auto model = [&](const SpotModel& s, double x, double y) {
    const double s2 = s.sigma * s.sigma;
    const double d2 = (x - s.c.x()) * (x - s.c.x()) + (y - s.c.y()) * (y - s.c.y());
    return s.flux / (2 * M_PI * s2) * std::exp(-0.5 * d2 / s2);
  };
  auto value = [&](int x, int y) { return static_cast<double>(img[static_cast<std::ptrdiff_t>(y) * stride + x]); };
  // Local background: clipped mean of a ring outside the aperture, away from the neighbours.
  auto ring_background = [&](std::size_t j) {
    const SpotModel& s = spots[j];
    const double r0 = s.radius + 1.0, r1 = s.radius + 3.0;
    const int x0 = std::max(0, static_cast<int>(std::floor(s.c.x() - r1))),
              x1 = std::min(w - 1, static_cast<int>(std::ceil(s.c.x() + r1)));
    const int y0 = std::max(0, static_cast<int>(std::floor(s.c.y() - r1))),
              y1 = std::min(h - 1, static_cast<int>(std::ceil(s.c.y() + r1)));
    double sum = 0, sum2 = 0;
    int cnt = 0;
    thread_local std::vector<double> vals;
    vals.clear();
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double r = std::hypot(x - s.c.x(), y - s.c.y());
        if (r < r0 || r > r1) continue;
        bool near_other = false;
        for (auto k : nbrs[j])
          if (std::hypot(x - spots[k].c.x(), y - spots[k].c.y()) < spots[k].radius + 1.0) near_other = true;
        if (near_other) continue;
        const double v = value(x, y);
        vals.push_back(v);
        sum += v;
        sum2 += v * v;
        ++cnt;
      }
    if (cnt < 8) return bg_global;
    const double mean = sum / cnt;
    const double sd = std::sqrt(std::max(0.0, sum2 / cnt - mean * mean));
    const double lim = 3.0 * std::max(sd, std::max(noise, 0.5));
    double s2 = 0;
    int c2 = 0;
    for (double v : vals)
      if (std::abs(v - mean) <= lim) {
        s2 += v;
        ++c2;
      }
    return c2 >= 8 ? s2 / c2 : bg_global;
  };

  for (auto& s : spots) s.valid = true;
  update_neighbours();
  // max_iter = 0: one measuring pass at the starting centres, which stay where they are.
  const bool move = max_iter > 0;
  for (int it = 0; it < std::max(1, max_iter); ++it) {
    double max_shift = 0;
    std::vector<SpotModel> next = spots;
    for (std::size_t j = 0; j < n; ++j) {
      SpotModel& s = next[j];
      const SpotModel& cur = spots[j];
      if (!cur.valid) continue;
      s.background = ring_background(j);
      const double R = cur.radius;
      const int x0 = std::max(0, static_cast<int>(std::floor(cur.c.x() - R - 1))),
                x1 = std::min(w - 1, static_cast<int>(std::ceil(cur.c.x() + R + 1)));
      const int y0 = std::max(0, static_cast<int>(std::floor(cur.c.y() - R - 1))),
                y1 = std::min(h - 1, static_cast<int>(std::ceil(cur.c.y() + R + 1)));
      double S = 0, Sx = 0, Sy = 0, Sxx = 0, Syy = 0, Sxy = 0;
      double Vxx = 0, Vyy = 0, Vxy = 0, peak = -1e9;
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
          const double dx = x - cur.c.x(), dy = y - cur.c.y();
          const double a = aperture(std::sqrt(dx * dx + dy * dy), R);
          if (a <= 0) continue;
          double own = 1.0;
          if (!nbrs[j].empty()) {
            const double mine = model(cur, x, y);
            double all = mine + 1e-300;
            for (auto k : nbrs[j]) all += model(spots[k], x, y);
            own = mine / all;
          }
          const double signal = value(x, y) - s.background;
          const double wt = a * own;
          const double wv = wt * signal;
          S += wv;
          Sx += wv * dx;
          Sy += wv * dy;
          Sxx += wv * dx * dx;
          Syy += wv * dy * dy;
          Sxy += wv * dx * dy;
          const double var = noise * noise + std::max(0.0, signal) * inv_gain;
          Vxx += wt * wt * dx * dx * var;
          Vyy += wt * wt * dy * dy * var;
          Vxy += wt * wt * dx * dy * var;
          if (own > 0.5 && a >= 1.0) peak = std::max(peak, signal);
        }
      if (!(S > 0)) {
        s.valid = false;
        continue;
      }
      const Eigen::Vector2d shift = move ? Eigen::Vector2d(Sx / S, Sy / S) : Eigen::Vector2d::Zero();
      s.c = cur.c + shift;
      // Second moments about the new centre.
      const double mxx = Sxx / S - shift.x() * shift.x(), myy = Syy / S - shift.y() * shift.y(),
                   mxy = Sxy / S - shift.x() * shift.y();
      s.shape << mxx, mxy, mxy, myy;
      s.sigma = std::clamp(std::sqrt(std::max(0.5 * (mxx + myy), 0.0)), kMinSigma, kMaxSigma);
      if (move && it < kFreezeRadiusAfter && !s.fixed_radius) s.radius = aperture_radius(s.sigma);
      s.flux = S;
      s.peak = peak;
      // Centroid covariance (about the estimate; the shift is second order).
      s.centroid_cov << Vxx / (S * S), Vxy / (S * S), Vxy / (S * S), Vyy / (S * S);
      s.iterations = it + 1;
      max_shift = std::max(max_shift, shift.norm());
    }
    spots = std::move(next);
    update_neighbours();
    if (max_shift < kConverged && it >= 1) break;
  }
  // Owned area: pixels above the global threshold level nearer (by model) to this spot.
  for (std::size_t j = 0; j < n; ++j) {
    SpotModel& s = spots[j];
    if (!s.valid) continue;
    const double R = s.radius;
    const int x0 = std::max(0, static_cast<int>(std::floor(s.c.x() - R))),
              x1 = std::min(w - 1, static_cast<int>(std::ceil(s.c.x() + R)));
    const int y0 = std::max(0, static_cast<int>(std::floor(s.c.y() - R))),
              y1 = std::min(h - 1, static_cast<int>(std::ceil(s.c.y() + R)));
    int cnt = 0;
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        if (value(x, y) <= last_threshold_) continue;
        const double mine = model(s, x, y);
        bool best = true;
        for (auto k : nbrs[j])
          if (model(spots[k], x, y) > mine) best = false;
        if (best && std::hypot(x - s.c.x(), y - s.c.y()) <= R) ++cnt;
      }
    s.owned_area = cnt;
  }
}

}  // namespace fires::vision
