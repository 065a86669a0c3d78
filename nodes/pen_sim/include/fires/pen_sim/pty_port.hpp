// The simulator's serial port: a pseudo-terminal whose slave side stands in for /dev/rfcomm0.
#pragma once

#include <string>

namespace fires::pen_sim {

/// Termios of the slave as the host configured it.
struct LineSettings {
  long baud = 0;
  int data_bits = 8;
  bool parity = false;
  int stop_bits = 1;
  bool raw = true;  // no canonical mode, echo or input translation
  /// 230400 8N1: what the pen's UART speaks.
  bool matches_pen() const { return baud == 230400 && data_bits == 8 && !parity && stop_bits == 1; }
  std::string describe() const;
};

class PtyPort {
 public:
  PtyPort() = default;
  ~PtyPort() { close(); }
  PtyPort(const PtyPort&) = delete;
  PtyPort& operator=(const PtyPort&) = delete;

  /// Opens a new pty (posix_openpt), presets the slave to 230400 8N1 raw, and points `link`
  /// (if not empty) at the slave through an atomic rename. Throws std::runtime_error.
  void open(const std::string& link);
  /// Closes the master (the slave disappears, like a dropped Bluetooth link) and removes the link.
  void close();
  bool is_open() const { return fd_ >= 0; }
  int fd() const { return fd_; }
  const std::string& slave_path() const { return slave_; }
  /// True while a host has the slave open.
  bool host_connected() const;
  /// The slave's current line settings (as set by the host).
  LineSettings settings() const;
  /// Discards bytes queued toward the host (written but not yet read).
  void flush_output() const;

 private:
  int fd_ = -1;
  std::string slave_, link_;
};

}  // namespace fires::pen_sim
