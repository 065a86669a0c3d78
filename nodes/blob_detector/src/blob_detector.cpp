#include "fires/blob_detector/blob_detector.hpp"

namespace fires::blob_detector {

BlobDetector::BlobDetector(const Params& p) : det_(p.detector) {}  // validates

std::optional<vision::Detection> BlobDetector::process(const Image& f) {
  const std::size_t need =
      f.height > 0 ? static_cast<std::size_t>(f.stride) * static_cast<std::size_t>(f.height - 1) + f.width : 0;
  if (!f.gray8 || !f.data || f.width <= 0 || f.height <= 0 || f.stride < f.width || f.size < need) {
    ++refused_;
    return std::nullopt;
  }
  return det_.detect(f.data, f.width, f.height, f.stride);
}

}  // namespace fires::blob_detector
