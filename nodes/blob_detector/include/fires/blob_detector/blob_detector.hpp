// fires/blob_detector/blob_detector.hpp — the blob detector stage: one camera frame → its bright
// spots with sub-pixel centroids and covariances (the detector is fires::vision's BlobDetector).
// A frame that is not a complete 8-bit gray image is refused (std::nullopt), not guessed at.
//
// Params is the only home of the stage's defaults: the node declares its parameters from it
// (visit); the experiments and benchmarks construct vision::BlobDetectorParams from Params{}.detector.
//
//   blob_detector::BlobDetector d(blob_detector::Params{});
//   if (auto det = d.process({pixels, size, 640, 480, 640, true})) ... det->blobs ...
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>

#include "fires/vision/blob_detector.hpp"

namespace fires::blob_detector {

struct Params {
  vision::BlobDetectorParams detector;

  /// Calls v(name, field, doc) for every parameter, in the order the node declares them.
  template <class V>
  void visit(V&& v) {
    auto& d = detector;
    v("threshold", d.threshold,
      "fixed threshold, DN (0 = automatic: background + max(threshold_sigma·noise, min_contrast))");
    v("threshold_sigma", d.threshold_sigma, "automatic threshold in background noise σ");
    v("min_contrast", d.min_contrast, "automatic threshold at least this above the background, DN");
    v("min_area", d.min_area, "smallest blob, pixels above the threshold");
    v("max_area", d.max_area, "largest blob, pixels above the threshold");
    v("max_aspect", d.max_aspect, "largest ratio of the principal axes (blobs of ≥ 5 px)");
    v("min_peak", d.min_peak, "smallest peak above the background, DN (0 = any)");
    v("min_compactness", d.min_compactness, "smallest pixel count / moment-ellipse area (blobs of ≥ 5 px)");
    v("max_blobs", d.max_blobs, "blobs per frame at most (the brightest are kept)");
    v("electrons_per_dn", d.electrons_per_dn,
      "sensor gain for the shot-noise term of the covariance (0 = background noise only)");
    v("deblend", d.deblend, "split overlapping spots (local maxima, elongation)");
    v("split_excess", d.split_excess, "elongation λ1 − λ2 (px²) beyond which a spot is split in two");
    v("refine_iterations", d.refine_iterations, "aperture refinement steps (0 = thresholded centroid, biased)");
  }
  /// Throws std::invalid_argument naming the first bad value.
  void validate() const { detector.validate(); }
};

/// One frame as received: pixel buffer, its size in bytes, geometry and whether it is 8-bit gray.
struct Image {
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
  int width = 0, height = 0, stride = 0;
  bool gray8 = true;
};

/// Flags of a detected blob (fires.msgs.BlobList flags).
inline std::uint8_t blob_flags(const vision::DetectedBlob& b) {
  return static_cast<std::uint8_t>((b.saturated ? 1u : 0u) | (b.blended ? 2u : 0u));
}

class BlobDetector {
 public:
  /// Throws std::invalid_argument for bad params.
  explicit BlobDetector(const Params& p);
  /// The blobs of a frame, brightest first; std::nullopt when the frame is not a complete 8-bit
  /// gray image (no data, zero size, stride below the width, buffer shorter than the rows).
  std::optional<vision::Detection> process(const Image& f);
  /// Frames refused so far.
  std::uint64_t refused() const { return refused_; }

 private:
  vision::BlobDetector det_;
  std::uint64_t refused_ = 0;
};

}  // namespace fires::blob_detector
