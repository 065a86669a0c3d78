#include "fires/vision/v4l2_capture.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

namespace fires::vision {

namespace {

using Kind = V4l2Error::Kind;

int xioctl(int fd, unsigned long req, void* arg) {
  int r;
  do r = ::ioctl(fd, req, arg);
  while (r < 0 && errno == EINTR);
  return r;
}

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::uint32_t fourcc_of(const std::string& s) {
  if (s == "GREY" || s == "GRAY") return V4L2_PIX_FMT_GREY;
  if (s == "YUYV") return V4L2_PIX_FMT_YUYV;
  if (s == "MJPG" || s == "MJPEG") return V4L2_PIX_FMT_MJPEG;
  if (s == "JPEG") return V4L2_PIX_FMT_JPEG;
  return 0;
}

bool supported(std::uint32_t f) {
  return f == V4L2_PIX_FMT_GREY || f == V4L2_PIX_FMT_YUYV || f == V4L2_PIX_FMT_MJPEG || f == V4L2_PIX_FMT_JPEG;
}

}  // namespace

std::string normalize_control_name(const std::string& s) {
  std::string out;
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (std::isalnum(c)) {
      out += static_cast<char>(std::tolower(c));
    } else if (!out.empty() && out.back() != '_') {
      out += '_';
    }
  }
  while (!out.empty() && out.back() == '_') out.pop_back();
  return out;
}

std::string fourcc_to_string(std::uint32_t f) {
  std::string s(4, ' ');
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((f >> (8 * i)) & 0xFF);
    s[static_cast<std::size_t>(i)] = std::isprint(static_cast<unsigned char>(c)) ? c : '?';
  }
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

bool convert_to_gray(std::uint32_t fourcc, const std::uint8_t* data, std::size_t bytes, int w, int h, int bpl,
                     std::vector<std::uint8_t>& gray, std::string* error) {
  auto fail = [&](const std::string& e) {
    if (error) *error = e;
    return false;
  };
  gray.resize(static_cast<std::size_t>(w) * h);
  if (fourcc == V4L2_PIX_FMT_GREY || fourcc == V4L2_PIX_FMT_YUYV) {
    const int bpp = fourcc == V4L2_PIX_FMT_GREY ? 1 : 2;
    if (bpl < w * bpp) bpl = w * bpp;
    if (bytes < static_cast<std::size_t>(bpl) * (h - 1) + static_cast<std::size_t>(w) * bpp)
      return fail("short frame: " + std::to_string(bytes) + " bytes for " + std::to_string(w) + "x" +
                  std::to_string(h) + " " + fourcc_to_string(fourcc));
    for (int y = 0; y < h; ++y) {
      const std::uint8_t* src = data + static_cast<std::size_t>(y) * bpl;
      std::uint8_t* dst = gray.data() + static_cast<std::size_t>(y) * w;
      if (bpp == 1) {
        std::memcpy(dst, src, static_cast<std::size_t>(w));
      } else {
        for (int x = 0; x < w; ++x) dst[x] = src[2 * x];  // Y0 U Y1 V: luma at even bytes
      }
    }
    return true;
  }
  if (fourcc == V4L2_PIX_FMT_MJPEG || fourcc == V4L2_PIX_FMT_JPEG) {
    if (bytes == 0) return fail("empty MJPEG frame");
    cv::Mat img;
    try {
      img = cv::imdecode(cv::Mat(1, static_cast<int>(bytes), CV_8U, const_cast<std::uint8_t*>(data)),
                         cv::IMREAD_GRAYSCALE);
    } catch (const cv::Exception& e) {
      return fail(std::string("MJPEG decode failed: ") + e.what());
    }
    if (img.empty()) return fail("MJPEG frame could not be decoded");
    if (img.cols != w || img.rows != h)
      return fail("MJPEG frame is " + std::to_string(img.cols) + "x" + std::to_string(img.rows) + ", expected " +
                  std::to_string(w) + "x" + std::to_string(h));
    for (int y = 0; y < h; ++y)
      std::memcpy(gray.data() + static_cast<std::size_t>(y) * w, img.ptr(y), static_cast<std::size_t>(w));
    return true;
  }
  return fail("unsupported pixel format " + fourcc_to_string(fourcc));
}

