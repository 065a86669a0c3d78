#include "fires/vision/stereo_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

namespace fires::vision {

namespace {

constexpr int kSub = 3;             // sub-samples per pixel and axis
constexpr double kLensSigma = 0.6;  // px, lens PSF of the synthetic views
constexpr double kDarkDn = 30, kWhiteDn = 200, kSceneDn = 70;

/// Ideal normalised coordinates of each sub-sample of each pixel of a camera (NaN where a pixel
/// cannot be undistorted: it sees the background).
std::vector<Eigen::Vector2f> subsample_rays(const CameraModel& cam) {
  const int w = cam.width, h = cam.height;
  std::vector<Eigen::Vector2f> rays(static_cast<std::size_t>(w) * h * kSub * kSub);
  std::size_t i = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int sy = 0; sy < kSub; ++sy)
        for (int sx = 0; sx < kSub; ++sx) {
          const Eigen::Vector2d px(x + (sx + 0.5) / kSub - 0.5, y + (sy + 0.5) / kSub - 0.5);
          const auto xn = cam.undistort(px);
          rays[i++] = xn ? Eigen::Vector2f(xn->cast<float>())
                         : Eigen::Vector2f::Constant(std::numeric_limits<float>::quiet_NaN());
        }
  return rays;
}

cv::Mat render_with_rays(const RigCamera& cam, const std::vector<Eigen::Vector2f>& rays, const SensorModel& sensor,
                         const CalibrationPattern& p, const BoardPose& pose, std::uint64_t seed, bool noise) {
  const int w = cam.model.width, h = cam.model.height;
  // Board plane in camera coordinates: X = Rcb·P + tcb; normal n, offset d = n·tcb.
  const Eigen::Matrix3d Rcb = cam.pose.R * pose.R;
  const Eigen::Vector3d tcb = cam.pose.R * pose.t + cam.pose.t;
  const Eigen::Vector3d n = Rcb.col(2);
  const double d = n.dot(tcb);
  cv::Mat img(h, w, CV_32F);
  std::size_t i = 0;
  for (int y = 0; y < h; ++y) {
    float* row = img.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      double acc = 0;
      for (int s = 0; s < kSub * kSub; ++s, ++i) {
        const Eigen::Vector3d r(rays[i].x(), rays[i].y(), 1.0);
        const double denom = n.dot(r);
        double v = kSceneDn;
        if (std::abs(denom) > 1e-12) {
          const double lambda = d / denom;
          if (lambda > 0) {
            const Eigen::Vector3d P = Rcb.transpose() * (lambda * r - tcb);
            const double refl = p.reflectance(P.x(), P.y());
            if (refl >= 0) v = kDarkDn + (kWhiteDn - kDarkDn) * refl;
          }
        }
        acc += v;
      }
      row[x] = static_cast<float>(acc / (kSub * kSub));
    }
  }
  cv::GaussianBlur(img, img, cv::Size(0, 0), kLensSigma);
  cv::Mat out(h, w, CV_8U);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, 1);
  const double read2 = sensor.read_noise_dn * sensor.read_noise_dn;
  const double inv_gain = sensor.electrons_per_dn > 0 ? 1.0 / sensor.electrons_per_dn : 0.0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double v = img.at<float>(y, x);
      if (noise) v += std::sqrt(read2 + v * inv_gain) * g(rng);
      out.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(std::clamp(std::nearbyint(v), 0.0, sensor.max_dn()));
    }
  return out;
}

Eigen::Matrix3d rot(const Eigen::Vector3d& axis, double a) { return Eigen::AngleAxisd(a, axis).toRotationMatrix(); }

}  // namespace

