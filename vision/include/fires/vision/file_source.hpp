// fires/vision/file_source.hpp — recorded sessions as a frame source: an image sequence (glob
// patterns and/or file names, sorted per pattern) or one video file read through OpenCV.
//
// Timing: with fps > 0 frame k is at k / fps seconds. With fps = 0 the source keeps its own
// timing: a video's frame timestamps (CAP_PROP_POS_MSEC), or for images a timestamps file (one
// time in seconds per image, increasing; `#` comments). Times are relative to the first frame.
// Frames are converted to 8-bit gray (16-bit images keep their high byte); every frame must have
// the size of the first.
//
//   FileSource src({.inputs = {"rec/left_*.png"}, .fps = 30});
//   while (auto f = src.next()) use(f->gray, f->t);
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace cv {
class VideoCapture;
}

namespace fires::vision {

struct FileSourceOptions {
  /// Glob patterns, image files, or a single video file.
  std::vector<std::string> inputs = {};
  /// Playback rate; 0 = the source's own timing.
  double fps = 0;
  /// Image sequences with fps = 0: one time (s) per image.
  std::string timestamps = {};
  /// Start over at the end (times keep increasing).
  bool loop = false;
};

class FileSource {
 public:
  struct Frame {
    cv::Mat gray;
    /// Seconds since the first frame.
    double t = 0;
    std::uint64_t index = 0;
    std::string name;
  };

  /// Expands and checks the inputs. Throws std::invalid_argument naming the input and the
  /// problem (no match, unreadable, not an image or video, timestamps missing or inconsistent).
  explicit FileSource(const FileSourceOptions& options);
  ~FileSource();

  /// The next frame; nullopt at the end. Throws std::runtime_error for a frame that cannot be
  /// decoded or changes size.
  std::optional<Frame> next();

  bool is_video() const { return video_ != nullptr; }
  /// Images in the sequence (0 for a video).
  std::size_t size() const { return files_.size(); }
  const std::vector<std::string>& files() const { return files_; }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  FileSourceOptions opt_;
  std::vector<std::string> files_;
  std::vector<double> times_;
  std::unique_ptr<cv::VideoCapture> video_;
  std::size_t pos_ = 0;
  std::uint64_t emitted_ = 0;
  double loop_offset_ = 0, first_video_t_ = -1, last_t_ = 0, period_ = 0;
  int width_ = 0, height_ = 0;
};

/// Sorted paths matching a glob pattern (a plain existing path matches itself).
std::vector<std::string> expand_glob(const std::string& pattern);

}  // namespace fires::vision
