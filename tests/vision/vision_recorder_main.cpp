// fires-test-vision-recorder: a test sink that records what the vision nodes publish (frame
// metadata and pixel checksums, blob lists, ground truth, envelope times) and writes it as one
// JSON document at exit (temp file + rename), for the integration tests to check.
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "fires/graph_file/run_node.hpp"
#include "fires/runtime/node.hpp"

using nlohmann::json;

namespace {
json v2(const fires::msgs::Vec2* v) { return v ? json::array({v->x(), v->y()}) : json(); }
json envelope(const fires::runtime::MessageInfo& i) {
  return {{"seq", i.seq}, {"source_ns", i.source_ns}, {"publish_ns", i.publish_ns}, {"receive_ns", i.receive_ns}};
}
}  // namespace

int main(int argc, char** argv) {
  using namespace fires;
  using namespace fires::runtime;
  namespace m = fires::msgs;
  NodeInterface iface("vision_recorder", "records camera frames, blob lists and ground truth as JSON (tests)");
  iface.input<m::CameraFrame>("frames", "camera frames", false)
      .input<m::CameraFrame>("frames_b", "camera frames of a second camera", false)
      .input<m::BlobList>("blobs", "blob lists", false)
      .input<m::BlobList>("blobs_b", "blob lists of a second camera", false)
      .input<m::GroundTruth>("truth", "ground truth", false)
      .input<m::GroundTruth>("truth_b", "ground truth of a second camera", false)
      .param("out", "", "JSON file written at exit");
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    const auto path = node.param<std::string>("out");
    if (path.empty()) throw std::invalid_argument("out must name a file");
    auto doc = std::make_shared<json>(json::object());
    for (const char* k : {"frames", "frames_b", "blobs", "blobs_b", "truth", "truth_b"}) (*doc)[k] = json::array();
    for (const std::string in : {"frames", "frames_b"})
      node.on_message<m::CameraFrame>(in, [doc, in](const Message<m::CameraFrame>& msg) {
        const auto& f = msg.msg;
        std::uint64_t sum = 0;
        json head = json::array();
        if (f.data()) {
          for (auto b : *f.data()) sum += b;
          for (std::size_t i = 0; i < std::min<std::size_t>(8, f.data()->size()); ++i)
            head.push_back(f.data()->Get(static_cast<flatbuffers::uoffset_t>(i)));
        }
        (*doc)[in].push_back({{"env", envelope(msg.info)},
                              {"camera_id", f.camera_id() ? f.camera_id()->str() : ""},
                              {"frame_index", f.frame_index()},
                              {"width", f.width()},
                              {"height", f.height()},
                              {"stride", f.stride()},
                              {"exposure_start_ns", f.exposure_start_ns()},
                              {"exposure_s", f.exposure_s()},
                              {"dropped_before", f.dropped_before()},
                              {"bytes", f.data() ? f.data()->size() : 0},
                              // Alignment of the pixels relative to the payload start (what the publisher controls).
                              {"aligned16", f.data() && (f.data()->data() - msg.info.payload) % 16 == 0},
                              {"sum", sum},
                              {"head", head}});
      });
    for (const std::string in : {"blobs", "blobs_b"})
      node.on_message<m::BlobList>(in, [doc, in](const Message<m::BlobList>& msg) {
        const auto& b = msg.msg;
        json blobs = json::array();
        if (b.blobs())
          for (const auto* x : *b.blobs())
            blobs.push_back({x->centroid().x(), x->centroid().y(), x->covariance().xx(), x->covariance().xy(),
                             x->covariance().yy(), x->area(), x->peak()});
        (*doc)[in].push_back({{"env", envelope(msg.info)},
                              {"camera_id", b.camera_id() ? b.camera_id()->str() : ""},
                              {"frame_index", b.frame_index()},
                              {"width", b.width()},
                              {"height", b.height()},
                              {"threshold", b.threshold()},
                              {"exposure_start_ns", b.exposure_start_ns()},
                              {"rejected", b.rejected()},
                              {"truncated", b.truncated()},
                              {"flux_count", b.flux() ? b.flux()->size() : 0},
                              {"blobs", blobs}});
      });
    for (const std::string in : {"truth", "truth_b"})
      node.on_message<m::GroundTruth>(in, [doc, in](const Message<m::GroundTruth>& msg) {
        const auto& t = msg.msg;
        auto list = [](const flatbuffers::Vector<const m::Vec2*>* v) {
          json a = json::array();
          if (v)
            for (const auto* p : *v) a.push_back({p->x(), p->y()});
          return a;
        };
        json leds = json::array();
        if (t.leds())
          for (const auto* p : *t.leds()) leds.push_back({p->x(), p->y(), p->z()});
        (*doc)[in].push_back(
            {{"env", envelope(msg.info)},
             {"camera_id", t.camera_id() ? t.camera_id()->str() : ""},
             {"frame_index", t.frame_index()},
             {"time_ns", t.time_ns()},
             {"motion_time_s", t.motion_time_s()},
             {"exposure_start_ns", t.exposure_start_ns()},
             {"visible_left", t.visible_left()},
             {"visible_right", t.visible_right()},
             {"pixels_left", list(t.pixels_left())},
             {"pixels_right", list(t.pixels_right())},
             {"interference", list(t.interference())},
             {"interference_kind", t.interference_kind() ? json(std::vector<int>(t.interference_kind()->begin(),
                                                                                 t.interference_kind()->end()))
                                                         : json::array()},
             {"leds", leds},
             {"tip", t.tip() ? json::array({t.tip()->x(), t.tip()->y(), t.tip()->z()}) : json()},
             {"tip_left", v2(t.tip_left())}});
      });
    node.on_stop([&node, doc, path] {
      (*doc)["graph_start_ns"] = node.graph_start_ns();
      const std::string tmp = path + ".tmp";
      {
        std::ofstream f(tmp);
        f << doc->dump() << "\n";
      }
      std::filesystem::rename(tmp, path);
    });
  });
}
