#include "fires/vision/calibration.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <stdexcept>

#include <Eigen/LU>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

namespace fires::vision {

namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

template <int R, int C>
cv::Mat to_cv(const Eigen::Matrix<double, R, C>& m) {
  cv::Mat out;
  cv::eigen2cv(m, out);
  return out;
}

cv::Mat dist_to_cv(const Distortion& d) { return (cv::Mat_<double>(1, 5) << d.k1, d.k2, d.p1, d.p2, d.k3); }

struct Reader {
  const cv::FileStorage& fs;
  const std::string& path;

  [[noreturn]] void fail(const std::string& what) const { throw std::invalid_argument(path + ": " + what); }

  cv::FileNode node(const char* key) const {
    cv::FileNode n = fs[key];
    if (n.empty() || n.isNone()) fail(std::string("missing '") + key + "'");
    return n;
  }
  cv::Mat mat(const char* key, int rows, int cols) const {
    cv::Mat m;
    try {
      node(key) >> m;
    } catch (const cv::Exception&) {
      fail(std::string("'") + key + "' is not an opencv-matrix");
    }
    if (m.empty()) fail(std::string("'") + key + "' is not an opencv-matrix");
    if (m.total() == static_cast<std::size_t>(rows * cols) && (m.rows == 1 || m.cols == 1) && (rows == 1 || cols == 1))
      m = m.reshape(1, rows);
    if (m.rows != rows || m.cols != cols)
      fail(std::string("'") + key + "' must be " + std::to_string(rows) + "x" + std::to_string(cols) + ", found " +
           std::to_string(m.rows) + "x" + std::to_string(m.cols));
    m.convertTo(m, CV_64F);
    for (int r = 0; r < m.rows; ++r)
      for (int c = 0; c < m.cols; ++c)
        if (!std::isfinite(m.at<double>(r, c))) fail(std::string("'") + key + "' has a non-finite entry");
    return m;
  }
  template <int R, int C>
  Eigen::Matrix<double, R, C> eig(const char* key) const {
    Eigen::Matrix<double, R, C> e;
    cv::cv2eigen(mat(key, R, C), e);
    return e;
  }
  double num(const char* key, double def) const {
    cv::FileNode n = fs[key];
    if (n.empty() || n.isNone()) return def;
    if (!n.isReal() && !n.isInt()) fail(std::string("'") + key + "' must be a number");
    return static_cast<double>(n);
  }
  int integer(const char* key) const {
    cv::FileNode n = node(key);
    if (!n.isInt()) fail(std::string("'") + key + "' must be an integer");
    return static_cast<int>(n);
  }
  std::string str(const char* key, const std::string& def) const {
    cv::FileNode n = fs[key];
    if (n.empty() || n.isNone()) return def;
    if (!n.isString()) fail(std::string("'") + key + "' must be a string");
    return static_cast<std::string>(n);
  }
};

void set_intrinsics(CameraModel& cam, const Eigen::Matrix3d& K, const cv::Mat& D, int w, int h) {
  cam.intr.width = w;
  cam.intr.height = h;
  cam.intr.fx = K(0, 0);
  cam.intr.fy = K(1, 1);
  cam.intr.cx = K(0, 2);
  cam.intr.cy = K(1, 2);
  cam.intr.dist = {D.at<double>(0, 0), D.at<double>(0, 1), D.at<double>(0, 2), D.at<double>(0, 3), D.at<double>(0, 4)};
}

std::string iso_now() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace

void StereoCalibration::update_derived() {
  if (left.intr.width != right.intr.width || left.intr.height != right.intr.height)
    throw std::invalid_argument("stereo calibration: the two cameras must have the same image size");
  if (!(right.t.norm() > 0)) throw std::invalid_argument("stereo calibration: the baseline is zero");
  // Relative pose right ← left (left may not be at the world origin in a hand-made model).
  const Eigen::Matrix3d Rrel = right.R * left.R.transpose();
  const Eigen::Vector3d Trel = right.t - Rrel * left.t;
  E = skew(Trel) * Rrel;
  F = right.intr.K().inverse().transpose() * E * left.intr.K().inverse();
  if (F(2, 2) != 0) F /= F(2, 2);
  cv::Mat r1, r2, p1, p2, q;
  cv::stereoRectify(to_cv(left.intr.K()), dist_to_cv(left.intr.dist), to_cv(right.intr.K()),
                    dist_to_cv(right.intr.dist), cv::Size(left.intr.width, left.intr.height), to_cv(Rrel),
                    to_cv(Eigen::Matrix<double, 3, 1>(Trel)), r1, r2, p1, p2, q, cv::CALIB_ZERO_DISPARITY, 0);
  cv::cv2eigen(r1, R1);
  cv::cv2eigen(r2, R2);
  cv::cv2eigen(p1, P1);
  cv::cv2eigen(p2, P2);
  cv::cv2eigen(q, Q);
}

StereoCalibration StereoCalibration::load(const std::string& path) {
  if (!std::filesystem::exists(path)) throw std::invalid_argument(path + ": calibration file does not exist");
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ)) throw std::invalid_argument(path + ": cannot read the calibration file");
  } catch (const cv::Exception& e) {
    throw std::invalid_argument(path + ": not an OpenCV FileStorage YAML calibration (" + e.msg + ")");
  }
  const Reader rd{fs, path};
  StereoCalibration c;
  c.rig = rd.str("rig", "");
  c.left.name = rd.str("camera_left", "left");
  c.right.name = rd.str("camera_right", "right");
  const int w = rd.integer("image_width"), h = rd.integer("image_height");
  if (w <= 0 || h <= 0) rd.fail("image size must be positive");
  // One key at a time, so the first missing key is the one reported.
  const Eigen::Matrix3d K1 = rd.eig<3, 3>("K1");
  const cv::Mat D1 = rd.mat("D1", 1, 5);
  const Eigen::Matrix3d K2 = rd.eig<3, 3>("K2");
  const cv::Mat D2 = rd.mat("D2", 1, 5);
  set_intrinsics(c.left, K1, D1, w, h);
  set_intrinsics(c.right, K2, D2, w, h);
  c.right.R = rd.eig<3, 3>("R");
  c.right.t = rd.eig<3, 1>("T");
  c.E = rd.eig<3, 3>("E");
  c.F = rd.eig<3, 3>("F");
  c.R1 = rd.eig<3, 3>("R1");
  c.R2 = rd.eig<3, 3>("R2");
  c.P1 = rd.eig<3, 4>("P1");
  c.P2 = rd.eig<3, 4>("P2");
  c.Q = rd.eig<4, 4>("Q");
  c.rms_left = rd.num("rms_left", 0);
  c.rms_right = rd.num("rms_right", 0);
  c.rms_stereo = rd.num("rms_stereo", 0);
  c.views = static_cast<int>(rd.num("views", 0));
  try {
    c.left.validate();
    c.right.validate();
  } catch (const std::invalid_argument& e) {
    rd.fail(e.what());
  }
  return c;
}

