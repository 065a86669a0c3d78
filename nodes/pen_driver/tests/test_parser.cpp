// The streaming decoder: golden bytes, any chunking, garbage, corrupted packets, chance
// checksum matches in garbage, and — against the simulator's fault injector — every intact
// packet is decoded and nothing else (except damage an XOR cannot see, reported by the injector).
#include <doctest/doctest.h>

#include <random>

#include "fires/firmware_sim/faults.hpp"
#include "fires/firmware_sim/protocol.hpp"
#include "fires/pen_driver/packet_parser.hpp"

using namespace fires::pen_driver;
namespace sim = fires::firmware_sim;

namespace {

sim::Packet imu(std::uint8_t counter, std::int16_t a = 0) {
  sim::ImuCounts c;
  c.accel = {a, static_cast<std::int16_t>(-a), 1024};
  c.gyro = {static_cast<std::int16_t>(3 * a), 7, -7};
  c.mag = {200, -300, static_cast<std::int16_t>(a / 2)};
  return sim::encode_imu_packet(counter, c);
}

std::vector<Packet> decode_all(PacketParser& p, const std::vector<std::uint8_t>& bytes, std::mt19937& rng,
                               bool chunked = true) {
  std::vector<Packet> out;
  std::size_t at = 0;
  std::uniform_int_distribution<std::size_t> chunk(1, 64);
  while (at < bytes.size()) {
    const std::size_t n = chunked ? std::min(chunk(rng), bytes.size() - at) : bytes.size() - at;
    p.feed(bytes.data() + at, n, out);
    at += n;
  }
  return out;
}

void append(std::vector<std::uint8_t>& v, const sim::Packet& p) { v.insert(v.end(), p.begin(), p.end()); }

}  // namespace

TEST_CASE("golden packet: header, counter, little-endian words, XOR") {
  const std::uint8_t bytes[22] = {0x20, 0x0A, 0xFE, 0x01, 0x00, 0xFE, 0xFF, 0x00, 0x04, 0x34, 0x12,
                                  0xFF, 0xFF, 0x00, 0x00, 0x64, 0x00, 0x9C, 0xFF, 0xFF, 0x7F, 0x71};
  std::uint8_t x = 0;
  for (int i = 0; i < 21; ++i) x ^= bytes[i];
  REQUIRE(x == 0x71);
  REQUIRE(valid_packet(bytes));
  const Packet k = decode_packet(bytes);
  CHECK(k.kind == PacketKind::Imu);
  CHECK(k.counter == 0xFE);
  CHECK(k.accel == std::array<std::int16_t, 3>{1, -2, 1024});
  CHECK(k.gyro == std::array<std::int16_t, 3>{0x1234, -1, 0});
  CHECK(k.mag == std::array<std::int16_t, 3>{100, -100, 32767});
  std::uint8_t btn[22] = {0x20, 0x0B, 3, 0x09};
  btn[21] = 0x20 ^ 0x0B ^ 3 ^ 0x09;
  const Packet b = decode_packet(btn);
  CHECK(b.kind == PacketKind::Button);
  CHECK(b.buttons == 0x09);
  btn[5] = 1;
  CHECK_FALSE(valid_packet(btn));
}

TEST_CASE("a clean stream decodes completely whatever the read sizes") {
  std::vector<std::uint8_t> s;
  for (int i = 0; i < 2000; ++i)
    append(s, i % 50 == 7 ? sim::encode_button_packet(static_cast<std::uint8_t>(i), 3)
                          : imu(static_cast<std::uint8_t>(i), static_cast<std::int16_t>(i)));
  std::mt19937 rng(1);
  PacketParser p;
  const auto out = decode_all(p, s, rng);
  REQUIRE(out.size() == 2000);
  for (int i = 0; i < 2000; ++i) {
    CHECK(out[static_cast<std::size_t>(i)].counter == static_cast<std::uint8_t>(i));
    if (out[static_cast<std::size_t>(i)].kind == PacketKind::Imu) CHECK(out[static_cast<std::size_t>(i)].accel[0] == i);
  }
  CHECK(p.stats().checksum_errors == 0);
  CHECK(p.stats().resyncs == 0);
  CHECK(p.stats().discarded_bytes == 0);
  CHECK(p.stats().button_packets == 40);
  CHECK(p.pending() == 0);
}

TEST_CASE("garbage before, between and inside packets: the next good packet is never lost") {
  // Partial fake headers. (Built with reserve + insert: GCC 12 reports a false
  // -Wstringop-overflow when a 6-byte initializer-list vector is grown by insert.)
  const std::uint8_t fake[] = {0x20, 0x20, 0x0A, 0x01, 0x20, 0x0B};
  std::vector<std::uint8_t> s;
  s.reserve(512);
  s.insert(s.end(), std::begin(fake), std::end(fake));
  append(s, imu(0));
  append(s, imu(1));
  sim::Packet bad = imu(2);
  bad[10] ^= 0x10;
  append(s, bad);  // corrupted
  append(s, imu(3));
  sim::Packet cut = imu(4);
  s.insert(s.end(), cut.begin(), cut.begin() + 9);  // truncated by garbage
  for (std::uint8_t g : {0x20, 0x0A, 0x20, 0x20, 0x0B, 0x00}) s.push_back(g);
  append(s, imu(5));
  append(s, imu(6));
  std::mt19937 rng(2);
  PacketParser p;
  auto out = decode_all(p, s, rng);
  std::vector<int> counters;
  for (const auto& k : out) counters.push_back(k.counter);
  CHECK(counters == std::vector<int>{0, 1, 3, 5, 6});
  CHECK(p.stats().checksum_errors >= 2);
  CHECK(p.stats().resyncs == 2);
}

