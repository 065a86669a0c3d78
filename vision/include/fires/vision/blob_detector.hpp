// fires/vision/blob_detector.hpp — bright-spot detection with sub-pixel centroids (thesis §4:
// FIRES V2 found the 4 IR LEDs with OpenCV + cvBlob).
//
// Per frame:
//  1. Background and noise from a sparse histogram (every 4th row, every 2nd column): median and
//     interquartile σ, both interpolated within the integer bins.
//  2. Threshold: fixed (`threshold` DN), or automatic: background + max(threshold_sigma·σ,
//     min_contrast).
//  3. Candidate regions: rows, then column runs, holding a pixel above the threshold; OpenCV's
//     connectedComponentsWithStats (8-connected) on each region only (a full-frame labelling
//     costs ~1.6 ms, the regions ~10 µs).
//  4. Rejection by area, aspect ratio of the moment ellipse, peak and compactness (pixel count /
//     area of the moment ellipse: 1 for a filled disk).
//  5. Deblending: local maxima separated from every brighter one by a dip deeper than 3 noise σ
//     (and 5 % of their height) seed separate spots; a
//     spot whose intensity-weighted covariance is elongated by more than `split_excess` px²
//     (λ₁ − λ₂; two equal spots d apart give d²/4) and by more than 25 % of λ₁ + λ₂, and is not
//     saturated, is split along its major axis (kept if both parts hold up). Overlapping
//     spots share pixels by EM ownership (Gaussian models).
//  6. Centroid: intensity-weighted mean of (I − b) over a soft-edged circular aperture of radius
//     3σ + 1 (pixel weight clamp(R + ½ − r, 0, 1)) around the current estimate, b the local
//     background (clipped mean of a ring outside the aperture), iterated until it moves less
//     than 1e-4 px. Pixels below the threshold are included, so the centroid loses the bias of
//     the thresholded area; the soft edge keeps it continuous in the position.
//  7. Covariance: Σ w²(x − c)(x − c)ᵀ·v(x) / (Σ w(I − b))², v = σ² + (I − b)/electrons_per_dn.
// Blobs are sorted by flux (brightest first) and capped at max_blobs.
//
//   BlobDetector det(BlobDetectorParams{.electrons_per_dn = 10});
//   Detection d = det.detect(img.data(), 640, 480, 640);
//   for (const auto& b : d.blobs) use(b.centroid, b.covariance);
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace fires::vision {

struct BlobDetectorParams {
  /// Fixed threshold, DN (a pixel is a candidate when its value exceeds it); 0 = automatic.
  double threshold = 0;
  double threshold_sigma = 6;
  /// Automatic threshold at least this far above the background, DN.
  double min_contrast = 10;
  /// Pixels above the threshold.
  int min_area = 1;
  int max_area = 2000;
  /// Largest ratio of the principal axes of a blob's thresholded shape (blobs of ≥ 5 px).
  double max_aspect = 4;
  /// Smallest peak above the background, DN (0 = no test beyond the threshold).
  double min_peak = 0;
  /// Smallest pixel count / moment-ellipse area (blobs of ≥ 5 px).
  double min_compactness = 0.3;
  int max_blobs = 16;
  /// Shot-noise gain for the covariance (0 = background noise only).
  double electrons_per_dn = 0;
  bool deblend = true;
  /// Elongation λ₁ − λ₂ (px²) of a spot's weighted covariance beyond which it is split in two.
  double split_excess = 1.0;
  /// A split is kept when the parts are at least this far apart (px) and each carries ≥ 5 % of the flux.
  double split_min_separation = 1.5;
  /// Aperture refinement steps at most; 0 reports the intensity-weighted centroid of the
  /// thresholded pixels (biased; for comparison) and disables deblending by elongation.
  int refine_iterations = 40;

  /// Throws std::invalid_argument naming the first bad value.
  void validate() const;
};

struct DetectedBlob {
  /// Sub-pixel centroid, px (origin at the centre of the top-left pixel).
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  /// Centroid covariance, px².
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
  /// Pixels above the threshold.
  double area = 0;
  /// Peak above the local background, DN.
  double peak = 0;
  /// Background-subtracted signal in the aperture, DN.
  double flux = 0;
  /// RMS radius of the spot (√ of the mean principal variance), px.
  double sigma = 0;
  double background = 0;
  bool saturated = false;
  /// Part of a deblended component.
  bool blended = false;
  int iterations = 0;
};

struct Detection {
  std::vector<DetectedBlob> blobs;
  double threshold = 0;
  double background = 0;
  /// Background noise σ, DN.
  double noise = 0;
  /// Connected components found / rejected by the tests.
  unsigned components = 0, rejected = 0;
  /// Blobs dropped because more than max_blobs were found.
  unsigned truncated = 0;
};

class BlobDetector {
 public:
  explicit BlobDetector(BlobDetectorParams params = {});
  const BlobDetectorParams& params() const { return p_; }

  /// Detects blobs in an 8-bit image (width × height, rows `stride` bytes apart). Not
  /// thread-safe (reuses scratch buffers); use one detector per thread.
  Detection detect(const std::uint8_t* image, int width, int height, int stride);
  Detection detect(const cv::Mat& gray8);

  /// Background (median) and noise σ (interquartile) of an 8-bit image from a sparse histogram.
  static void estimate_background(const std::uint8_t* image, int width, int height, int stride, double* background,
                                  double* noise);

 private:
  struct Pixel {
    int x, y;
    float v;
  };
  /// A spot being refined: centre, Gaussian width, aperture, and what the last pass measured.
  struct SpotModel {
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    double sigma = 1, flux = 0, radius = 3, background = 0, peak = 0;
    /// Aperture- and ownership-weighted second moments of the spot, px².
    Eigen::Matrix2d shape = Eigen::Matrix2d::Identity();
    Eigen::Matrix2d centroid_cov = Eigen::Matrix2d::Zero();
    int iterations = 0, neighbours = 0, owned_area = 0;
    bool valid = true;
    /// Aperture radius set from the thresholded area (isolated spots), not from σ.
    bool fixed_radius = false;
  };
  void process_component(const std::uint8_t* img, int w, int h, int stride, const cv::Mat& labels, int label, int roi_x,
                         int roi_y, const int* stats, double bg, double noise, Detection& out);
  void refine(const std::uint8_t* img, int w, int h, int stride, std::vector<SpotModel>& spots, double bg_global,
              double noise, int max_iter);

  BlobDetectorParams p_;
  std::vector<std::uint8_t> rowmax_, colmax_;
  cv::Mat bin_, labels_, stats_, centroids_;
  std::vector<Pixel> pixels_;
  // Seeds of the component process_component() looked at last.
  std::vector<SpotModel> pending_;
  double pending_area_ = 0;
  bool pending_saturated_ = false;
  double last_threshold_ = 0;
};

}  // namespace fires::vision