V4l2Capture::V4l2Capture(const V4l2Options& o) : opt_(o) {
  const std::string dev = "camera device '" + o.device + "'";
  if (o.width <= 0 || o.height <= 0) throw V4l2Error(Kind::Format, dev + ": width and height must be positive");
  if (!(o.fps > 0)) throw V4l2Error(Kind::Format, dev + ": fps must be positive");
  const std::uint32_t want = o.pixel_format == "auto" ? 0 : fourcc_of(o.pixel_format);
  if (o.pixel_format != "auto" && !want)
    throw V4l2Error(Kind::Format,
                    dev + ": unknown pixel format '" + o.pixel_format + "' (use GREY, YUYV, MJPG or auto)");
  struct stat st {};
  if (::stat(o.device.c_str(), &st) != 0) {
    if (errno == ENOENT) throw V4l2Error(Kind::Missing, dev + " does not exist");
    throw V4l2Error(Kind::Other, dev + ": " + std::strerror(errno));
  }
  if (!S_ISCHR(st.st_mode)) throw V4l2Error(Kind::NotCapture, dev + " is not a character device");
  fd_ = ::open(o.device.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) {
    const int e = errno;
    if (e == EBUSY) throw V4l2Error(Kind::Busy, dev + " is busy (another program is using it)");
    if (e == EACCES) throw V4l2Error(Kind::Other, dev + ": permission denied (is the user in group 'video'?)");
    throw V4l2Error(e == ENOENT || e == ENODEV || e == ENXIO ? Kind::Missing : Kind::Other,
                    dev + ": " + std::strerror(e));
  }
  auto fail = [&](Kind k, const std::string& msg) {
    ::close(fd_);
    fd_ = -1;
    throw V4l2Error(k, msg);
  };
  v4l2_capability cap{};
  if (xioctl(fd_, VIDIOC_QUERYCAP, &cap) < 0) fail(Kind::NotCapture, dev + " is not a V4L2 device");
  driver_ = reinterpret_cast<const char*>(cap.driver);
  card_ = reinterpret_cast<const char*>(cap.card);
  const std::uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  if (!(caps & V4L2_CAP_VIDEO_CAPTURE)) fail(Kind::NotCapture, dev + " (" + card_ + ") is not a video capture device");
  if (!(caps & V4L2_CAP_STREAMING)) fail(Kind::NotCapture, dev + " (" + card_ + ") does not support streaming I/O");

  // Formats on offer.
  std::vector<std::uint32_t> formats;
  v4l2_fmtdesc desc{};
  desc.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  for (desc.index = 0; xioctl(fd_, VIDIOC_ENUM_FMT, &desc) == 0; ++desc.index) formats.push_back(desc.pixelformat);
  auto offers = [&] {
    std::string s;
    for (auto f : formats) {
      if (!s.empty()) s += "; ";
      s += fourcc_to_string(f);
      std::string sizes;
      v4l2_frmsizeenum fs{};
      fs.pixel_format = f;
      for (fs.index = 0; xioctl(fd_, VIDIOC_ENUM_FRAMESIZES, &fs) == 0; ++fs.index) {
        if (fs.type == V4L2_FRMSIZE_TYPE_DISCRETE) {
          if (!sizes.empty()) sizes += ',';
          sizes += std::to_string(fs.discrete.width);
          sizes += 'x';
          sizes += std::to_string(fs.discrete.height);
        } else {
          sizes += std::to_string(fs.stepwise.min_width) + "x" + std::to_string(fs.stepwise.min_height) + "-" +
                   std::to_string(fs.stepwise.max_width) + "x" + std::to_string(fs.stepwise.max_height);
          break;
        }
      }
      if (!sizes.empty()) s += " " + sizes;
    }
    return s.empty() ? std::string("nothing") : s;
  };
  std::vector<std::uint32_t> candidates;
  if (want) {
    candidates.push_back(want == V4L2_PIX_FMT_MJPEG &&
                                 std::find(formats.begin(), formats.end(), want) == formats.end() &&
                                 std::find(formats.begin(), formats.end(), V4L2_PIX_FMT_JPEG) != formats.end()
                             ? V4L2_PIX_FMT_JPEG
                             : want);
  } else {
    for (auto f : {V4L2_PIX_FMT_GREY, V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_JPEG})
      if (std::find(formats.begin(), formats.end(), f) != formats.end()) candidates.push_back(f);
    if (candidates.empty()) fail(Kind::Format, dev + " offers none of GREY, YUYV, MJPG (it offers " + offers() + ")");
  }
  v4l2_format fmt{};
  bool ok = false;
  for (auto f : candidates) {
    fmt = {};
    fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    fmt.fmt.pix.width = static_cast<std::uint32_t>(o.width);
    fmt.fmt.pix.height = static_cast<std::uint32_t>(o.height);
    fmt.fmt.pix.pixelformat = f;
    fmt.fmt.pix.field = V4L2_FIELD_NONE;
    if (xioctl(fd_, VIDIOC_S_FMT, &fmt) < 0) {
      if (errno == EBUSY) fail(Kind::Busy, dev + " is busy (another program is streaming from it)");
      continue;
    }
    if (fmt.fmt.pix.pixelformat == f && static_cast<int>(fmt.fmt.pix.width) == o.width &&
        static_cast<int>(fmt.fmt.pix.height) == o.height && supported(f)) {
      ok = true;
      break;
    }
  }
  if (!ok)
    fail(Kind::Format, dev + " cannot deliver " + std::to_string(o.width) + "x" + std::to_string(o.height) + " " +
                           (want ? fourcc_to_string(want) : std::string("GREY/YUYV/MJPG")) + " (it offers " + offers() +
                           ")");
  fourcc_ = fmt.fmt.pix.pixelformat;
  bytesperline_ = static_cast<int>(fmt.fmt.pix.bytesperline);

  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd_, VIDIOC_G_PARM, &parm) == 0 && (parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME)) {
    parm.parm.capture.timeperframe.numerator = 1000;
    parm.parm.capture.timeperframe.denominator = static_cast<std::uint32_t>(std::lround(o.fps * 1000));
    if (xioctl(fd_, VIDIOC_S_PARM, &parm) == 0 && parm.parm.capture.timeperframe.numerator)
      fps_actual_ =
          static_cast<double>(parm.parm.capture.timeperframe.denominator) / parm.parm.capture.timeperframe.numerator;
  }

  v4l2_requestbuffers req{};
  req.count = static_cast<std::uint32_t>(std::max(4, o.buffers));
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd_, VIDIOC_REQBUFS, &req) < 0) {
    if (errno == EBUSY) fail(Kind::Busy, dev + " is busy (its buffers belong to another program)");
    fail(Kind::Other, dev + ": cannot allocate streaming buffers (" + std::strerror(errno) + ")");
  }
  if (req.count < 2) fail(Kind::Other, dev + ": the driver granted only " + std::to_string(req.count) + " buffer(s)");
  for (std::uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    if (xioctl(fd_, VIDIOC_QUERYBUF, &b) < 0)
      fail(Kind::Other, dev + ": VIDIOC_QUERYBUF failed (" + std::strerror(errno) + ")");
    void* p = ::mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, b.m.offset);
    if (p == MAP_FAILED) {
      for (auto& bb : buffers_) ::munmap(bb.start, bb.length);
      buffers_.clear();
      fail(Kind::Other, dev + ": mmap of a streaming buffer failed (" + std::strerror(errno) + ")");
    }
    buffers_.push_back({p, b.length});
  }
  query_controls();
  try {
    for (const auto& [name, value] : o.controls) set_control(name, value);
  } catch (const V4l2Error&) {
    for (auto& bb : buffers_) ::munmap(bb.start, bb.length);
    buffers_.clear();
    ::close(fd_);
    fd_ = -1;
    throw;
  }
}

