// fires-bench-frame-source: a camera stand-in for benchmarks — CameraFrame messages of
// width x height Gray8 pixels at a fixed rate, cheap to produce (one memcpy of a prepared
// pattern per frame), so the benchmark measures the consumer, not the producer.
#include <cstring>

#include "fires/graph_file/run_node.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/node.hpp"

int main(int argc, char** argv) {
  using namespace fires;
  using namespace fires::runtime;
  NodeInterface iface("bench_frame_source", "emits Gray8 CameraFrame messages at a fixed rate (benchmark load)");
  iface.output<msgs::CameraFrame>("frame", "frames; envelope source_ns = exposure start")
      .param("rate_hz", 120.0, "frames per second")
      .param("count", 0, "frames to emit, then finish (0 = until stopped)")
      .param("width", 640, "pixels per row")
      .param("height", 480, "rows")
      .param("camera_id", "left", "camera name in the frames");
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    const double rate = node.param<double>("rate_hz");
    const auto count = node.param<std::int64_t>("count");
    const auto w = node.param<std::int64_t>("width"), h = node.param<std::int64_t>("height");
    const auto id = node.param<std::string>("camera_id");
    if (rate <= 0 || rate > 1e5) throw std::invalid_argument("rate_hz must be in (0, 1e5]");
    if (w <= 0 || h <= 0 || w * h > (64 << 20)) throw std::invalid_argument("width x height must be in (0, 64 Mpx]");
    auto pattern = std::make_shared<std::vector<std::uint8_t>>(static_cast<std::size_t>(w * h));
    for (std::size_t i = 0; i < pattern->size(); ++i) (*pattern)[i] = static_cast<std::uint8_t>(i * 7 + i / 640);
    auto out = node.output<msgs::CameraFrame>("frame");
    auto emitted = std::make_shared<std::int64_t>(0);
    node.on_start([&node, out, rate, count, w, h, id, pattern, emitted]() mutable {
      node.every(1.0 / rate, [&node, out, count, w, h, id, pattern, emitted]() mutable {
        auto& b = out.builder();
        const auto t = now_ns();
        std::uint8_t* px = nullptr;
        b.ForceVectorAlignment(pattern->size(), 1, 16);  // data: [ubyte] (force_align: 16)
        const auto data = b.CreateUninitializedVector(pattern->size(), &px);
        std::memcpy(px, pattern->data(), pattern->size());
        px[0] = static_cast<std::uint8_t>(*emitted);  // frames differ
        const auto cam = b.CreateString(id);
        msgs::CameraFrameBuilder fb(b);
        fb.add_camera_id(cam);
        fb.add_frame_index(static_cast<std::uint64_t>(*emitted));
        fb.add_width(static_cast<std::uint32_t>(w));
        fb.add_height(static_cast<std::uint32_t>(h));
        fb.add_stride(static_cast<std::uint32_t>(w));
        fb.add_exposure_start_ns(t);
        fb.add_data(data);
        out.publish(fb.Finish(), t);
        if (++*emitted == count) node.stop(0);
      });
    });
  });
}
