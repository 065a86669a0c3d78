// fires/firmware_sim/protocol.hpp — the smart pen's wire format, firmware side (thesis App. B, docs/architecture.md §6).
//
// Serial 230400 8N1. Host → pen: single ASCII bytes '=' (BT_START) and ':' (BT_STOP).
// Pen → host, 22-byte packets, sensor words int16 little-endian:
//   IMU:    [0]=0x20 [1]=0x0A [2]=counter [3..8]=accel x,y,z [9..14]=gyro x,y,z [15..20]=mag x,y,z [21]=XOR(0..20)
//   button: [0]=0x20 [1]=0x0B [2]=button counter [3]=mode-button bitmask [4..20]=0 [21]=XOR(0..20)
// IMU packets count with their own counter (+1 per sample, wraps at 256) so it stays a pure
// sample clock; button packets, sent on every change of the buttons, have a second counter.
// The driver's decoder (nodes/pen_driver/lib) is an independent implementation of this format.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace fires::firmware_sim {

inline constexpr std::size_t kPacketSize = 22;
inline constexpr std::uint8_t kSync = 0x20;
inline constexpr std::uint8_t kImuType = 0x0A;
inline constexpr std::uint8_t kButtonType = 0x0B;
inline constexpr std::uint8_t kCmdStart = '=';  // 0x3D BT_START
inline constexpr std::uint8_t kCmdStop = ':';   // 0x3A BT_STOP
inline constexpr int kBaud = 230400;

using Packet = std::array<std::uint8_t, kPacketSize>;

/// Raw sensor words as the parts report them (sensor axes).
struct ImuCounts {
  std::array<std::int16_t, 3> accel{}, gyro{}, mag{};
  bool operator==(const ImuCounts&) const = default;
};

/// XOR of bytes [0, n).
inline std::uint8_t xor_checksum(const std::uint8_t* p, std::size_t n) {
  std::uint8_t x = 0;
  for (std::size_t i = 0; i < n; ++i) x = static_cast<std::uint8_t>(x ^ p[i]);
  return x;
}

inline Packet encode_imu_packet(std::uint8_t counter, const ImuCounts& c) {
  Packet p{};
  p[0] = kSync;
  p[1] = kImuType;
  p[2] = counter;
  std::size_t at = 3;
  for (const auto* words : {&c.accel, &c.gyro, &c.mag}) {
    for (std::int16_t w : *words) {
      const auto u = static_cast<std::uint16_t>(w);
      p[at++] = static_cast<std::uint8_t>(u & 0xFF);  // little-endian (STM32)
      p[at++] = static_cast<std::uint8_t>(u >> 8);
    }
  }
  p[21] = xor_checksum(p.data(), 21);
  return p;
}

inline Packet encode_button_packet(std::uint8_t counter, std::uint8_t buttons) {
  Packet p{};
  p[0] = kSync;
  p[1] = kButtonType;
  p[2] = counter;
  p[3] = buttons;
  p[21] = xor_checksum(p.data(), 21);
  return p;
}

}  // namespace fires::firmware_sim
