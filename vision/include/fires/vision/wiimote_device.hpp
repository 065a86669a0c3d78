// fires/vision/wiimote_device.hpp — a real Wiimote's IR camera through libxwiimote (thesis §4,
// FIRES V1): the Linux hid-wiimote driver exposes the on-board tracker's up to 4 IR sources on
// the 1024×768 report grid at 100 Hz; libxwiimote reads them as XWII_EVENT_IR events.
//
// The conversion helpers (slots → reports, event time → CLOCK_MONOTONIC) have no libxwiimote
// dependency and are always built; WiimoteDevice exists when FIRES_HAVE_XWIIMOTE is defined
// (Debian libxwiimote-dev present at configure time).
//
// Time: the kernel stamps input events with CLOCK_REALTIME (evdev's default, and libxwiimote
// opens the event nodes itself), so an event time is carried over to CLOCK_MONOTONIC by the
// offset between the two clocks read at dispatch.
//
//   WiimoteDevice wm("");                      // the first connected Wiimote
//   node.watch_fd(wm.fd(), POLLIN, [&](short) { wm.dispatch([&](const WiimoteIrFrame& f) { ... }); });
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace fires::vision {

/// One tracked IR source as the Wiimote reports it (report grid, integers).
struct WiimoteIrSlot {
  int slot = 0;
  int x = 0, y = 0;
};

/// Valid slots of one IR report. The driver marks an empty slot with x = y = 1023; a slot outside
/// the 1024×768 grid (no real camera sends one) is also left out rather than passed on.
std::vector<WiimoteIrSlot> wiimote_valid_slots(const std::array<std::array<std::int32_t, 2>, 4>& xy);

/// CLOCK_MONOTONIC ns of an event stamped `event_realtime_ns` (CLOCK_REALTIME), given both clocks
/// read together now. An event stamped in the future or more than 1 s ago (the wall clock was
/// stepped between the stamp and now) gets `now_monotonic_ns`.
std::int64_t realtime_event_to_monotonic(std::int64_t event_realtime_ns, std::int64_t now_realtime_ns,
                                         std::int64_t now_monotonic_ns);

/// One IR report of a real Wiimote.
struct WiimoteIrFrame {
  std::int64_t source_ns = 0;  ///< CLOCK_MONOTONIC, from the kernel's event time
  std::vector<WiimoteIrSlot> slots;
};

/// Thrown when no Wiimote can be opened (nodes exit 2 on std::invalid_argument).
class WiimoteError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Whether this build has WiimoteDevice (libxwiimote found at configure time).
bool wiimote_device_supported();

#ifdef FIRES_HAVE_XWIIMOTE
class WiimoteDevice {
 public:
  /// Opens the IR interface of the Wiimote at sysfs path `syspath` (as listed by
  /// `xwiishow list`, e.g. /sys/bus/hid/devices/0005:057E:0306.0001), or of the first connected
  /// Wiimote when empty. Throws WiimoteError naming the device when there is none, the path does
  /// not exist, or its IR camera cannot be opened (permission, not a Wiimote).
  explicit WiimoteDevice(const std::string& syspath);
  ~WiimoteDevice();
  WiimoteDevice(const WiimoteDevice&) = delete;
  WiimoteDevice& operator=(const WiimoteDevice&) = delete;

  const std::string& syspath() const { return syspath_; }
  /// Readable when events are pending.
  int fd() const;
  /// Reads every pending event, calls `on_ir` per IR report. Returns false when the device is
  /// gone (disconnected); throws std::runtime_error on a read error.
  bool dispatch(const std::function<void(const WiimoteIrFrame&)>& on_ir);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string syspath_;
};
#endif

}  // namespace fires::vision
