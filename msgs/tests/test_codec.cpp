// Every message family: object-API round trip, verification by type and by name, JSON,
// schema hashes, and rejection of truncated and corrupted buffers.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstring>
#include <random>
#include <set>

#include <nlohmann/json.hpp>

#include "fires/msgs/schema.hpp"

namespace m = fires::msgs;

namespace {

template <m::Message T>
std::vector<std::uint8_t> pack(const typename T::NativeTableType& obj) {
  flatbuffers::FlatBufferBuilder b;
  b.Finish(T::Pack(b, &obj));
  return {b.GetBufferPointer(), b.GetBufferPointer() + b.GetSize()};
}

/// Buffer copy with 8-byte alignment, as the runtime guarantees for received frames.
struct Aligned {
  explicit Aligned(const std::vector<std::uint8_t>& v, std::size_t n) : words((n + 7) / 8 + 1), size(n) {
    std::memcpy(words.data(), v.data(), n);
  }
  const std::uint8_t* data() const { return reinterpret_cast<const std::uint8_t*>(words.data()); }
  std::vector<std::uint64_t> words;
  std::size_t size;
};

template <m::Message T>
void check_family(const typename T::NativeTableType& obj) {
  const std::string name(m::type_name<T>());
  CAPTURE(name);
  const auto bytes = pack<T>(obj);
  const Aligned a(bytes, bytes.size());
  REQUIRE(m::verify<T>(a.data(), a.size));
  REQUIRE(m::verify_by_name(name, a.data(), a.size));
  // Round trip through the object API reproduces every field.
  const std::unique_ptr<typename T::NativeTableType> back(flatbuffers::GetRoot<T>(a.data())->UnPack());
  CHECK(*back == obj);
  // JSON is valid and names the fields.
  const auto j = nlohmann::json::parse(m::to_json(name, a.data(), a.size));
  CHECK(j.is_object());
  CHECK(m::schema_hash(name) != 0);
  CHECK(m::schema_hash<T>() == m::schema_hash(name));
  CHECK_FALSE(m::schema_text(name).empty());
  // Every truncation that loses data is rejected. The builder may end a buffer with up to 7
  // bytes of alignment padding; dropping only padding loses nothing and may verify.
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    const Aligned t(bytes, n);
    CAPTURE(n);
    const bool only_padding_lost =
        bytes.size() - n < 8 &&
        std::all_of(bytes.begin() + static_cast<std::ptrdiff_t>(n), bytes.end(), [](std::uint8_t b) { return b == 0; });
    if (only_padding_lost) continue;
    CHECK_FALSE(m::verify<T>(t.data(), t.size));
    CHECK_FALSE(m::verify_by_name(name, t.data(), t.size));
  }
  // Random corruption never crashes the verifier; what it accepts is safe to print.
  std::mt19937 rng(42);
  for (int k = 0; k < 2000; ++k) {
    auto c = bytes;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int f = 0; f < flips; ++f) c[rng() % c.size()] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
    const Aligned x(c, c.size());
    // The reflection verifier may be stricter than the generated one; each must only accept
    // buffers that are safe to read with its own accessors.
    if (m::verify<T>(x.data(), x.size))
      (void)std::unique_ptr<typename T::NativeTableType>(flatbuffers::GetRoot<T>(x.data())->UnPack());
    if (m::verify_by_name(name, x.data(), x.size)) (void)m::to_json(name, x.data(), x.size);
  }
}

m::Vec3 v3(double x, double y, double z) { return m::Vec3(x, y, z); }

}  // namespace

