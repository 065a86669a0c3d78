#include "fires/pen_driver/device.hpp"

#include <bluetooth/bluetooth.h>
#include <bluetooth/hci.h>
#include <bluetooth/hci_lib.h>
#include <bluetooth/rfcomm.h>
#include <fcntl.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>

namespace fires::pen_driver {

namespace {
DeviceOpen fail(DeviceOpen::Status s, std::string msg, int fd = -1) {
  if (fd >= 0) ::close(fd);
  DeviceOpen r;
  r.status = s;
  r.error = std::move(msg);
  return r;
}
}  // namespace

DeviceOpen open_tty(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int e = errno;
    if (e == ENOENT || e == ENXIO || e == ENODEV)
      return fail(
          DeviceOpen::Status::Missing,
          "pen device " + path + " does not exist (pair and bind the pen with `rfcomm bind`, or start fires-pen-sim)");
    if (e == EACCES || e == EPERM)
      return fail(DeviceOpen::Status::Fatal,
                  "no permission to open pen device " + path + " (add the user to the dialout group)");
    if (e == EBUSY)
      return fail(DeviceOpen::Status::Missing, "pen device " + path + " is busy (another program has it open)");
    if (e == EIO || e == EHOSTDOWN || e == ECONNREFUSED || e == ETIMEDOUT)
      return fail(DeviceOpen::Status::Missing,
                  "pen device " + path + " did not answer (" + std::strerror(e) + "; is the pen on?)");
    return fail(DeviceOpen::Status::Fatal, "cannot open pen device " + path + ": " + std::strerror(e));
  }
  if (!::isatty(fd))
    return fail(DeviceOpen::Status::Fatal, "pen device " + path + " is not a serial port (not a tty)", fd);
  if (::ioctl(fd, TIOCEXCL) != 0 && errno != ENOTTY)
    return fail(DeviceOpen::Status::Fatal, "cannot lock pen device " + path + ": " + std::strerror(errno), fd);
  termios t{};
  if (tcgetattr(fd, &t) != 0)
    return fail(DeviceOpen::Status::Fatal, "cannot read the settings of " + path + ": " + std::strerror(errno), fd);
  cfmakeraw(&t);
  cfsetispeed(&t, B230400);
  cfsetospeed(&t, B230400);
  t.c_cflag &= static_cast<tcflag_t>(~(PARENB | CSTOPB | CSIZE | CRTSCTS));
  t.c_cflag |= CS8 | CLOCAL | CREAD;
  t.c_iflag &= static_cast<tcflag_t>(~(IXON | IXOFF | IXANY));
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  if (tcsetattr(fd, TCSANOW, &t) != 0)
    return fail(DeviceOpen::Status::Fatal, "cannot set " + path + " to 230400 8N1: " + std::strerror(errno), fd);
  termios check{};
  if (tcgetattr(fd, &check) != 0 || cfgetospeed(&check) != B230400 || (check.c_cflag & CSIZE) != CS8 ||
      (check.c_cflag & (PARENB | CSTOPB)) != 0)
    return fail(DeviceOpen::Status::Fatal, "pen device " + path + " does not accept 230400 8N1", fd);
  tcflush(fd, TCIOFLUSH);  // stale bytes from before this connection
  DeviceOpen r;
  r.status = DeviceOpen::Status::Ok;
  r.fd = fd;
  return r;
}

bool valid_bdaddr(const std::string& bdaddr) { return bdaddr.size() == 17 && bachk(bdaddr.c_str()) == 0; }

DeviceOpen open_rfcomm(const std::string& bdaddr, int channel) {
  const std::string what = "pen " + bdaddr + " (RFCOMM channel " + std::to_string(channel) + ")";
  if (!valid_bdaddr(bdaddr))
    return fail(DeviceOpen::Status::Fatal, "'" + bdaddr + "' is not a Bluetooth address (want XX:XX:XX:XX:XX:XX)");
  if (channel < 1 || channel > 30)
    return fail(DeviceOpen::Status::Fatal, "RFCOMM channel must be 1..30, got " + std::to_string(channel));
  const int fd = ::socket(AF_BLUETOOTH, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, BTPROTO_RFCOMM);
  if (fd < 0) {
    const int e = errno;
    if (e == EAFNOSUPPORT || e == EPROTONOSUPPORT || e == ESOCKTNOSUPPORT)
      return fail(DeviceOpen::Status::Fatal,
                  "cannot reach " + what + ": this host has no Bluetooth support (RFCOMM sockets unavailable)");
    return fail(DeviceOpen::Status::Fatal, "cannot create an RFCOMM socket for " + what + ": " + std::strerror(e));
  }
  if (hci_get_route(nullptr) < 0)
    return fail(
        DeviceOpen::Status::Fatal,
        "cannot reach " + what + ": no Bluetooth adapter found (is it plugged in and up? see `bluetoothctl show`)", fd);
  sockaddr_rc addr{};
  addr.rc_family = AF_BLUETOOTH;
  str2ba(bdaddr.c_str(), &addr.rc_bdaddr);
  addr.rc_channel = static_cast<std::uint8_t>(channel);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0) {
    DeviceOpen r;
    r.status = DeviceOpen::Status::Ok;
    r.fd = fd;
    return r;
  }
  const int e = errno;
  if (e == EINPROGRESS) {
    DeviceOpen r;
    r.status = DeviceOpen::Status::Pending;
    r.fd = fd;
    return r;
  }
  if (e == ENODEV || e == EADDRNOTAVAIL || e == ENETDOWN)
    return fail(DeviceOpen::Status::Fatal,
                "cannot reach " + what + ": no usable Bluetooth adapter (" + std::strerror(e) + ")", fd);
  return fail(DeviceOpen::Status::Missing,
              "cannot reach " + what + ": " + std::strerror(e) + " (is the pen on and paired with 1234?)", fd);
}

std::string finish_connect(int fd, const std::string& what) {
  int err = 0;
  socklen_t len = sizeof err;
  if (::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len) != 0) err = errno;
  if (err == 0) return {};
  return "cannot reach " + what + ": " + std::strerror(err) + " (is the pen on and paired with 1234?)";
}

}  // namespace fires::pen_driver
