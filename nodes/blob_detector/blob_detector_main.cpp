// fires-blob-detector: CameraFrame → BlobList (sub-pixel centroids with covariance). Wiring only;
// the algorithm is fires::vision::BlobDetector (lib/).
#include "fires/graph_file/run_node.hpp"
#include "fires/runtime/node.hpp"
#include "fires/vision/blob_detector.hpp"

int main(int argc, char** argv) {
  using namespace fires;
  using namespace fires::runtime;
  namespace m = fires::msgs;
  NodeInterface iface("blob_detector",
                      "finds the bright IR spots of a camera frame: sub-pixel centroids, covariance, area, peak");
  iface.input<m::CameraFrame>("frames", "8-bit gray frames")
      .output<m::BlobList>("blobs", "blobs of each frame, brightest first; source_ns = the frame's")
      .param("threshold", 0.0,
             "fixed threshold, DN (0 = automatic: background + max(threshold_sigma·noise, min_contrast))")
      .param("threshold_sigma", 6.0, "automatic threshold in background noise σ")
      .param("min_contrast", 10.0, "automatic threshold at least this above the background, DN")
      .param("min_area", 1, "smallest blob, pixels above the threshold")
      .param("max_area", 2000, "largest blob, pixels above the threshold")
      .param("max_aspect", 4.0, "largest ratio of the principal axes (blobs of ≥ 5 px)")
      .param("min_peak", 0.0, "smallest peak above the background, DN (0 = any)")
      .param("min_compactness", 0.3, "smallest pixel count / moment-ellipse area (blobs of ≥ 5 px)")
      .param("max_blobs", 16, "blobs per frame at most (the brightest are kept)")
      .param("electrons_per_dn", 0.0,
             "sensor gain for the shot-noise term of the covariance (0 = background noise only)")
      .param("deblend", true, "split overlapping spots (local maxima, elongation)")
      .param("split_excess", 1.0, "elongation λ1 − λ2 (px²) beyond which a spot is split in two")
      .param("refine_iterations", 40, "aperture refinement steps (0 = thresholded centroid, biased)");
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    vision::BlobDetectorParams p;
    p.threshold = node.param<double>("threshold");
    p.threshold_sigma = node.param<double>("threshold_sigma");
    p.min_contrast = node.param<double>("min_contrast");
    p.min_area = static_cast<int>(node.param<std::int64_t>("min_area"));
    p.max_area = static_cast<int>(node.param<std::int64_t>("max_area"));
    p.max_aspect = node.param<double>("max_aspect");
    p.min_peak = node.param<double>("min_peak");
    p.min_compactness = node.param<double>("min_compactness");
    p.max_blobs = static_cast<int>(node.param<std::int64_t>("max_blobs"));
    p.electrons_per_dn = node.param<double>("electrons_per_dn");
    p.deblend = node.param<bool>("deblend");
    p.split_excess = node.param<double>("split_excess");
    p.refine_iterations = static_cast<int>(node.param<std::int64_t>("refine_iterations"));
    auto det = std::make_shared<vision::BlobDetector>(p);  // validates (std::invalid_argument → exit 2)
    auto out = node.output<m::BlobList>("blobs");
    auto bad = std::make_shared<std::uint64_t>(0);
    node.on_message<m::CameraFrame>("frames", [&node, det, out, bad](const Message<m::CameraFrame>& msg) mutable {
      const auto& f = msg.msg;
      const auto* data = f.data();
      const std::size_t need = static_cast<std::size_t>(f.stride()) * (f.height() ? f.height() - 1 : 0) + f.width();
      if (f.format() != m::PixelFormat::Gray8 || !data || f.width() == 0 || f.height() == 0 || f.stride() < f.width() ||
          data->size() < need) {
        if ((*bad)++ == 0)
          node.diagnostic(m::Severity::Error, "bad_frame",
                          "frame " + std::to_string(f.frame_index()) + " is not a complete 8-bit gray image; dropped",
                          f.camera_id() ? f.camera_id()->str() : "");
        return;
      }
      const auto d = det->detect(data->data(), static_cast<int>(f.width()), static_cast<int>(f.height()),
                                 static_cast<int>(f.stride()));
      auto& b = out.builder();
      std::vector<m::Blob> blobs;
      std::vector<double> flux;
      std::vector<std::uint8_t> flags;
      blobs.reserve(d.blobs.size());
      for (const auto& x : d.blobs) {
        blobs.emplace_back(m::Vec2(x.centroid.x(), x.centroid.y()),
                           m::Cov2(x.covariance(0, 0), x.covariance(0, 1), x.covariance(1, 1)), x.area, x.peak);
        flux.push_back(x.flux);
        flags.push_back(static_cast<std::uint8_t>((x.saturated ? 1u : 0u) | (x.blended ? 2u : 0u)));
      }
      const auto root = m::CreateBlobListDirect(
          b, f.camera_id() ? f.camera_id()->c_str() : "", f.frame_index(), f.width(), f.height(), d.threshold, &blobs,
          d.rejected, f.exposure_start_ns(), f.exposure_s(), d.background, d.noise, d.truncated, &flux, &flags);
      out.publish(root, msg.info.source_ns);
    });
  });
}
