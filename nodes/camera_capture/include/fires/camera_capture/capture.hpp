// fires/camera_capture/capture.hpp — the camera capture stage as a whole: the source of the params
// (V4L2 device, recorded files, simulated camera, emulated or real Wiimote) run on a Host that
// gives it a clock, timers, fd watches and the outputs. The node's Host is the runtime's node;
// a test's Host is a fake clock and vectors, so the stage runs without ZeroMQ.
//
//   Capture capture(params, host);   // opens and checks the source; throws std::invalid_argument
//   capture.start();                 // on the node's start; frames then arrive at the host
//   capture.stop();                  // on the node's stop
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "fires/camera_capture/camera_capture.hpp"
#include "fires/msgs/messages.hpp"

namespace fires::camera_capture {

/// An 8-bit gray frame as the sources give it: width × height, rows `stride` apart.
struct FrameView {
  const std::string& camera;
  std::uint64_t index = 0;
  const std::uint8_t* data = nullptr;
  int width = 0, height = 0, stride = 0;
  std::int64_t exposure_start_ns = 0;
  double exposure_s = 0, gain = 0;
  std::uint32_t dropped_before = 0;
};

/// What the stage needs from its surroundings. Outputs by source: frame() for v4l2, files and
/// synthetic; blobs() for wiimote-sim and wiimote; truth() for synthetic and wiimote-sim.
class Host {
 public:
  virtual ~Host() = default;
  virtual std::int64_t now_ns() = 0;
  /// The launch's common motion epoch (docs/architecture.md §2).
  virtual std::int64_t epoch_ns() = 0;
  virtual void after(double seconds, std::function<void()> cb) = 0;
  /// Calls cb whenever fd is readable.
  virtual void watch(int fd, std::function<void()> cb) = 0;
  /// Ends the run with exit code `code` (0 done, 1 a device or file failed).
  virtual void stop(int code) = 0;
  virtual void info(const std::string& text) = 0;
  /// A diagnostic about camera `camera`: a warning (frames dropped) or an error (device failed).
  virtual void diagnostic(bool error, const std::string& code, const std::string& text, const std::string& camera) = 0;
  virtual void frame(const FrameView& f) = 0;
  virtual void blobs(const msgs::BlobListT& b) = 0;
  virtual void truth(const msgs::GroundTruthT& t) = 0;
};

class Capture {
 public:
  /// Opens and checks the source of p (validated Params). Throws std::invalid_argument naming the
  /// input and the problem (bad rig, scene, motion, files; missing or unsuitable device).
  Capture(const Params& p, Host& host);
  void start() { start_(); }
  void stop() {
    if (stop_) stop_();
  }

 private:
  std::function<void()> start_, stop_;
};

}  // namespace fires::camera_capture