TEST_CASE("every message family round-trips and rejects damage") {
  SUBCASE("CameraFrame") {
    m::CameraFrameT f;
    f.camera_id = "left";
    f.frame_index = 77;
    f.width = 4;
    f.height = 2;
    f.stride = 4;
    f.exposure_start_ns = 123456789;
    f.exposure_s = 0.004;
    f.gain = 2;
    f.dropped_before = 1;
    f.data = {1, 2, 3, 4, 5, 6, 7, 8};
    check_family<m::CameraFrame>(f);
  }
  SUBCASE("BlobList") {
    m::BlobListT b;
    b.camera_id = "right";
    b.frame_index = 3;
    b.width = 640;
    b.height = 480;
    b.threshold = 40;
    b.blobs = {m::Blob(m::Vec2(10.5, 20.25), m::Cov2(0.01, 0, 0.02), 12, 200),
               m::Blob(m::Vec2(100, 200), m::Cov2(0.03, 0.001, 0.03), 8, 150)};
    b.rejected = 2;
    check_family<m::BlobList>(b);
  }
  SUBCASE("StereoMatches") {
    m::StereoMatchesT s;
    s.left_frame_index = 1;
    s.right_frame_index = 1;
    s.time_offset_s = 0.001;
    s.left_blobs = {m::Blob(m::Vec2(1, 2), m::Cov2(1, 0, 1), 3, 4)};
    s.right_blobs = {m::Blob(m::Vec2(5, 2), m::Cov2(1, 0, 1), 3, 4)};
    s.matches = {m::StereoMatch(0, 0, 0.2, 0.9, 0)};
    check_family<m::StereoMatches>(s);
  }
  SUBCASE("LedPoints3D") {
    m::LedPoints3DT p;
    p.method = m::TriangulationMethod::Midpoint;
    p.points = {m::LedPoint(v3(0.1, 0.2, 0.7), m::Cov3(1e-6, 0, 0, 1e-6, 0, 4e-6), 0.05, 0, 1, 2)};
    check_family<m::LedPoints3D>(p);
  }
  SUBCASE("PenPose") {
    m::PenPoseT p;
    p.tip = std::make_unique<m::Vec3>(v3(0.01, 0.02, 0.6));
    p.direction = std::make_unique<m::Vec3>(v3(0, -1, 0));
    p.tip_covariance = std::make_unique<m::Cov3>(1e-6, 0, 0, 1e-6, 0, 1e-5);
    p.visible_mask = 0b1011;
    p.residual = 0.0002;
    p.pitch = 0.1;
    p.roll = -0.2;
    p.velocity = std::make_unique<m::Vec3>(v3(0.1, 0, 0));
    p.source = m::PoseSource::DeadReckoned;
    p.since_vision_s = 0.05;
    p.leds = {v3(0, 0, 0.6), v3(0, 0.07, 0.6)};
    p.confidence = 0.5;
    check_family<m::PenPose>(p);
  }
  SUBCASE("ImuSample") {
    m::ImuSampleT s;
    s.counter = 255;
    s.accel_raw = std::make_unique<m::Int16x3>(1, -2, 1024);
    s.gyro_raw = std::make_unique<m::Int16x3>(-32768, 32767, 0);
    s.mag_raw = std::make_unique<m::Int16x3>(100, 200, 300);
    s.accel = std::make_unique<m::Vec3>(v3(0, 0, 9.81));
    s.gyro = std::make_unique<m::Vec3>(v3(0.1, 0.2, 0.3));
    s.mag = std::make_unique<m::Vec3>(v3(2e-5, 0, 4e-5));
    s.host_receive_ns = 99;
    s.device_ns = 98;
    s.pitch = 0.3;
    s.roll = 0.4;
    s.lost_before = 2;
    check_family<m::ImuSample>(s);
  }
  SUBCASE("PenEvent") {
    m::PenEventT e;
    e.kind = m::PenEventKind::ToolSelected;
    e.buttons = 0b0101;
    e.changed = 0b0100;
    e.tool = m::Tool::Glue;
    e.counter = 9;
    e.text = "glue";
    check_family<m::PenEvent>(e);
  }
  SUBCASE("Stroke") {
    m::StrokeT s;
    s.stroke_id = 4;
    s.points = {v3(0, 0, 0.5), v3(0.001, 0, 0.5)};
    s.times_ns = {1000, 2000};
    s.confidence = {1.0f, 0.5f};
    s.preview = true;
    s.tool = m::Tool::Draw;
    check_family<m::Stroke>(s);
  }
  SUBCASE("SmoothedCurve") {
    m::SmoothedCurveT c;
    c.stroke_id = 4;
    c.points = {v3(0, 0, 0.5), v3(0.002, 0, 0.5)};
    c.spacing = 0.002;
    c.sharp = true;
    c.control_points = {v3(0, 0, 0.5), v3(0.001, 0.001, 0.5), v3(0.002, 0, 0.5), v3(0.003, 0, 0.5)};
    c.knots = {0, 0, 0, 0, 1, 1, 1, 1};
    c.rms_residual = 1e-4;
    check_family<m::SmoothedCurve>(c);
  }
  SUBCASE("PolylineMesh") {
    m::PolylineMeshT pm;
    pm.revision = 2;
    pm.vertices = {v3(0, 0, 0), v3(1, 0, 0), v3(1, 1, 0)};
    auto curve = std::make_unique<m::PolylineT>();
    curve->id = 7;
    curve->vertices = {0, 1, 2};
    curve->sharp = true;
    pm.curves.push_back(std::move(curve));
    auto face = std::make_unique<m::PolylineFaceT>();
    face->curves = {0, -1};
    pm.faces.push_back(std::move(face));
    check_family<m::PolylineMesh>(pm);
  }
  SUBCASE("SurfaceMesh") {
    m::SurfaceMeshT s;
    s.revision = 3;
    s.source_revision = 2;
    s.vertices = {v3(0, 0, 0), v3(1, 0, 0), v3(0, 1, 0)};
    s.normals = {v3(0, 0, 1), v3(0, 0, 1), v3(0, 0, 1)};
    s.triangles = {0, 1, 2};
    s.quality = {0.1f, 0.2f, 0.3f};
    s.method = "coons";
    check_family<m::SurfaceMesh>(s);
  }
  SUBCASE("Command") {
    m::CommandT c;
    c.target = "iss_editor";
    c.name = "undo";
    auto kv = std::make_unique<m::KeyValueT>();
    kv->key = "steps";
    kv->value = "2";
    c.args.push_back(std::move(kv));
    check_family<m::Command>(c);
  }
  SUBCASE("Diagnostic") {
    m::DiagnosticT d;
    d.severity = m::Severity::Warning;
    d.code = "input_timeout";
    d.text = "no message for 2 s";
    d.subject = "in";
    check_family<m::Diagnostic>(d);
  }
  SUBCASE("Stats") {
    m::StatsT s;
    s.node = "relay";
    s.pid = 1234;
    s.instance = 42;
    s.uptime_s = 3.5;
    s.state = "running";
    auto t = std::make_unique<m::TopicStatsT>();
    t->name = "in";
    t->topic = "counter/out";
    t->direction = m::TopicDirection::Input;
    t->type_name = "fires.msgs.Counter";
    t->messages = 10;
    t->latency_p50_s = 1e-4;
    s.topics.push_back(std::move(t));
    check_family<m::Stats>(s);
  }
  SUBCASE("GroundTruth") {
    m::GroundTruthT g;
    g.time_ns = 5;
    g.frame_index = 6;
    g.camera_id = "left";
    g.tip = std::make_unique<m::Vec3>(v3(0, 0, 0.5));
    g.orientation = std::make_unique<m::Quat>(1, 0, 0, 0);
    g.leds = {v3(0, 0, 0.5), v3(0.07, 0, 0.5), v3(0.11, 0, 0.5), v3(0.16, 0, 0.5)};
    g.visible_left = 0b1111;
    g.visible_right = 0b0111;
    g.pixels_left = {m::Vec2(320, 240)};
    g.drawing = true;
    check_family<m::GroundTruth>(g);
  }
  SUBCASE("Counter") {
    m::CounterT c;
    c.value = 5;
    c.source_value = 2;
    c.hops = 1;
    c.padding = {9, 9, 9};
    check_family<m::Counter>(c);
  }
  SUBCASE("Envelope") {
    m::EnvelopeT e;
    e.type_name = "fires.msgs.Counter";
    e.schema_hash = 0x1234;
    e.seq = 9;
    e.source_ns = 1;
    e.publish_ns = 2;
    e.origin = "counter";
    e.instance = 77;
    check_family<m::Envelope>(e);
  }
}