TEST_CASE("a chance checksum match in garbage does not swallow the packet that follows") {
  // Garbage "20 0A c ..." of k bytes whose 22-byte window (garbage + the start of the next real
  // packet) has a valid XOR: the decoder must still emit the real packet, not the phantom.
  for (std::size_t k = 3; k < 22; ++k) {
    CAPTURE(k);
    const sim::Packet good = imu(11, 77), next = imu(12, 78);
    std::vector<std::uint8_t> fake = {0x20, 0x0A, 0x55};
    while (fake.size() < k) fake.push_back(static_cast<std::uint8_t>(fake.size() * 37));
    std::uint8_t x = 0;
    for (std::size_t i = 0; i < k; ++i) x ^= fake[i];
    for (std::size_t i = 0; i < 21 - k; ++i) x ^= good[i];
    // fix the XOR with the last garbage byte so window[21] == XOR(window[0..20])
    const std::uint8_t want = good[21 - k];
    fake.back() = static_cast<std::uint8_t>(fake.back() ^ x ^ want);
    std::vector<std::uint8_t> w(fake);
    w.insert(w.end(), good.begin(), good.end());
    REQUIRE(valid_packet(w.data()));  // the phantom is a valid packet
    std::vector<std::uint8_t> s;
    append(s, imu(10, 76));
    s.insert(s.end(), fake.begin(), fake.end());
    append(s, good);
    append(s, next);
    std::mt19937 rng(static_cast<unsigned>(k));
    PacketParser p;
    auto out = decode_all(p, s, rng);
    REQUIRE(out.size() == 3);
    CHECK(out[0].counter == 10);
    CHECK(out[1].counter == 11);
    CHECK(out[1].accel[0] == 77);
    CHECK(out[2].counter == 12);
  }
}

TEST_CASE("flush decides a packet still waiting for confirmation and clears the rest") {
  // After garbage, a valid packet whose payload contains a header pattern waits for the bytes
  // that confirm it; at the end of the stream flush() accepts it.
  sim::ImuCounts c;
  c.gyro = {static_cast<std::int16_t>(0x0A20), 0, 0};  // bytes 20 0A inside the packet
  const auto pk = sim::encode_imu_packet(9, c);
  std::vector<std::uint8_t> s = {0x13, 0x20, 0x44};
  append(s, pk);
  PacketParser p;
  std::vector<Packet> out;
  p.feed(s.data(), s.size(), out);
  CHECK(out.empty());
  CHECK(p.pending() == 22);
  p.feed(nullptr, 0, out);
  p.flush(out);
  REQUIRE(out.size() == 1);
  CHECK(out[0].gyro[0] == 0x0A20);
  CHECK(p.pending() == 0);
}

TEST_CASE("against injected faults: every intact packet decoded, nothing else (20k packets, 40 bursts)") {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    CAPTURE(seed);
    sim::FaultConfig cfg;
    cfg.drop_rate = 0.01;
    cfg.bit_flip_rate = 1e-4;
    cfg.dup_rate = 2e-4;
    cfg.bursts = 40;
    cfg.burst_every = 500;
    cfg.burst_min = 5;
    cfg.burst_max = 120;
    cfg.seed = seed;
    sim::FaultInjector inj(cfg);
    std::vector<std::uint8_t> stream;
    std::vector<sim::Packet> expected;  // what must come out, in order
    std::size_t undetectable = 0;
    std::mt19937 data_rng(static_cast<unsigned>(seed));
    for (std::uint64_t i = 0; i < 20000; ++i) {
      const auto p = i % 97 == 5
                         ? sim::encode_button_packet(static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(i & 15))
                         : imu(static_cast<std::uint8_t>(i), static_cast<std::int16_t>(data_rng()));
      const auto fate = inj.apply(i, p);
      stream.insert(stream.end(), fate.wire.begin(), fate.wire.end());
      if (fate.intact) expected.push_back(p);
      if (fate.undetectable) ++undetectable;
    }
    std::mt19937 rng(static_cast<unsigned>(seed));
    PacketParser parser;
    auto out = decode_all(parser, stream, rng);
    parser.flush(out);
    // Every expected packet appears, in order; extra packets only for undetectable damage.
    std::size_t e = 0, extra = 0;
    for (const auto& k : out) {
      if (e < expected.size() && valid_packet(expected[e].data()) &&
          decode_packet(expected[e].data()).counter == k.counter && k.kind == decode_packet(expected[e].data()).kind &&
          k.accel == decode_packet(expected[e].data()).accel) {
        ++e;
      } else {
        ++extra;
      }
    }
    CHECK(e == expected.size());
    CHECK(extra == undetectable);
    CHECK(parser.stats().checksum_errors > 0);
  }
}
