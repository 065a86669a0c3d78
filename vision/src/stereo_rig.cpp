#include "fires/vision/stereo_rig.hpp"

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

#include "fires/vision/rig.hpp"

namespace fires::vision {

namespace {

template <int R, int C>
cv::Mat to_cv(const Eigen::Matrix<double, R, C>& m) {
  cv::Mat out;
  cv::eigen2cv(m, out);
  return out;
}

cv::Mat dist_to_cv(const Distortion& d) { return (cv::Mat_<double>(1, 5) << d.k1, d.k2, d.p1, d.p2, d.k3); }

Distortion dist_from_cv(const cv::Mat& D) {
  return {D.at<double>(0, 0), D.at<double>(0, 1), D.at<double>(0, 2), D.at<double>(0, 3), D.at<double>(0, 4)};
}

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

std::string iso_now() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace

Eigen::Matrix3d StereoRig::essential() const {
  Eigen::Matrix3d tx;
  tx << 0, -T.z(), T.y(), T.z(), 0, -T.x(), -T.y(), T.x(), 0;
  return tx * R;
}

Eigen::Matrix3d StereoRig::fundamental() const {
  return right.K().inverse().transpose() * essential() * left.K().inverse();
}

void StereoRig::validate() const {
  left.validate();
  right.validate();
  if (!R.allFinite() || !T.allFinite()) throw std::invalid_argument("stereo extrinsics R, T have non-finite entries");
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0)
    throw std::invalid_argument("stereo rotation R is not a rotation matrix");
  if (!(T.norm() > 1e-6)) throw std::invalid_argument("stereo baseline T is zero");
}

void StereoRig::update_rectification() {
  if (left.width != right.width || left.height != right.height)
    throw std::invalid_argument("stereo rig: the two cameras must have the same image size");
  if (!(T.norm() > 0)) throw std::invalid_argument("stereo rig: the baseline is zero");
  cv::Mat r1, r2, p1, p2, q;
  cv::stereoRectify(to_cv(left.K()), dist_to_cv(left.dist), to_cv(right.K()), dist_to_cv(right.dist),
                    cv::Size(left.width, left.height), to_cv(R), to_cv(Eigen::Matrix<double, 3, 1>(T)), r1, r2, p1, p2,
                    q, cv::CALIB_ZERO_DISPARITY, 0);
  cv::cv2eigen(r1, rectification.R1);
  cv::cv2eigen(r2, rectification.R2);
  cv::cv2eigen(p1, rectification.P1);
  cv::cv2eigen(p2, rectification.P2);
  cv::cv2eigen(q, rectification.Q);
}

StereoRig StereoRig::parallel(double f, double cx, double cy, int width, int height, double baseline, double k1) {
  StereoRig g;
  CameraModel c;
  c.fx = c.fy = f;
  c.cx = cx;
  c.cy = cy;
  c.dist = {k1, 0, 0, 0, 0};
  c.width = width;
  c.height = height;
  g.left = g.right = c;
  g.left.name = "left";
  g.right.name = "right";
  g.T = Eigen::Vector3d(-baseline, 0, 0);
  return g;
}

StereoRig StereoRig::load(const std::string& path) {
  if (!std::filesystem::exists(path)) throw std::invalid_argument(path + ": calibration file does not exist");
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ)) throw std::invalid_argument(path + ": cannot read the calibration file");
  } catch (const cv::Exception& e) {
    throw std::invalid_argument(path + ": not an OpenCV FileStorage YAML calibration (" + e.msg + ")");
  }
  const Reader rd{fs, path};
  StereoRig c;
  c.name = rd.str("rig", "");
  const std::string left_name = rd.str("camera_left", "left"), right_name = rd.str("camera_right", "right");
  const int w = rd.integer("image_width"), h = rd.integer("image_height");
  if (w <= 0 || h <= 0) rd.fail("image size must be positive");
  // One key at a time, so the first missing key is the one reported.
  const Eigen::Matrix3d K1 = rd.eig<3, 3>("K1");
  const Distortion D1 = dist_from_cv(rd.mat("D1", 1, 5));
  const Eigen::Matrix3d K2 = rd.eig<3, 3>("K2");
  const Distortion D2 = dist_from_cv(rd.mat("D2", 1, 5));
  c.R = rd.eig<3, 3>("R");
  c.T = rd.eig<3, 1>("T");
  rd.eig<3, 3>("E");  // derived from K, R, T; required so that a truncated file is noticed
  rd.eig<3, 3>("F");
  c.rectification.R1 = rd.eig<3, 3>("R1");
  c.rectification.R2 = rd.eig<3, 3>("R2");
  c.rectification.P1 = rd.eig<3, 4>("P1");
  c.rectification.P2 = rd.eig<3, 4>("P2");
  c.rectification.Q = rd.eig<4, 4>("Q");
  c.rms_left = rd.num("rms_left", 0);
  c.rms_right = rd.num("rms_right", 0);
  c.rms_stereo = rd.num("rms_stereo", 0);
  c.views = static_cast<int>(rd.num("views", 0));
  try {
    c.left = CameraModel::from_K(left_name, K1, D1, w, h);
    c.right = CameraModel::from_K(right_name, K2, D2, w, h);
    c.validate();
  } catch (const std::invalid_argument& e) {
    rd.fail(e.what());
  }
  return c;
}

void StereoRig::save(const std::string& path) const {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    cv::FileStorage fs(tmp, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) throw std::runtime_error("cannot write " + path);
    fs.writeComment(
        "FIRES stereo calibration (thesis §4.1.1, Zhang's method). Lengths in metres; world = left camera.");
    fs << "rig" << name << "camera_left" << left.name << "camera_right" << right.name;
    fs << "image_width" << left.width << "image_height" << left.height;
    fs << "K1" << to_cv(left.K()) << "D1" << dist_to_cv(left.dist);
    fs << "K2" << to_cv(right.K()) << "D2" << dist_to_cv(right.dist);
    fs << "R" << to_cv(R) << "T" << to_cv(Eigen::Matrix<double, 3, 1>(T));
    Eigen::Matrix3d F = fundamental();
    if (F(2, 2) != 0) F /= F(2, 2);
    fs << "E" << to_cv(essential()) << "F" << to_cv(F);
    const auto& r = rectification;
    fs << "R1" << to_cv(r.R1) << "R2" << to_cv(r.R2) << "P1" << to_cv(r.P1) << "P2" << to_cv(r.P2) << "Q" << to_cv(r.Q);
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

StereoRig load_stereo_rig(const std::string& calibration, const std::string& rig) {
  if (!calibration.empty()) return StereoRig::load(calibration);
  if (rig.empty()) throw std::invalid_argument("no calibration file and no rig given");
  StereoRig s = Rig::load(Rig::resolve(rig)).ideal_calibration();
  s.validate();
  return s;
}

}  // namespace fires::vision
