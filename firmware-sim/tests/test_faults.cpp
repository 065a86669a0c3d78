// Fault injection: rates come out as configured, every fate is reported exactly, seeds
// reproduce, and faults do not change each other's decisions.
#include <doctest/doctest.h>

#include <stdexcept>

#include "fires/firmware_sim/faults.hpp"

using namespace fires::firmware_sim;

namespace {
Packet sample_packet(std::uint64_t i) {
  ImuCounts c;
  c.accel = {static_cast<std::int16_t>(i), 2, 3};
  return encode_imu_packet(static_cast<std::uint8_t>(i), c);
}
}  // namespace

TEST_CASE("no faults: every packet goes out unchanged") {
  FaultInjector f({});
  for (std::uint64_t i = 0; i < 100; ++i) {
    const auto p = sample_packet(i);
    const auto fate = f.apply(i, p);
    CHECK(fate.intact);
    CHECK_FALSE(fate.lost());
    CHECK(std::equal(p.begin(), p.end(), fate.wire.begin()));
    CHECK(fate.wire.size() == kPacketSize);
  }
}

TEST_CASE("drop, flip and duplicate rates come out as configured and are reported") {
  FaultConfig cfg;
  cfg.drop_rate = 0.01;
  cfg.bit_flip_rate = 1e-3;
  cfg.dup_rate = 1e-3;
  cfg.seed = 7;
  FaultInjector f(cfg);
  const int n = 100000;
  int dropped = 0, flips = 0, dups = 0, sent_bits = 0;
  for (int i = 0; i < n; ++i) {
    const auto p = sample_packet(static_cast<std::uint64_t>(i));
    const auto fate = f.apply(static_cast<std::uint64_t>(i), p);
    if (fate.dropped) {
      ++dropped;
      CHECK(fate.wire.empty());
      continue;
    }
    sent_bits += 176;
    flips += fate.flipped_bits;
    dups += fate.duplicated_bytes;
    CHECK(fate.wire.size() == kPacketSize + static_cast<std::size_t>(fate.duplicated_bytes));
    if (fate.flipped_bits == 1) CHECK(fate.damaged());  // a single flip is always damage
    if (fate.damaged() && !fate.undetectable) CHECK(fate.lost());
  }
  CHECK(dropped == doctest::Approx(0.01 * n).epsilon(0.1));
  CHECK(flips == doctest::Approx(1e-3 * sent_bits).epsilon(0.05));
  CHECK(dups == doctest::Approx(1e-3 * 22 * (n - dropped)).epsilon(0.1));
}

TEST_CASE("bursts overwrite bytes across packet boundaries at the planned packets") {
  FaultConfig cfg;
  cfg.bursts = 3;
  cfg.burst_every = 100;
  cfg.burst_min = 30;
  cfg.burst_max = 30;
  cfg.seed = 3;
  FaultInjector f(cfg);
  int overwritten = 0, hit = 0;
  for (std::uint64_t i = 0; i < 500; ++i) {
    const auto fate = f.apply(i, sample_packet(i));
    overwritten += fate.burst_bytes;
    if (fate.burst) ++hit;
  }
  REQUIRE(f.bursts().size() == 3);
  CHECK(overwritten == 90);
  CHECK(hit >= 6);  // 30 bytes span at least two packets
  for (const auto& b : f.bursts()) {
    CHECK(b.packet >= 100u * static_cast<std::uint64_t>(b.id) - 25);
    CHECK(b.packet <= 100u * static_cast<std::uint64_t>(b.id) + 25);
  }
}

TEST_CASE("each fault draws from its own generator: adding drops keeps the flips of sent packets") {
  FaultConfig a;
  a.bit_flip_rate = 0.01;
  a.seed = 11;
  FaultConfig b = a;
  b.drop_rate = 0.2;
  FaultInjector fa(a), fb(b);
  for (std::uint64_t i = 0; i < 2000; ++i) {
    const auto p = sample_packet(i);
    const auto x = fa.apply(i, p), y = fb.apply(i, p);
    if (!y.dropped) CHECK(x.wire == y.wire);
  }
  CHECK_THROWS_AS(FaultInjector(FaultConfig{.drop_rate = 2}), std::invalid_argument);
}