CalibrationPattern CalibrationPattern::parse(const std::string& kind, const std::string& size, double square) {
  CalibrationPattern p;
  if (kind == "chessboard")
    p.kind = Kind::Chessboard;
  else if (kind == "circles")
    p.kind = Kind::Circles;
  else if (kind == "acircles")
    p.kind = Kind::AsymmetricCircles;
  else
    throw std::invalid_argument("unknown pattern '" + kind + "' (use chessboard, circles or acircles)");
  const auto x = size.find('x');
  try {
    if (x == std::string::npos) throw std::invalid_argument("");
    std::size_t u1 = 0, u2 = 0;
    p.cols = std::stoi(size.substr(0, x), &u1);
    p.rows = std::stoi(size.substr(x + 1), &u2);
    if (u1 != x || u2 != size.size() - x - 1) throw std::invalid_argument("");
  } catch (const std::exception&) {
    throw std::invalid_argument("board size '" + size + "' must be COLSxROWS, e.g. 9x6");
  }
  if (p.cols < 2 || p.rows < 2 || p.cols > 100 || p.rows > 100)
    throw std::invalid_argument("board size '" + size + "' must be 2..100 each way");
  if (p.kind == Kind::Chessboard && p.cols == p.rows)
    throw std::invalid_argument("a square chessboard (" + size +
                                ") is ambiguous; use one odd and one even count, e.g. 9x6");
  if (!(square > 0 && square < 1)) throw std::invalid_argument("square size must be in (0, 1) m");
  p.square = square;
  return p;
}

std::string CalibrationPattern::name() const {
  const char* k = kind == Kind::Chessboard ? "chessboard"
                  : kind == Kind::Circles  ? "circle grid"
                                           : "asymmetric circle grid";
  return std::string(k) + " " + std::to_string(cols) + "x" + std::to_string(rows);
}

std::vector<cv::Point3f> CalibrationPattern::object_points() const {
  std::vector<cv::Point3f> pts;
  const auto s = static_cast<float>(square);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j)
      pts.emplace_back(
          kind == Kind::AsymmetricCircles ? static_cast<float>(2 * j + i % 2) * s : static_cast<float>(j) * s,
          static_cast<float>(i) * s, 0.f);
  return pts;
}

std::pair<Eigen::Vector2d, Eigen::Vector2d> CalibrationPattern::extent() const {
  const double s = square;
  switch (kind) {
    case Kind::Chessboard: return {{-2 * s, -2 * s}, {(cols + 1) * s, (rows + 1) * s}};
    case Kind::Circles: return {{-s, -s}, {cols * s, rows * s}};
    case Kind::AsymmetricCircles: return {{-s, -s}, {(2 * (cols - 1) + 2) * s, rows * s}};
  }
  return {};
}

double CalibrationPattern::reflectance(double x, double y) const {
  const auto [lo, hi] = extent();
  if (x < lo.x() || y < lo.y() || x > hi.x() || y > hi.y()) return -1;
  const double s = square;
  if (kind == Kind::Chessboard) {
    if (x < -s || y < -s || x >= cols * s || y >= rows * s) return 1;  // white margin
    const long ix = static_cast<long>(std::floor(x / s)), iy = static_cast<long>(std::floor(y / s));
    return ((ix + iy) & 1) ? 1.0 : 0.0;
  }
  const double r = 0.3 * s;
  const int i = std::clamp(static_cast<int>(std::lround(y / s)), 0, rows - 1);
  double cx;
  if (kind == Kind::Circles) {
    cx = std::clamp(static_cast<double>(std::lround(x / s)), 0.0, static_cast<double>(cols - 1)) * s;
  } else {
    const int j = std::clamp(static_cast<int>(std::lround((x / s - i % 2) / 2)), 0, cols - 1);
    cx = (2 * j + i % 2) * s;
  }
  return std::hypot(x - cx, y - i * s) < r ? 0.0 : 1.0;
}

