// The real Wiimote IR source (libxwiimote) and its device-free conversion helpers.
#include "fires/vision/wiimote_device.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <sys/stat.h>

#ifdef FIRES_HAVE_XWIIMOTE
#include <xwiimote.h>
#endif

namespace fires::vision {

std::vector<WiimoteIrSlot> wiimote_valid_slots(const std::array<std::array<std::int32_t, 2>, 4>& xy) {
  std::vector<WiimoteIrSlot> out;
  for (int s = 0; s < 4; ++s) {
    const auto x = xy[static_cast<std::size_t>(s)][0], y = xy[static_cast<std::size_t>(s)][1];
    if (x == 1023 && y == 1023) continue;  // the driver's "no source in this slot"
    if (x < 0 || x > 1023 || y < 0 || y > 767) continue;
    out.push_back({s, static_cast<int>(x), static_cast<int>(y)});
  }
  return out;
}

std::int64_t realtime_event_to_monotonic(std::int64_t event_realtime_ns, std::int64_t now_realtime_ns,
                                         std::int64_t now_monotonic_ns) {
  const std::int64_t age = now_realtime_ns - event_realtime_ns;
  if (age < 0 || age > 1'000'000'000) return now_monotonic_ns;
  return now_monotonic_ns - age;
}

#ifdef FIRES_HAVE_XWIIMOTE

bool wiimote_device_supported() { return true; }

namespace {
std::int64_t clock_ns(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::string first_wiimote() {
  xwii_monitor* mon = xwii_monitor_new(false, false);
  if (!mon) throw WiimoteError("cannot list Wiimotes: udev enumeration failed (is /sys mounted?)");
  char* path = xwii_monitor_poll(mon);
  std::string out = path ? path : "";
  // Free the rest of the enumeration.
  while (path) {
    std::free(path);
    path = xwii_monitor_poll(mon);
  }
  xwii_monitor_unref(mon);
  if (out.empty())
    throw WiimoteError(
        "no Wiimote is connected (pair and connect it with bluetoothctl; the hid-wiimote kernel module drives it)");
  return out;
}
}  // namespace

struct WiimoteDevice::Impl {
  xwii_iface* dev = nullptr;
};

WiimoteDevice::WiimoteDevice(const std::string& syspath) : impl_(std::make_unique<Impl>()) {
  syspath_ = syspath.empty() ? first_wiimote() : syspath;
  struct stat st {};
  if (::stat(syspath_.c_str(), &st) != 0)
    throw WiimoteError("Wiimote '" + syspath_ +
                       "' does not exist (list connected ones with `xwiishow list`, Debian package xwiimote)");
  if (const int rc = xwii_iface_new(&impl_->dev, syspath_.c_str()); rc < 0) {
    impl_->dev = nullptr;
    throw WiimoteError("Wiimote '" + syspath_ + "' cannot be opened: " + std::strerror(-rc));
  }
  if (!(xwii_iface_available(impl_->dev) & XWII_IFACE_IR)) {
    xwii_iface_unref(impl_->dev);
    impl_->dev = nullptr;
    throw WiimoteError("device '" + syspath_ + "' has no Wiimote IR camera");
  }
  if (const int rc = xwii_iface_open(impl_->dev, XWII_IFACE_IR); rc < 0) {
    xwii_iface_unref(impl_->dev);
    impl_->dev = nullptr;
    throw WiimoteError("the IR camera of Wiimote '" + syspath_ + "' cannot be opened: " + std::strerror(-rc) +
                       (rc == -EACCES ? " (add yourself to the input group)" : ""));
  }
}

WiimoteDevice::~WiimoteDevice() {
  if (impl_ && impl_->dev) {
    xwii_iface_close(impl_->dev, XWII_IFACE_IR);
    xwii_iface_unref(impl_->dev);
  }
}

int WiimoteDevice::fd() const { return xwii_iface_get_fd(impl_->dev); }

bool WiimoteDevice::dispatch(const std::function<void(const WiimoteIrFrame&)>& on_ir) {
  for (;;) {
    xwii_event ev{};
    const int rc = xwii_iface_dispatch(impl_->dev, &ev, sizeof ev);
    if (rc == -EAGAIN) return true;
    if (rc < 0) throw std::runtime_error("Wiimote '" + syspath_ + "': read failed: " + std::strerror(-rc));
    if (ev.type == XWII_EVENT_WATCH) {
      // The kernel closed the interface: the remote disconnected or switched off.
      if (!(xwii_iface_opened(impl_->dev) & XWII_IFACE_IR)) return false;
      continue;
    }
    if (ev.type != XWII_EVENT_IR) continue;
    std::array<std::array<std::int32_t, 2>, 4> xy{};
    for (std::size_t s = 0; s < 4; ++s) xy[s] = {ev.v.abs[s].x, ev.v.abs[s].y};
    WiimoteIrFrame f;
    const std::int64_t stamp =
        static_cast<std::int64_t>(ev.time.tv_sec) * 1'000'000'000 + static_cast<std::int64_t>(ev.time.tv_usec) * 1000;
    f.source_ns = realtime_event_to_monotonic(stamp, clock_ns(CLOCK_REALTIME), clock_ns(CLOCK_MONOTONIC));
    f.slots = wiimote_valid_slots(xy);
    on_ir(f);
  }
}

#else

bool wiimote_device_supported() { return false; }

#endif

}  // namespace fires::vision
