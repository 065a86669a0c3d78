// fires-blob-detector: CameraFrame → BlobList (sub-pixel centroids with covariance). Message ↔
// struct conversion and wiring only; the stage is fires/blob_detector/blob_detector.hpp.
#include "fires/blob_detector/blob_detector.hpp"
#include "fires/graph_file/run_node.hpp"
#include "fires/runtime/node.hpp"
#include "fires/runtime/params.hpp"

int main(int argc, char** argv) {
  using namespace fires;
  using namespace fires::runtime;
  namespace m = fires::msgs;
  NodeInterface iface("blob_detector",
                      "finds the bright IR spots of a camera frame: sub-pixel centroids, covariance, area, peak");
  iface.input<m::CameraFrame>("frames", "8-bit gray frames")
      .output<m::BlobList>("blobs", "blobs of each frame, brightest first; source_ns = the frame's");
  declare_params<blob_detector::Params>(iface);
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    auto det = std::make_shared<blob_detector::BlobDetector>(read_params<blob_detector::Params>(node));
    auto out = node.output<m::BlobList>("blobs");
    node.on_message<m::CameraFrame>("frames", [&node, det, out](const Message<m::CameraFrame>& msg) mutable {
      const auto& f = msg.msg;
      const auto d = det->process({f.data() ? f.data()->data() : nullptr, f.data() ? f.data()->size() : 0,
                                   static_cast<int>(f.width()), static_cast<int>(f.height()),
                                   static_cast<int>(f.stride()), f.format() == m::PixelFormat::Gray8});
      if (!d) {
        if (det->refused() == 1)
          node.diagnostic(m::Severity::Error, "bad_frame",
                          "frame " + std::to_string(f.frame_index()) + " is not a complete 8-bit gray image; dropped",
                          f.camera_id() ? f.camera_id()->str() : "");
        return;
      }
      auto& b = out.builder();
      std::vector<m::Blob> blobs;
      std::vector<double> flux;
      std::vector<std::uint8_t> flags;
      blobs.reserve(d->blobs.size());
      for (const auto& x : d->blobs) {
        blobs.emplace_back(m::Vec2(x.centroid.x(), x.centroid.y()),
                           m::Cov2(x.covariance(0, 0), x.covariance(0, 1), x.covariance(1, 1)), x.area, x.peak);
        flux.push_back(x.flux);
        flags.push_back(blob_detector::blob_flags(x));
      }
      const auto root = m::CreateBlobListDirect(
          b, f.camera_id() ? f.camera_id()->c_str() : "", f.frame_index(), f.width(), f.height(), d->threshold, &blobs,
          d->rejected, f.exposure_start_ns(), f.exposure_s(), d->background, d->noise, d->truncated, &flux, &flags);
      out.publish(root, msg.info.source_ns);
    });
  });
}
