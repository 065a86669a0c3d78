#include "fires/pen_driver/packet_parser.hpp"

#include <cstring>

namespace fires::pen_driver {

namespace {
inline bool is_header(const std::uint8_t* p) { return p[0] == kSync && (p[1] == kImuType || p[1] == kButtonType); }
inline std::int16_t le16(const std::uint8_t* p) {
  return static_cast<std::int16_t>(static_cast<std::uint16_t>(p[0] | (p[1] << 8)));  // little-endian (STM32)
}
}  // namespace

bool valid_packet(const std::uint8_t* p) {
  if (!is_header(p)) return false;
  std::uint8_t x = 0;
  for (std::size_t i = 0; i < kPacketSize - 1; ++i) x = static_cast<std::uint8_t>(x ^ p[i]);
  return x == p[kPacketSize - 1];
}

Packet decode_packet(const std::uint8_t* p) {
  Packet k;
  k.kind = p[1] == kImuType ? PacketKind::Imu : PacketKind::Button;
  k.counter = p[2];
  if (k.kind == PacketKind::Imu) {
    for (std::size_t i = 0; i < 3; ++i) {
      k.accel[i] = le16(p + 3 + 2 * i);
      k.gyro[i] = le16(p + 9 + 2 * i);
      k.mag[i] = le16(p + 15 + 2 * i);
    }
  } else {
    k.buttons = p[3];
  }
  return k;
}

void PacketParser::lose_sync() {
  if (synced_) {
    synced_ = false;
    ++stats_.resyncs;
  }
}

void PacketParser::emit(std::size_t at, std::vector<Packet>& out) {
  Packet k = decode_packet(buf_.data() + at);
  const int kind = k.kind == PacketKind::Imu ? 0 : 1;
  have_counter_[kind] = true;
  last_counter_[kind] = k.counter;
  if (k.kind == PacketKind::Imu)
    ++stats_.imu_packets;
  else
    ++stats_.button_packets;
  out.push_back(k);
}

void PacketParser::feed(const std::uint8_t* data, std::size_t n, std::vector<Packet>& out) {
  stats_.bytes += n;
  buf_.insert(buf_.end(), data, data + n);
  process(out, false);
}

void PacketParser::flush(std::vector<Packet>& out) {
  process(out, true);
  stats_.discarded_bytes += buf_.size() - pos_;
  buf_.clear();
  pos_ = 0;
  synced_ = false;
}

void PacketParser::process(std::vector<Packet>& out, bool final) {
  const std::size_t size = buf_.size();
  std::uint8_t* b = buf_.data();
  while (size - pos_ >= 2) {
    if (!is_header(b + pos_)) {
      // Not at a boundary: skip to the next sync byte.
      lose_sync();
      const void* hit = std::memchr(b + pos_ + 1, kSync, size - pos_ - 1);
      const std::size_t next = hit ? static_cast<std::size_t>(static_cast<const std::uint8_t*>(hit) - b) : size;
      stats_.discarded_bytes += next - pos_;
      pos_ = next;
      continue;
    }
    if (size - pos_ < kPacketSize) break;  // wait for the rest
    if (!valid_packet(b + pos_)) {
      ++stats_.checksum_errors;
      lose_sync();
      ++stats_.discarded_bytes;
      ++pos_;
      continue;
    }
    const int ki = b[pos_ + 1] == kImuType ? 0 : 1;
    const bool i_continues = have_counter_[ki] && b[pos_ + 2] == static_cast<std::uint8_t>(last_counter_[ki] + 1);
    if (!(synced_ && i_continues)) {
      // Not the expected next packet: confirm it against overlapping candidates, including one
      // that would start with its last byte (see the header comment).
      bool wait = false, replaced = false;
      for (std::size_t j = pos_ + 1; j < pos_ + kPacketSize; ++j) {
        if (b[j] != kSync) continue;
        if (j + 1 >= size) {
          if (!final) wait = true;
          break;
        }
        if (!is_header(b + j)) continue;
        if (j + kPacketSize > size) {
          if (!final) wait = true;
          break;
        }
        if (!valid_packet(b + j)) continue;
        const int kj = b[j + 1] == kImuType ? 0 : 1;
        const bool j_continues = have_counter_[kj] && b[j + 2] == static_cast<std::uint8_t>(last_counter_[kj] + 1);
        if (i_continues && !j_continues) continue;  // the earlier one carries on the stream
        stats_.discarded_bytes += j - pos_;
        pos_ = j;
        replaced = true;
        break;
      }
      if (wait) break;
      if (replaced) continue;
    }
    emit(pos_, out);
    pos_ += kPacketSize;
    synced_ = true;
  }
  // Drop consumed bytes (keeps the buffer at most one partial packet plus a read's worth).
  if (pos_ > 0) {
    buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(pos_));
    pos_ = 0;
  }
}

}  // namespace fires::pen_driver
