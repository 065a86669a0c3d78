// The pen's transports on the host: a serial tty (/dev/rfcomm0 after `rfcomm bind`, a USB
// adapter, or the simulator's pty) and a direct BlueZ RFCOMM socket. I/O only, no ZeroMQ.
#pragma once

#include <string>

namespace fires::pen_driver {

struct DeviceOpen {
  enum class Status {
    Ok,
    /// connect() in progress (RFCOMM): wait for POLLOUT, then finish_connect().
    Pending,
    /// Not there yet (path missing, pen off or out of range): worth retrying.
    Missing,
    /// Will not work by retrying: permission, not a tty, no Bluetooth, bad address.
    Fatal,
  };
  Status status = Status::Fatal;
  int fd = -1;
  /// One sentence naming the device and the problem (empty when Ok).
  std::string error;
};

/// Opens `path` read/write, non-blocking, exclusive (TIOCEXCL), raw 230400 8N1 without flow
/// control, and discards stale input. Verifies the settings took effect.
DeviceOpen open_tty(const std::string& path);

/// True for a Bluetooth address written XX:XX:XX:XX:XX:XX.
bool valid_bdaddr(const std::string& bdaddr);

/// Starts a non-blocking RFCOMM connection to `bdaddr` on `channel` (1..30).
DeviceOpen open_rfcomm(const std::string& bdaddr, int channel);

/// Completes a Pending connect once the socket is writable: "" on success, else the reason.
std::string finish_connect(int fd, const std::string& what);

}  // namespace fires::pen_driver