std::vector<BoardPose> synthetic_board_poses(const Rig& rig, const CalibrationPattern& p, int count,
                                             std::uint64_t seed) {
  if (rig.cameras.size() < 2) throw std::invalid_argument("rig '" + rig.name + "' needs two cameras");
  const auto& cl = rig.cameras[0];
  const auto& cr = rig.cameras[1];
  const double half_fov = std::atan(0.5 * cl.model.width / cl.model.fx);
  const Eigen::Vector3d mid = 0.5 * (cl.pose.centre() + cr.pose.centre());
  const auto [lo, hi] = p.extent();
  const Eigen::Vector2d centre2 = 0.5 * (lo + hi);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uz(0.45, 1.0), ua(-0.6 * half_fov, 0.6 * half_fov), utilt(-40.0, 40.0),
      uroll(-25.0, 25.0);
  std::vector<BoardPose> poses;
  for (int attempt = 0; attempt < 2000 * count && static_cast<int>(poses.size()) < count; ++attempt) {
    const double z = uz(rng);
    const Eigen::Vector3d c = mid + Eigen::Vector3d(z * std::tan(ua(rng)), z * std::tan(0.75 * ua(rng)), z);
    const Eigen::Matrix3d R = rot(Eigen::Vector3d::UnitZ(), uroll(rng) * M_PI / 180) *
                              rot(Eigen::Vector3d::UnitY(), utilt(rng) * M_PI / 180) *
                              rot(Eigen::Vector3d::UnitX(), utilt(rng) * M_PI / 180);
    BoardPose pose{R, c - R * Eigen::Vector3d(centre2.x(), centre2.y(), 0)};
    bool ok = true;
    for (const auto* cam : {&cl, &cr}) {
      // Facing the camera: the camera is on the board's −z side, not too oblique.
      const Eigen::Vector3d to_cam = (cam->pose.centre() - c).normalized();
      if (!(-(R.col(2)).dot(to_cam) > std::cos(60 * M_PI / 180))) ok = false;
      for (const Eigen::Vector2d& corner : {lo, hi, Eigen::Vector2d(lo.x(), hi.y()), Eigen::Vector2d(hi.x(), lo.y())}) {
        const Eigen::Vector3d X = pose.R * Eigen::Vector3d(corner.x(), corner.y(), 0) + pose.t;
        const auto px = cam->model.project(cam->pose.to_camera(X), 0.05);
        if (!px || !cam->model.in_image(*px, 8)) ok = false;
      }
    }
    if (ok) poses.push_back(pose);
  }
  if (poses.empty())
    throw std::invalid_argument("no view of the " + p.name() + " fits in both cameras of rig '" + rig.name + "'");
  return poses;
}

cv::Mat render_board(const RigCamera& cam, const SensorModel& sensor, const CalibrationPattern& p,
                     const BoardPose& pose, std::uint64_t seed, bool noise) {
  return render_with_rays(cam, subsample_rays(cam.model), sensor, p, pose, seed, noise);
}

std::vector<CalibrationView> render_synthetic_views(const Rig& rig, const CalibrationPattern& p, int count,
                                                    std::uint64_t seed, bool noise) {
  const auto poses = synthetic_board_poses(rig, p, count, seed);
  const auto rays_l = subsample_rays(rig.cameras[0].model), rays_r = subsample_rays(rig.cameras[1].model);
  std::vector<CalibrationView> views;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    CalibrationView v;
    char name[32];
    std::snprintf(name, sizeof name, "view_%02zu", i);
    v.name = v.left_source = v.right_source = name;
    v.left = render_with_rays(rig.cameras[0], rays_l, rig.sensor, p, poses[i], seed * 7919 + 2 * i, noise);
    v.right = render_with_rays(rig.cameras[1], rays_r, rig.sensor, p, poses[i], seed * 7919 + 2 * i + 1, noise);
    views.push_back(std::move(v));
  }
  return views;
}

std::optional<std::vector<cv::Point2f>> detect_pattern(const cv::Mat& gray, const CalibrationPattern& p) {
  std::vector<cv::Point2f> pts;
  const cv::Size size(p.cols, p.rows);
  if (p.kind == CalibrationPattern::Kind::Chessboard) {
    // A global threshold finds most boards in ~4 ms; the adaptive one (~60 ms) is the fallback.
    if (!cv::findChessboardCorners(gray, size, pts, cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK) &&
        !cv::findChessboardCorners(
            gray, size, pts, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK))
      return std::nullopt;
    // Refinement window: well inside one square (the nearest neighbouring corner).
    double spacing = 1e9;
    for (int i = 0; i < p.rows; ++i)
      for (int j = 0; j + 1 < p.cols; ++j) {
        const auto a = pts[static_cast<std::size_t>(i * p.cols + j)],
                   b = pts[static_cast<std::size_t>(i * p.cols + j + 1)];
        spacing = std::min(spacing, static_cast<double>(std::hypot(a.x - b.x, a.y - b.y)));
      }
    const int half = std::clamp(static_cast<int>(0.4 * spacing), 2, 11);
    cv::cornerSubPix(gray, pts, cv::Size(half, half), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-4));
  } else {
    const int flags =
        p.kind == CalibrationPattern::Kind::Circles ? cv::CALIB_CB_SYMMETRIC_GRID : cv::CALIB_CB_ASYMMETRIC_GRID;
    if (!cv::findCirclesGrid(gray, size, pts, flags)) return std::nullopt;
  }
  return pts;
}

