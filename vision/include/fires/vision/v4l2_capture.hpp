// fires/vision/v4l2_capture.hpp — a Video4Linux2 camera as an 8-bit gray frame source.
//
// Memory-mapped streaming (VIDIOC_REQBUFS/QBUF/DQBUF) with ≥ 4 buffers; pixel formats GREY,
// YUYV (the Y plane) and MJPEG (decoded by OpenCV) all delivered as 8-bit gray; the frame rate
// through VIDIOC_S_PARM; controls set by name (the driver's control names lower-cased with
// non-alphanumerics → '_': "exposure_time_absolute", "gain", "auto_exposure", ...).
//
// Time: the driver's buffer timestamp is CLOCK_MONOTONIC for every modern driver
// (V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC); when it marks the end of the frame rather than the start
// of exposure, the exposure time (when known) is subtracted; drivers without monotonic
// timestamps get the dequeue time. Frame drops come from gaps in the buffer sequence numbers.
// A stereo webcam such as the Minoru is two devices: use two instances.
//
// Errors: the constructor throws V4l2Error (an std::invalid_argument, so nodes exit 2) with one
// sentence naming the device: missing, not a capture device, busy, or lacking the format/size
// (listing what it offers). read() throws std::runtime_error when the device fails mid-stream.
//
//   V4l2Capture cam({.device = "/dev/video0", .width = 640, .height = 480, .fps = 30});
//   cam.start();
//   node.watch_fd(cam.fd(), POLLIN, [&](short) { while (auto f = cam.read()) publish(*f); });
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace fires::vision {

class V4l2Error : public std::invalid_argument {
 public:
  enum class Kind { Missing, NotCapture, Busy, Format, Control, Other };
  V4l2Error(Kind k, const std::string& what) : std::invalid_argument(what), kind(k) {}
  Kind kind;
};

struct V4l2Options {
  std::string device = "/dev/video0";
  int width = 640;
  int height = 480;
  double fps = 30;
  /// "GREY", "YUYV", "MJPG" or "auto" (the first of those the device offers at the size).
  std::string pixel_format = "auto";
  int buffers = 4;
  /// Controls to set after opening, as (name, value); applied in order.
  std::vector<std::pair<std::string, std::int64_t>> controls = {};
};

struct V4l2Frame {
  /// 8-bit gray, width × height, rows `stride` apart (valid until the next read()).
  const std::uint8_t* data = nullptr;
  int width = 0, height = 0, stride = 0;
  /// Start of exposure, CLOCK_MONOTONIC ns.
  std::int64_t exposure_start_ns = 0;
  /// Driver sequence number.
  std::uint32_t sequence = 0;
  /// Frames the driver skipped just before this one.
  std::uint32_t dropped_before = 0;
  /// Exposure time, s (0 when the device does not say).
  double exposure_s = 0;
  double gain = 0;
};

struct V4l2Control {
  std::string name;  // normalised
  std::uint32_t id = 0;
  std::int64_t minimum = 0, maximum = 0, step = 1, default_value = 0;
  std::string type;
};

class V4l2Capture {
 public:
  explicit V4l2Capture(const V4l2Options& options);
  ~V4l2Capture();
  V4l2Capture(const V4l2Capture&) = delete;
  V4l2Capture& operator=(const V4l2Capture&) = delete;

  int fd() const { return fd_; }
  /// Driver and card names, format, size and rate actually in use.
  std::string description() const;
  const std::vector<V4l2Control>& controls() const { return controls_; }
  /// Sets a control by normalised name. Throws V4l2Error (unknown name listing the known ones,
  /// value out of range, or refused by the driver).
  void set_control(const std::string& name, std::int64_t value);

  void start();
  void stop();
  /// Dequeues and converts one frame without blocking; nullopt when none is ready.
  std::optional<V4l2Frame> read();
  /// Frames the driver skipped since start (from sequence numbers).
  std::uint64_t dropped() const { return dropped_; }

 private:
  struct Buffer {
    void* start = nullptr;
    std::size_t length = 0;
  };
  void query_controls();
  double current_exposure_s() const;
  double current_gain() const;

  V4l2Options opt_;
  int fd_ = -1;
  std::uint32_t fourcc_ = 0;
  int bytesperline_ = 0;
  std::string driver_, card_;
  double fps_actual_ = 0;
  std::vector<Buffer> buffers_;
  std::vector<V4l2Control> controls_;
  std::vector<std::uint8_t> gray_;
  bool streaming_ = false;
  bool have_seq_ = false;
  std::uint32_t last_seq_ = 0;
  std::uint64_t dropped_ = 0;
};

/// "Exposure Time, Absolute" → "exposure_time_absolute".
std::string normalize_control_name(const std::string& driver_name);
/// FOURCC as text ("YUYV").
std::string fourcc_to_string(std::uint32_t fourcc);
/// Converts one captured buffer to 8-bit gray (GREY copied, YUYV → Y, MJPEG decoded). Returns
/// false (with `error`) when the data is malformed or the format unsupported.
bool convert_to_gray(std::uint32_t fourcc, const std::uint8_t* data, std::size_t bytes, int width, int height,
                     int bytesperline, std::vector<std::uint8_t>& gray, std::string* error);

}  // namespace fires::vision
