#include "fires/pen_sim/pty_port.hpp"

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace fires::pen_sim {

namespace {
long baud_of(speed_t s) {
  switch (s) {
    case B9600: return 9600;
    case B19200: return 19200;
    case B38400: return 38400;
    case B57600: return 57600;
    case B115200: return 115200;
    case B230400: return 230400;
    case B460800: return 460800;
    case B921600: return 921600;
    default: return -1;
  }
}
std::runtime_error sys_error(const std::string& what) { return std::runtime_error(what + ": " + std::strerror(errno)); }
}  // namespace

std::string LineSettings::describe() const {
  return std::to_string(baud) + " " + std::to_string(data_bits) + (parity ? "E" : "N") + std::to_string(stop_bits) +
         (raw ? " raw" : " cooked");
}

void PtyPort::open(const std::string& link) {
  close();
  const int fd = posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw sys_error("cannot open a pseudo-terminal (posix_openpt)");
  if (grantpt(fd) != 0 || unlockpt(fd) != 0) {
    ::close(fd);
    throw sys_error("cannot unlock the pseudo-terminal");
  }
  char name[128];
  if (ptsname_r(fd, name, sizeof name) != 0) {
    ::close(fd);
    throw sys_error("cannot name the pseudo-terminal");
  }
  // Present the line as the pen's UART does: 230400 8N1, raw. (termios calls on a pty master
  // act on its slave.)
  termios t{};
  if (tcgetattr(fd, &t) == 0) {
    cfmakeraw(&t);
    cfsetispeed(&t, B230400);
    cfsetospeed(&t, B230400);
    t.c_cflag &= static_cast<tcflag_t>(~(PARENB | CSTOPB | CSIZE | CRTSCTS));
    t.c_cflag |= CS8 | CLOCAL | CREAD;
    tcsetattr(fd, TCSANOW, &t);
  }
  // Open and close the slave once: until someone has opened it, a pty master cannot tell a
  // missing host (POLLHUP) from a host that has not read yet.
  const int s = ::open(name, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (s >= 0) ::close(s);
  fd_ = fd;
  slave_ = name;
  link_ = link;
  if (!link.empty()) {
    const std::string tmp = link + ".tmp" + std::to_string(::getpid());
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    std::filesystem::create_symlink(slave_, tmp, ec);
    if (!ec) std::filesystem::rename(tmp, link, ec);
    if (ec) {
      std::filesystem::remove(tmp, ec);
      close();
      throw std::runtime_error("cannot create the link " + link + " to " + name);
    }
  }
}

void PtyPort::close() {
  if (fd_ < 0) return;
  if (!link_.empty()) {
    std::error_code ec;
    if (std::filesystem::read_symlink(link_, ec) == slave_) std::filesystem::remove(link_, ec);
  }
  ::close(fd_);
  fd_ = -1;
  slave_.clear();
}

bool PtyPort::host_connected() const {
  if (fd_ < 0) return false;
  pollfd p{fd_, POLLIN, 0};
  if (::poll(&p, 1, 0) < 0) return false;
  return (p.revents & POLLHUP) == 0;
}

LineSettings PtyPort::settings() const {
  LineSettings s;
  termios t{};
  if (fd_ < 0 || tcgetattr(fd_, &t) != 0) return s;
  s.baud = baud_of(cfgetospeed(&t));
  switch (t.c_cflag & CSIZE) {
    case CS5: s.data_bits = 5; break;
    case CS6: s.data_bits = 6; break;
    case CS7: s.data_bits = 7; break;
    default: s.data_bits = 8; break;
  }
  s.parity = (t.c_cflag & PARENB) != 0;
  s.stop_bits = (t.c_cflag & CSTOPB) ? 2 : 1;
  s.raw = (t.c_lflag & (ICANON | ECHO)) == 0 && (t.c_iflag & (ICRNL | INLCR | IGNCR | ISTRIP)) == 0;
  return s;
}

void PtyPort::flush_output() const {
  if (fd_ >= 0) tcflush(fd_, TCIFLUSH);  // the slave's input queue = what we wrote
}

}  // namespace fires::pen_sim
