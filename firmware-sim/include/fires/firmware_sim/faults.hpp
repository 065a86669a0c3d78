// fires/firmware_sim/faults.hpp — link fault injection for the simulated pen (deterministic per seed).
//
// Faults act on the packet stream in transmission order, each with its own seeded generator so
// enabling one fault never changes the decisions of another:
//   drop       a whole packet is not sent (lost on the radio link; its counter is used up)
//   bit flip   every transmitted bit flips with probability bit_flip_rate
//   duplicate  every transmitted byte is sent twice with probability dup_rate
//   burst      garbage overwrites `burst_min..burst_max` bytes of the stream starting at a random
//              offset of packet ≈ k·burst_every (k = 1..bursts); it may run over several packets
//   jitter     each packet leaves U(0, jitter_s) after it is ready (order preserved)
// apply() reports exactly what happened to each packet, including whether the damage is one a
// 22-byte XOR check cannot see (`undetectable`), so tests can account for every loss.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "fires/firmware_sim/protocol.hpp"

namespace fires::firmware_sim {

struct FaultConfig {
  double drop_rate = 0;
  double bit_flip_rate = 0;
  double dup_rate = 0;
  int bursts = 0;
  std::uint64_t burst_every = 1000;
  int burst_min = 8, burst_max = 64;
  double jitter_s = 0;
  std::uint64_t seed = 1;
  bool any() const { return drop_rate > 0 || bit_flip_rate > 0 || dup_rate > 0 || bursts > 0; }
};

/// What the link did to one packet.
struct PacketFate {
  bool dropped = false;
  int flipped_bits = 0;
  int duplicated_bytes = 0;
  /// Burst id (1-based) that overwrote part of the packet, 0 = none.
  int burst = 0;
  int burst_bytes = 0;
  /// Sent, and the original 22 bytes are on the wire in one piece (a duplicated first or last
  /// byte, or a burst that happened to write the same values, leaves a packet intact).
  bool intact = true;
  /// Damaged, yet its first 22 wire bytes still form a valid packet (header + XOR): a decoder
  /// accepts it with wrong contents.
  bool undetectable = false;
  /// The bytes put on the wire (empty when dropped).
  std::vector<std::uint8_t> wire;
  bool damaged() const { return !dropped && !intact; }
  /// What a correct decoder must count as lost: dropped, or damaged detectably.
  bool lost() const { return dropped || (damaged() && !undetectable); }
};

struct BurstInfo {
  int id = 0;
  std::uint64_t packet = 0;
  int offset = 0;
  int length = 0;
};

class FaultInjector {
 public:
  /// Throws std::invalid_argument for rates outside [0, 1], negative counts or burst_min > burst_max.
  explicit FaultInjector(FaultConfig cfg);
  /// Applies the faults to packet number `index` (transmission order, every packet kind).
  PacketFate apply(std::uint64_t index, const Packet& p);
  /// Transmission delay for the next packet, s.
  double delay_s();
  /// Bursts that have started so far.
  const std::vector<BurstInfo>& bursts() const { return started_; }
  const FaultConfig& config() const { return cfg_; }

 private:
  FaultConfig cfg_;
  std::mt19937_64 drop_rng_, flip_rng_, dup_rng_, burst_rng_, jitter_rng_;
  std::vector<BurstInfo> planned_, started_;
  std::size_t next_burst_ = 0;
  int burst_left_ = 0;
  int burst_id_ = 0;
};

}  // namespace fires::firmware_sim