TEST_CASE("schema hashes tell types apart and are stable within a build") {
  std::set<std::uint64_t> hashes;
  for (const auto& name : m::message_type_names()) {
    const auto h = m::schema_hash(name);
    CHECK(h != 0);
    hashes.insert(h);
  }
  CHECK(hashes.size() == m::message_type_names().size());
  CHECK(m::schema_hash("fires.msgs.NoSuchType") == 0);
  CHECK(m::qualify_type_name("PenPose").value() == "fires.msgs.PenPose");
  CHECK_FALSE(m::qualify_type_name("Vec3").has_value());  // a struct is not a message
}

TEST_CASE("JSON summarises large arrays and picks fields") {
  m::CameraFrameT f;
  f.camera_id = "left";
  f.width = 640;
  f.height = 480;
  f.data.assign(640 * 480, 10);
  f.data[5] = 255;
  const auto bytes = pack<m::CameraFrame>(f);
  const Aligned a(bytes, bytes.size());
  auto j = nlohmann::json::parse(m::to_json("CameraFrame", a.data(), a.size));
  CHECK(j["data"]["length"] == 640 * 480);
  CHECK(j["data"]["max"] == 255);
  CHECK(j["data"]["min"] == 10);
  m::JsonOptions full;
  full.max_array = 0;
  j = nlohmann::json::parse(m::to_json("CameraFrame", a.data(), a.size, full));
  CHECK(j["data"].size() == 640 * 480);
  m::JsonOptions pick;
  pick.fields = {"width", "camera_id"};
  j = nlohmann::json::parse(m::to_json("CameraFrame", a.data(), a.size, pick));
  CHECK(j.size() == 2);
  CHECK(j["camera_id"] == "left");
}

