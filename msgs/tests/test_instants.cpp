// remap_instants: every `_ns` instant of a payload moves, nothing else changes, unset instants stay
// unset (the replay's re-timing of recorded payloads, fires/msgs/instants.hpp).
#include <doctest/doctest.h>

#include <cstring>

#include "fires/msgs/instants.hpp"
#include "fires/msgs/schema.hpp"

namespace m = fires::msgs;

namespace {

/// An 8-byte aligned copy of a finished buffer, as the replay holds a recorded payload.
template <m::Message T>
std::vector<std::uint64_t> packed(const typename T::NativeTableType& obj, std::size_t& size) {
  flatbuffers::FlatBufferBuilder b;
  b.Finish(T::Pack(b, &obj));
  size = b.GetSize();
  std::vector<std::uint64_t> words((size + 7) / 8);
  std::memcpy(words.data(), b.GetBufferPointer(), size);
  return words;
}

template <m::Message T>
typename T::NativeTableType remapped(const typename T::NativeTableType& in, std::int64_t offset, std::size_t& n) {
  std::size_t size = 0;
  auto words = packed<T>(in, size);
  auto* p = reinterpret_cast<std::uint8_t*>(words.data());
  n = m::remap_instants(m::type_name<T>(), p, size, [offset](std::int64_t t) { return t + offset; });
  REQUIRE(m::verify_by_name(m::type_name<T>(), p, size));
  typename T::NativeTableType out;
  flatbuffers::GetRoot<T>(p)->UnPackTo(&out);
  return out;
}

}  // namespace

TEST_CASE("remap_instants moves a BlobList's exposure start and nothing else") {
  m::BlobListT b;
  b.camera_id = "left";
  b.frame_index = 17;
  b.exposure_start_ns = 1'000'000'123;
  b.exposure_s = 0.004;
  b.blobs.emplace_back(m::Vec2(1.5, 2.5), m::Cov2(0.1, 0, 0.1), 20.0, 180.0);
  std::size_t n = 0;
  const auto r = remapped<m::BlobList>(b, 5'000'000'000, n);
  CHECK(n == 1);
  CHECK(r.exposure_start_ns == 6'000'000'123);
  CHECK(r.frame_index == 17);
  CHECK(r.exposure_s == 0.004);
  CHECK(r.camera_id == "left");
  REQUIRE(r.blobs.size() == 1);
  CHECK(r.blobs[0].centroid().x() == 1.5);
}

TEST_CASE("remap_instants moves both IMU instants, by a negative offset too; counters and values stay") {
  m::ImuSampleT s;
  s.host_receive_ns = 42'000'000'000;
  s.device_ns = 41'999'000'000;
  s.sample_index = 99;
  s.pitch = 0.3;
  std::size_t n = 0;
  const auto r = remapped<m::ImuSample>(s, -40'000'000'000, n);
  CHECK(n == 2);
  CHECK(r.host_receive_ns == 2'000'000'000);
  CHECK(r.device_ns == 1'999'000'000);
  CHECK(r.sample_index == 99);
  CHECK(r.pitch == 0.3);
}

TEST_CASE("remap_instants moves every element of a _ns vector, keeps unset instants unset") {
  m::StrokeT s;
  s.stroke_id = 3;
  s.times_ns = {10, 20, 0, 40};
  s.points = {m::Vec3(0, 0, 0), m::Vec3(1, 0, 0), m::Vec3(2, 0, 0), m::Vec3(3, 0, 0)};
  s.lag_s = 0.05;
  std::size_t n = 0;
  const auto r = remapped<m::Stroke>(s, 1000, n);
  CHECK(n == 3);
  CHECK(r.times_ns == std::vector<std::int64_t>{1010, 1020, 0, 1040});
  CHECK(r.lag_s == 0.05);

  m::PenEventT e;  // host_receive_ns not set: stays 0 (not "1000 ns after the epoch")
  e.kind = m::PenEventKind::StrokeEnd;
  const auto re = remapped<m::PenEvent>(e, 1000, n);
  CHECK(n == 0);
  CHECK(re.host_receive_ns == 0);
  CHECK(re.kind == m::PenEventKind::StrokeEnd);
}

TEST_CASE("remap_instants walks vectors of tables and refuses an unknown type") {
  m::StatsT st;
  st.node = "matcher";
  st.graph_start_ns = 7;
  st.topics.push_back(std::make_unique<m::TopicStatsT>());
  std::size_t n = 0;
  const auto r = remapped<m::Stats>(st, 1, n);
  CHECK(n == 1);
  CHECK(r.graph_start_ns == 8);
  CHECK(r.topics.size() == 1);
  std::uint8_t byte = 0;
  CHECK_THROWS_AS(m::remap_instants("fires.msgs.NoSuchThing", &byte, 1, [](std::int64_t t) { return t; }),
                  std::invalid_argument);
}
