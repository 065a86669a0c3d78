#include "fires/vision/file_source.hpp"

#include <glob.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

namespace fires::vision {

namespace {
bool looks_like_video(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const char* v : {".avi", ".mp4", ".mkv", ".mov", ".webm", ".m4v", ".mjpeg", ".mjpg", ".mpg", ".mpeg", ".ogv"})
    if (ext == v) return true;
  return false;
}

cv::Mat to_gray8(const cv::Mat& in) {
  cv::Mat g = in;
  if (g.channels() == 3)
    cv::cvtColor(g, g, cv::COLOR_BGR2GRAY);
  else if (g.channels() == 4)
    cv::cvtColor(g, g, cv::COLOR_BGRA2GRAY);
  if (g.depth() == CV_16U)
    g.convertTo(g, CV_8U, 1.0 / 256.0);
  else if (g.depth() != CV_8U)
    g.convertTo(g, CV_8U);
  return g;
}
}  // namespace

std::vector<std::string> expand_glob(const std::string& pattern) {
  glob_t g{};
  std::vector<std::string> out;
  if (::glob(pattern.c_str(), 0, nullptr, &g) == 0)
    for (std::size_t i = 0; i < g.gl_pathc; ++i) out.emplace_back(g.gl_pathv[i]);
  ::globfree(&g);
  std::sort(out.begin(), out.end());
  return out;
}

FileSource::FileSource(const FileSourceOptions& o) : opt_(o) {
  if (o.inputs.empty()) throw std::invalid_argument("files source: no input files given");
  if (o.fps < 0 || !std::isfinite(o.fps)) throw std::invalid_argument("files source: fps must be ≥ 0");
  for (const auto& in : o.inputs) {
    auto m = expand_glob(in);
    if (m.empty()) throw std::invalid_argument("files source: no file matches '" + in + "'");
    files_.insert(files_.end(), m.begin(), m.end());
  }
  if (files_.size() == 1 && looks_like_video(files_[0])) {
    video_ = std::make_unique<cv::VideoCapture>();
    if (!video_->open(files_[0]))
      throw std::invalid_argument("files source: '" + files_[0] + "' is not a video OpenCV can read");
    width_ = static_cast<int>(video_->get(cv::CAP_PROP_FRAME_WIDTH));
    height_ = static_cast<int>(video_->get(cv::CAP_PROP_FRAME_HEIGHT));
    if (o.fps > 0)
      period_ = 1.0 / o.fps;
    else if (const double f = video_->get(cv::CAP_PROP_FPS); f > 0)
      period_ = 1.0 / f;
    files_.clear();
    return;
  }
  for (const auto& f : files_) {
    if (looks_like_video(f))
      throw std::invalid_argument("files source: '" + f + "' is a video; give a video on its own");
    if (!cv::haveImageReader(f))
      throw std::invalid_argument("files source: '" + f + "' is not an image OpenCV can read");
  }
  if (o.fps > 0) {
    period_ = 1.0 / o.fps;
    for (std::size_t k = 0; k < files_.size(); ++k) times_.push_back(static_cast<double>(k) * period_);
  } else {
    if (o.timestamps.empty())
      throw std::invalid_argument(
          "files source: an image sequence needs fps > 0 or a timestamps file for its own timing");
    std::ifstream in(o.timestamps);
    if (!in) throw std::invalid_argument("files source: cannot read the timestamps file '" + o.timestamps + "'");
    std::string line;
    int lineno = 0;
    while (std::getline(in, line)) {
      ++lineno;
      if (const auto h = line.find('#'); h != std::string::npos) line.resize(h);
      std::istringstream ls(line);
      double t;
      if (!(ls >> t)) {
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        throw std::invalid_argument(o.timestamps + ":" + std::to_string(lineno) + ": expected a time in seconds");
      }
      if (!std::isfinite(t) || (!times_.empty() && t <= times_.back()))
        throw std::invalid_argument(o.timestamps + ":" + std::to_string(lineno) +
                                    ": times must be finite and increasing");
      times_.push_back(t);
    }
    if (times_.size() != files_.size())
      throw std::invalid_argument("files source: '" + o.timestamps + "' has " + std::to_string(times_.size()) +
                                  " times for " + std::to_string(files_.size()) + " images");
    const double t0 = times_.front();
    for (auto& t : times_) t -= t0;
    period_ = times_.size() > 1 ? times_.back() / static_cast<double>(times_.size() - 1) : 0.0;
  }
  const cv::Mat first = cv::imread(files_[0], cv::IMREAD_UNCHANGED);
  if (first.empty()) throw std::invalid_argument("files source: '" + files_[0] + "' cannot be decoded");
  width_ = first.cols;
  height_ = first.rows;
}

FileSource::~FileSource() = default;

std::optional<FileSource::Frame> FileSource::next() {
  Frame f;
  if (video_) {
    cv::Mat img;
    if (!video_->read(img)) {
      if (!opt_.loop || emitted_ == 0) return std::nullopt;
      video_->set(cv::CAP_PROP_POS_FRAMES, 0);
      loop_offset_ = last_t_ + period_;
      first_video_t_ = -1;
      if (!video_->read(img)) return std::nullopt;
    }
    const double ms = video_->get(cv::CAP_PROP_POS_MSEC);
    double t;
    if (opt_.fps > 0 || !(ms >= 0)) {
      t = static_cast<double>(emitted_) * period_;
    } else {
      if (first_video_t_ < 0) first_video_t_ = ms * 1e-3;
      t = loop_offset_ + ms * 1e-3 - first_video_t_;
    }
    f.gray = to_gray8(img);
    f.t = t;
    f.name = opt_.inputs[0];
  } else {
    if (pos_ >= files_.size()) {
      if (!opt_.loop) return std::nullopt;
      pos_ = 0;
      loop_offset_ = last_t_ + (period_ > 0 ? period_ : 0.0);
    }
    const std::string& path = files_[pos_];
    const cv::Mat img = cv::imread(path, cv::IMREAD_UNCHANGED);
    if (img.empty()) throw std::runtime_error("files source: '" + path + "' cannot be decoded");
    f.gray = to_gray8(img);
    f.t = loop_offset_ + times_[pos_];
    f.name = path;
    ++pos_;
  }
  if (f.gray.cols != width_ || f.gray.rows != height_)
    throw std::runtime_error("files source: '" + f.name + "' is " + std::to_string(f.gray.cols) + "x" +
                             std::to_string(f.gray.rows) + ", the sequence is " + std::to_string(width_) + "x" +
                             std::to_string(height_));
  if (!f.gray.isContinuous()) f.gray = f.gray.clone();
  f.index = emitted_++;
  last_t_ = f.t;
  return f;
}

}  // namespace fires::vision