V4l2Capture::~V4l2Capture() {
  if (fd_ < 0) return;
  if (streaming_) {
    v4l2_buf_type t = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    xioctl(fd_, VIDIOC_STREAMOFF, &t);
  }
  for (auto& b : buffers_) ::munmap(b.start, b.length);
  ::close(fd_);
}

std::string V4l2Capture::description() const {
  std::ostringstream s;
  s << opt_.device << " (" << card_ << ", driver " << driver_ << "): " << opt_.width << "x" << opt_.height << " "
    << fourcc_to_string(fourcc_) << ", " << buffers_.size() << " buffers";
  if (fps_actual_ > 0) s << ", " << fps_actual_ << " fps";
  return s.str();
}

void V4l2Capture::query_controls() {
  controls_.clear();
  v4l2_queryctrl q{};
  q.id = V4L2_CTRL_FLAG_NEXT_CTRL;
  while (xioctl(fd_, VIDIOC_QUERYCTRL, &q) == 0) {
    if (!(q.flags & V4L2_CTRL_FLAG_DISABLED) && q.type != V4L2_CTRL_TYPE_CTRL_CLASS) {
      V4l2Control c;
      c.name = normalize_control_name(reinterpret_cast<const char*>(q.name));
      c.id = q.id;
      c.minimum = q.minimum;
      c.maximum = q.maximum;
      c.step = q.step;
      c.default_value = q.default_value;
      c.type = q.type == V4L2_CTRL_TYPE_BOOLEAN ? "bool" : q.type == V4L2_CTRL_TYPE_MENU ? "menu" : "int";
      controls_.push_back(c);
    }
    q.id |= V4L2_CTRL_FLAG_NEXT_CTRL;
  }
}

void V4l2Capture::set_control(const std::string& name, std::int64_t value) {
  const std::string want = normalize_control_name(name);
  const V4l2Control* c = nullptr;
  std::string known;
  for (const auto& k : controls_) {
    if (k.name == want) c = &k;
    known += (known.empty() ? "" : ", ") + k.name;
  }
  const std::string dev = "camera device '" + opt_.device + "'";
  if (!c)
    throw V4l2Error(Kind::Control,
                    dev + " has no control '" + name + "' (it has: " + (known.empty() ? "none" : known) + ")");
  if (value < c->minimum || value > c->maximum)
    throw V4l2Error(Kind::Control, dev + ": control '" + c->name + "' must be in [" + std::to_string(c->minimum) +
                                       ", " + std::to_string(c->maximum) + "], got " + std::to_string(value));
  v4l2_control ctl{};
  ctl.id = c->id;
  ctl.value = static_cast<std::int32_t>(value);
  if (xioctl(fd_, VIDIOC_S_CTRL, &ctl) < 0)
    throw V4l2Error(Kind::Control, dev + " refused control '" + c->name + "' = " + std::to_string(value) + " (" +
                                       std::strerror(errno) + ")");
}