StereoCalibrationResult calibrate_stereo(const std::vector<CalibrationView>& views, const CalibrationPattern& p,
                                         const StereoCalibrationOptions& opt) {
  StereoCalibrationResult res;
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> img_l, img_r;
  cv::Size size;
  const auto object = p.object_points();
  for (std::size_t i = 0; i < views.size(); ++i) {
    const auto& v = views[i];
    if (v.left.empty() || v.right.empty()) {
      res.rejected.push_back({v.name, "an image is empty"});
      continue;
    }
    if (size.width == 0) size = v.left.size();
    if (v.left.size() != size || v.right.size() != size)
      throw std::invalid_argument("view '" + v.name + "': images are " + std::to_string(v.left.cols) + "x" +
                                  std::to_string(v.left.rows) + " / " + std::to_string(v.right.cols) + "x" +
                                  std::to_string(v.right.rows) + ", the first view's are " +
                                  std::to_string(size.width) + "x" + std::to_string(size.height));
    auto l = detect_pattern(v.left, p);
    auto r = l ? detect_pattern(v.right, p) : std::nullopt;
    if (!l || !r) {
      const std::string which = !l ? "left image " + v.left_source : "right image " + v.right_source;
      res.rejected.push_back({v.name, p.name() + " not found in the " + which});
      if (opt.progress)
        opt.progress(i, views.size(), "view '" + v.name + "': " + res.rejected.back().reason + " — skipped");
      continue;
    }
    // Same corner order in both images (the first-to-last direction must agree).
    const cv::Point2f dl = l->back() - l->front(), dr = r->back() - r->front();
    if (dl.dot(dr) < 0) std::reverse(r->begin(), r->end());
    obj.push_back(object);
    img_l.push_back(std::move(*l));
    img_r.push_back(std::move(*r));
    res.used.push_back(v.name);
    if (opt.progress) opt.progress(i, views.size(), "view '" + v.name + "': " + p.name() + " found");
  }
  if (obj.size() < 3)
    throw std::invalid_argument("only " + std::to_string(obj.size()) + " of " + std::to_string(views.size()) +
                                " views show the " + p.name() + " in both images; at least 3 are needed");
  int flags = 0;
  if (!opt.estimate_k3) flags |= cv::CALIB_FIX_K3;
  if (opt.fix_tangential) flags |= cv::CALIB_ZERO_TANGENT_DIST;
  cv::Mat K1, D1, K2, D2, R, T, E, F, per_view;
  std::vector<cv::Mat> rv, tv;
  const cv::TermCriteria crit(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-10);
  const double rms_l = cv::calibrateCamera(obj, img_l, size, K1, D1, rv, tv, flags, crit);
  const double rms_r = cv::calibrateCamera(obj, img_r, size, K2, D2, rv, tv, flags, crit);
  const double rms = cv::stereoCalibrate(obj, img_l, img_r, K1, D1, K2, D2, size, R, T, E, F, per_view,
                                         flags | cv::CALIB_USE_INTRINSIC_GUESS, crit);
  auto model = [&](const std::string& name, const cv::Mat& K, const cv::Mat& D) {
    Eigen::Matrix3d Ke;
    cv::cv2eigen(K, Ke);
    const cv::Mat d = D.reshape(1, 1);
    auto at = [&](int i) { return i < d.cols ? d.at<double>(0, i) : 0.0; };
    return CameraModel::from_K(name, Ke, {at(0), at(1), at(2), at(3), at(4)}, size.width, size.height);
  };
  StereoRig& cal = res.cal;
  cal.name = opt.rig_name;
  cal.left = model(opt.left_name, K1, D1);
  cal.right = model(opt.right_name, K2, D2);
  Eigen::Matrix3d Re;
  Eigen::Vector3d Te;
  cv::cv2eigen(R, Re);
  cv::cv2eigen(T, Te);
  cal.R = Re;
  cal.T = Te;
  cal.update_rectification();
  cal.rms_left = rms_l;
  cal.rms_right = rms_r;
  cal.rms_stereo = rms;
  cal.views = static_cast<int>(obj.size());
  for (int i = 0; i < per_view.rows; ++i)
    res.view_rms.push_back(
        std::sqrt(0.5 * (std::pow(per_view.at<double>(i, 0), 2) + std::pow(per_view.at<double>(i, 1), 2))));
  return res;
}

}  // namespace fires::vision