void StereoCalibration::save(const std::string& path) const {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    cv::FileStorage fs(tmp, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) throw std::runtime_error("cannot write " + path);
    fs.writeComment(
        "FIRES stereo calibration (thesis §4.1.1, Zhang's method). Lengths in metres; world = left camera.");
    fs << "rig" << rig << "camera_left" << left.name << "camera_right" << right.name;
    fs << "image_width" << left.intr.width << "image_height" << left.intr.height;
    fs << "K1" << to_cv(left.intr.K()) << "D1" << dist_to_cv(left.intr.dist);
    fs << "K2" << to_cv(right.intr.K()) << "D2" << dist_to_cv(right.intr.dist);
    const Eigen::Matrix3d Rrel = right.R * left.R.transpose();
    const Eigen::Matrix<double, 3, 1> Trel = right.t - Rrel * left.t;
    fs << "R" << to_cv(Rrel) << "T" << to_cv(Trel);
    fs << "E" << to_cv(E) << "F" << to_cv(F);
    fs << "R1" << to_cv(R1) << "R2" << to_cv(R2) << "P1" << to_cv(P1) << "P2" << to_cv(P2) << "Q" << to_cv(Q);
    fs << "rms_left" << rms_left << "rms_right" << rms_right << "rms_stereo" << rms_stereo;
    fs << "views" << views << "created" << iso_now();
    fs.release();
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error("cannot write " + path + ": " + ec.message());
  }
}

}  // namespace fires::vision
