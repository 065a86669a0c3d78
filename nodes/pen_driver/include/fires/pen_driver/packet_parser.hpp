// fires/pen_driver/packet_parser.hpp — streaming decoder of the smart pen's byte stream
// (thesis App. B, docs/architecture.md §6): 22-byte packets [0x20][0x0A|0x0B][counter][19 payload bytes][XOR].
//
// The decoder looks for the 0x20 0x0A (IMU) / 0x20 0x0B (button) header, checks the XOR of bytes
// 0..20 against byte 21 and emits the packet. After any damage it resynchronises by scanning
// from the byte after the rejected header (never by skipping a whole packet), so the next good
// packet after garbage is never lost. The expected next packet (aligned, counter + 1) is emitted
// as soon as its last byte arrives. Any other candidate whose checksum passes is first confirmed
// against every header pattern that starts inside its 22 bytes: when one of those is a valid
// packet too (a false header in garbage passes the 8-bit XOR by chance, 1 in 256), the later
// candidate wins unless only the earlier continues the counter — so a chance match in garbage
// cannot swallow the real packet that follows it. Such a candidate may wait for the bytes that
// confirm it (at most one more packet).
//
// No I/O: feed() it whatever read() returned.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace fires::pen_driver {

inline constexpr std::size_t kPacketSize = 22;
inline constexpr std::uint8_t kSync = 0x20;
inline constexpr std::uint8_t kImuType = 0x0A;
inline constexpr std::uint8_t kButtonType = 0x0B;

enum class PacketKind : std::uint8_t { Imu, Button };

struct Packet {
  PacketKind kind = PacketKind::Imu;
  std::uint8_t counter = 0;
  /// IMU packets: sensor words as sent (sensor axes, counts).
  std::array<std::int16_t, 3> accel{}, gyro{}, mag{};
  /// Button packets: mode-button bitmask.
  std::uint8_t buttons = 0;
};

struct ParserStats {
  std::uint64_t bytes = 0;
  std::uint64_t imu_packets = 0;
  std::uint64_t button_packets = 0;
  /// Headers whose checksum did not match.
  std::uint64_t checksum_errors = 0;
  /// Times the decoder lost the packet boundary and had to search for it.
  std::uint64_t resyncs = 0;
  /// Bytes that were not part of an accepted packet.
  std::uint64_t discarded_bytes = 0;
};

class PacketParser {
 public:
  PacketParser() { buf_.reserve(4096); }
  /// Decodes `n` bytes, appending complete packets to `out` in stream order.
  void feed(const std::uint8_t* data, std::size_t n, std::vector<Packet>& out);
  /// End of the stream (disconnect): decides a candidate still waiting for confirmation and
  /// discards the incomplete rest, so the next connection starts clean.
  void flush(std::vector<Packet>& out);
  const ParserStats& stats() const { return stats_; }
  /// True while the decoder is aligned to packet boundaries.
  bool synced() const { return synced_; }
  /// Bytes buffered, waiting for the rest of a packet.
  std::size_t pending() const { return buf_.size() - pos_; }

 private:
  void process(std::vector<Packet>& out, bool final);
  void emit(std::size_t at, std::vector<Packet>& out);
  void lose_sync();
  std::vector<std::uint8_t> buf_;
  std::size_t pos_ = 0;
  bool synced_ = false;
  bool have_counter_[2] = {false, false};
  std::uint8_t last_counter_[2] = {0, 0};
  ParserStats stats_;
};

/// XOR of bytes [0, 21) equals byte 21 and the header is valid.
bool valid_packet(const std::uint8_t* p);
/// Decodes a valid packet. Precondition: valid_packet(p).
Packet decode_packet(const std::uint8_t* p);

}  // namespace fires::pen_driver