double V4l2Capture::current_exposure_s() const {
  for (const auto& c : controls_)
    if (c.name == "exposure_time_absolute" || c.name == "exposure_absolute") {
      v4l2_control ctl{};
      ctl.id = c.id;
      if (xioctl(fd_, VIDIOC_G_CTRL, &ctl) == 0) return ctl.value * 100e-6;  // units of 100 µs (V4L2 spec)
    }
  return 0;
}

double V4l2Capture::current_gain() const {
  for (const auto& c : controls_)
    if (c.name == "gain") {
      v4l2_control ctl{};
      ctl.id = c.id;
      if (xioctl(fd_, VIDIOC_G_CTRL, &ctl) == 0) return ctl.value;
    }
  return 0;
}

void V4l2Capture::start() {
  if (streaming_) return;
  for (std::uint32_t i = 0; i < buffers_.size(); ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    if (xioctl(fd_, VIDIOC_QBUF, &b) < 0)
      throw std::runtime_error("camera device '" + opt_.device + "': VIDIOC_QBUF failed (" + std::strerror(errno) +
                               ")");
  }
  v4l2_buf_type t = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd_, VIDIOC_STREAMON, &t) < 0) {
    if (errno == EBUSY)
      throw V4l2Error(Kind::Busy, "camera device '" + opt_.device + "' is busy (another program is streaming)");
    throw std::runtime_error("camera device '" + opt_.device + "': VIDIOC_STREAMON failed (" + std::strerror(errno) +
                             ")");
  }
  streaming_ = true;
  have_seq_ = false;
}

void V4l2Capture::stop() {
  if (!streaming_) return;
  v4l2_buf_type t = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  xioctl(fd_, VIDIOC_STREAMOFF, &t);
  streaming_ = false;
}

std::optional<V4l2Frame> V4l2Capture::read() {
  if (!streaming_) return std::nullopt;
  for (;;) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    if (xioctl(fd_, VIDIOC_DQBUF, &b) < 0) {
      if (errno == EAGAIN) return std::nullopt;
      throw std::runtime_error("camera device '" + opt_.device + "' failed while streaming (" + std::strerror(errno) +
                               ")");
    }
    const std::int64_t dq_ns = monotonic_ns();
    std::string err;
    const bool converted = !(b.flags & V4L2_BUF_FLAG_ERROR) && b.index < buffers_.size() &&
                           convert_to_gray(fourcc_, static_cast<const std::uint8_t*>(buffers_[b.index].start),
                                           b.bytesused, opt_.width, opt_.height, bytesperline_, gray_, &err);
    if (xioctl(fd_, VIDIOC_QBUF, &b) < 0)
      throw std::runtime_error("camera device '" + opt_.device + "': VIDIOC_QBUF failed (" + std::strerror(errno) +
                               ")");
    std::uint32_t gap = 0;
    if (have_seq_ && b.sequence > last_seq_ + 1) gap = b.sequence - last_seq_ - 1;
    have_seq_ = true;
    last_seq_ = b.sequence;
    dropped_ += gap;
    if (!converted) {
      ++dropped_;  // a corrupt frame is a lost frame
      continue;
    }
    V4l2Frame f;
    f.data = gray_.data();
    f.width = opt_.width;
    f.height = opt_.height;
    f.stride = opt_.width;
    f.sequence = b.sequence;
    f.dropped_before = gap;
    f.exposure_s = current_exposure_s();
    f.gain = current_gain();
    const auto exposure_ns = static_cast<std::int64_t>(f.exposure_s * 1e9);
    const bool monotonic = (b.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC &&
                           (b.timestamp.tv_sec != 0 || b.timestamp.tv_usec != 0);
    const std::int64_t stamp =
        monotonic ? static_cast<std::int64_t>(b.timestamp.tv_sec) * 1'000'000'000 + b.timestamp.tv_usec * 1000LL
                  : dq_ns;
    const bool start_of_exposure =
        monotonic && (b.flags & V4L2_BUF_FLAG_TSTAMP_SRC_MASK) == V4L2_BUF_FLAG_TSTAMP_SRC_SOE;
    f.exposure_start_ns = start_of_exposure ? stamp : stamp - exposure_ns;
    return f;
  }
}

}  // namespace fires::vision
