#include "fires/firmware_sim/faults.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fires::firmware_sim {

FaultInjector::FaultInjector(FaultConfig cfg)
    : cfg_(cfg),
      drop_rng_(cfg.seed * 0x9E3779B97F4A7C15ull + 1),
      flip_rng_(cfg.seed * 0x9E3779B97F4A7C15ull + 2),
      dup_rng_(cfg.seed * 0x9E3779B97F4A7C15ull + 3),
      burst_rng_(cfg.seed * 0x9E3779B97F4A7C15ull + 4),
      jitter_rng_(cfg.seed * 0x9E3779B97F4A7C15ull + 5) {
  for (double r : {cfg_.drop_rate, cfg_.bit_flip_rate, cfg_.dup_rate})
    if (!(r >= 0 && r <= 1)) throw std::invalid_argument("fault rates must be in [0, 1]");
  if (cfg_.bursts < 0) throw std::invalid_argument("the number of bursts must be ≥ 0");
  if (cfg_.burst_min < 1 || cfg_.burst_min > cfg_.burst_max)
    throw std::invalid_argument("burst lengths need 1 ≤ burst_min ≤ burst_max");
  if (cfg_.bursts > 0 && cfg_.burst_every < 4) throw std::invalid_argument("burst_every must be ≥ 4 packets");
  if (!(cfg_.jitter_s >= 0) || !std::isfinite(cfg_.jitter_s)) throw std::invalid_argument("jitter must be ≥ 0 s");
  // Plan the bursts up front: packet ≈ k·every ± every/4, random offset and length.
  for (int k = 1; k <= cfg_.bursts; ++k) {
    const auto quarter = static_cast<std::int64_t>(cfg_.burst_every / 4);
    std::uniform_int_distribution<std::int64_t> shift(-quarter, quarter);
    std::uniform_int_distribution<int> off(0, static_cast<int>(kPacketSize) - 1);
    std::uniform_int_distribution<int> len(cfg_.burst_min, cfg_.burst_max);
    BurstInfo b;
    b.id = k;
    b.packet = static_cast<std::uint64_t>(static_cast<std::int64_t>(cfg_.burst_every) * k + shift(burst_rng_));
    b.offset = off(burst_rng_);
    b.length = len(burst_rng_);
    planned_.push_back(b);
  }
}

double FaultInjector::delay_s() {
  if (cfg_.jitter_s <= 0) return 0;
  return std::uniform_real_distribution<double>(0, cfg_.jitter_s)(jitter_rng_);
}

PacketFate FaultInjector::apply(std::uint64_t index, const Packet& p) {
  PacketFate f;
  // Draw every decision for every packet, so each fault's stream is independent of the others.
  const bool drop = cfg_.drop_rate > 0 && std::bernoulli_distribution(cfg_.drop_rate)(drop_rng_);
  std::vector<std::uint8_t> bytes(p.begin(), p.end());
  if (cfg_.bit_flip_rate > 0) {
    std::bernoulli_distribution flip(cfg_.bit_flip_rate);
    for (auto& b : bytes)
      for (int bit = 0; bit < 8; ++bit)
        if (flip(flip_rng_)) {
          b = static_cast<std::uint8_t>(b ^ (1u << bit));
          ++f.flipped_bits;
        }
  }
  if (cfg_.dup_rate > 0) {
    std::bernoulli_distribution dup(cfg_.dup_rate);
    std::vector<std::uint8_t> out;
    out.reserve(bytes.size() + 2);
    for (auto b : bytes) {
      out.push_back(b);
      if (dup(dup_rng_)) {
        out.push_back(b);
        ++f.duplicated_bytes;
      }
    }
    bytes.swap(out);
  }
  if (drop) {
    f = PacketFate{};
    f.dropped = true;
    f.intact = false;
    return f;  // nothing on the wire; a running burst continues on the next packet sent
  }
  // Bursts: start the planned one at its packet (or the first packet sent after it), continue
  // a running one from byte 0.
  int start = -1;
  if (burst_left_ == 0 && next_burst_ < planned_.size() && index >= planned_[next_burst_].packet) {
    const auto& b = planned_[next_burst_++];
    burst_left_ = b.length;
    burst_id_ = b.id;
    start = std::min<int>(b.offset, static_cast<int>(bytes.size()) - 1);
    BurstInfo s = b;
    s.packet = index;
    s.offset = start;
    started_.push_back(s);
  } else if (burst_left_ > 0) {
    start = 0;
  }
  if (start >= 0) {
    std::uniform_int_distribution<int> byte(0, 255);
    for (std::size_t i = static_cast<std::size_t>(start); i < bytes.size() && burst_left_ > 0; ++i, --burst_left_) {
      bytes[i] = static_cast<std::uint8_t>(byte(burst_rng_));
      ++f.burst_bytes;
    }
    f.burst = burst_id_;
  }
  // Intact when the original 22 bytes are still on the wire in one piece (a duplicated first
  // or last byte only adds a stray byte before or after the packet).
  f.intact = false;
  for (std::size_t off = 0; off + kPacketSize <= bytes.size() && !f.intact; ++off)
    f.intact = std::equal(p.begin(), p.end(), bytes.begin() + static_cast<std::ptrdiff_t>(off));
  if (!f.intact) {
    const bool header = bytes[0] == kSync && (bytes[1] == kImuType || bytes[1] == kButtonType);
    f.undetectable = header && xor_checksum(bytes.data(), 21) == bytes[21];
  }
  f.wire = std::move(bytes);
  return f;
}

}  // namespace fires::firmware_sim