TEST_CASE("JSON prints enums by name and non-finite numbers as null") {
  m::PenPoseT p;
  p.source = m::PoseSource::Fused;
  p.residual = std::numeric_limits<double>::quiet_NaN();
  const auto bytes = pack<m::PenPose>(p);
  const Aligned a(bytes, bytes.size());
  const auto j = nlohmann::json::parse(m::to_json("PenPose", a.data(), a.size));
  CHECK(j["source"] == "Fused");
  CHECK(j["residual"].is_null());
}

TEST_CASE("empty vectors of 8-byte structs verify wherever FlatBuffers put them") {
  // FlatBuffers does not align an empty vector, so its (element-less) data may sit at 4 mod 8;
  // a message with no blobs or no matches must still be accepted. Every mix of empty and
  // non-empty vectors, with and without the optional structs, shifts where they land.
  int checked = 0;
  for (int nl = 0; nl < 3; ++nl)
    for (int nr = 0; nr < 3; ++nr)
      for (int nm = 0; nm < 3; ++nm)
        for (int with_prior = 0; with_prior < 2; ++with_prior) {
          CAPTURE(nl);
          CAPTURE(nr);
          CAPTURE(nm);
          CAPTURE(with_prior);
          flatbuffers::FlatBufferBuilder b;
          const std::vector<m::Blob> lb(static_cast<std::size_t>(nl)), rb(static_cast<std::size_t>(nr));
          std::vector<m::StereoMatch> sm;
          for (int i = 0; i < nm; ++i) sm.emplace_back(0, 0, 0.1, 0.5, static_cast<std::int16_t>(i));
          const auto vl = b.CreateVectorOfStructs(lb);
          const auto vr = b.CreateVectorOfStructs(rb);
          const auto vm = b.CreateVectorOfStructs(sm);
          m::StereoMatchesBuilder mb(b);
          mb.add_left_blobs(vl);
          mb.add_right_blobs(vr);
          mb.add_matches(vm);
          mb.add_unaligned_blobs(3);
          const m::Vec3 dir(0, -1, 0), pt(0, 0, 0.5);
          if (with_prior) {
            mb.add_direction_prior(&dir);
            mb.add_prior_point(&pt);
          }
          mb.add_prior_source(1);
          b.Finish(mb.Finish());
          const std::vector<std::uint8_t> bytes(b.GetBufferPointer(), b.GetBufferPointer() + b.GetSize());
          const Aligned a(bytes, bytes.size());
          CHECK(m::verify<m::StereoMatches>(a.data(), a.size));
          CHECK(m::verify_by_name("fires.msgs.StereoMatches", a.data(), a.size));
          const auto* root = flatbuffers::GetRoot<m::StereoMatches>(a.data());
          CHECK(root->left_blobs()->size() == static_cast<unsigned>(nl));
          CHECK(root->matches()->size() == static_cast<unsigned>(nm));
          ++checked;
        }
  CHECK(checked == 54);
}
