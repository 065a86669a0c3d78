// fires/vision/stereo_calibration.hpp — stereo calibration by Zhang's method (thesis §4.1.1,
// [113]) through OpenCV: per-camera calibrateCamera, then stereoCalibrate (intrinsics refined
// jointly) and stereoRectify; plus synthetic calibration views of a known rig.
//
// Patterns: a chessboard (cols × rows inner corners, e.g. 9×6 — one odd, one even dimension so
// its orientation is unambiguous), a symmetric circle grid (dark dots on white) or OpenCV's
// asymmetric circle grid; `square` is the corner / dot pitch in metres (so T comes out in metres).
//
// Synthetic views: board poses spread over the working volume (0.45–1.0 m, tilted up to ±40°
// (at most 60° from either camera),
// rolled up to ±25°) with the whole board inside both images; each view is rendered by ray
// casting 3×3 sub-samples per pixel through the camera model (distortion included), blurred by a
// lens PSF of σ = 0.6 px, with the rig's sensor noise.
//
//   auto views = render_synthetic_views(rig, pattern, 16, /*seed*/ 1);
//   auto result = calibrate_stereo(views, pattern);      // result.cal, result.rejected ...
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "fires/vision/rig.hpp"
#include "fires/vision/stereo_rig.hpp"

namespace fires::vision {

struct CalibrationPattern {
  enum class Kind { Chessboard, Circles, AsymmetricCircles };
  Kind kind = Kind::Chessboard;
  int cols = 9, rows = 6;
  /// Corner / dot pitch, m.
  double square = 0.025;

  /// Parses "chessboard" | "circles" | "acircles" and "COLSxROWS". Throws std::invalid_argument.
  static CalibrationPattern parse(const std::string& kind, const std::string& size, double square);
  std::string name() const;
  /// Pattern points in the board frame (z = 0), in OpenCV's detection order.
  std::vector<cv::Point3f> object_points() const;
  /// Extent of the board including its white margin, board frame: min and max corner (x, y).
  std::pair<Eigen::Vector2d, Eigen::Vector2d> extent() const;
  /// Reflectance at board point (x, y): 1 white, 0 black; negative outside the board.
  double reflectance(double x, double y) const;
};

/// A board pose: board frame → world (left camera) frame.
struct BoardPose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
};

struct CalibrationView {
  std::string name;
  /// Where the images came from (file names), for messages.
  std::string left_source, right_source;
  cv::Mat left, right;  // 8-bit gray
};

/// `count` random board poses whose whole board lies inside both images of the rig's first two
/// cameras (8 px margin). Throws std::invalid_argument when the rig has fewer than two cameras
/// or no pose fits.
std::vector<BoardPose> synthetic_board_poses(const Rig& rig, const CalibrationPattern& p, int count,
                                             std::uint64_t seed);

/// Renders what `cam` (at its pose) sees of the board (sensor noise from `sensor` unless noise = false).
cv::Mat render_board(const RigCamera& cam, const SensorModel& sensor, const CalibrationPattern& p,
                     const BoardPose& pose, std::uint64_t seed, bool noise = true);

/// Synthetic views of the rig's first two cameras ("view_00", ...).
std::vector<CalibrationView> render_synthetic_views(const Rig& rig, const CalibrationPattern& p, int count,
                                                    std::uint64_t seed, bool noise = true);

/// Pattern points in an image (sub-pixel), or nullopt when the pattern is not found.
std::optional<std::vector<cv::Point2f>> detect_pattern(const cv::Mat& gray, const CalibrationPattern& p);

struct RejectedView {
  std::string name;
  std::string reason;
};

struct StereoCalibrationResult {
  StereoRig cal;
  std::vector<std::string> used;
  std::vector<RejectedView> rejected;
  /// RMS reprojection error per used view (stereo), px.
  std::vector<double> view_rms;
};

struct StereoCalibrationOptions {
  std::string rig_name;
  std::string left_name = "left", right_name = "right";
  /// Estimate k3 too (default: fixed at 0, as for most webcam lenses).
  bool estimate_k3 = false;
  bool fix_tangential = false;
  /// Called with (view index, view count, message) as views are processed.
  std::function<void(std::size_t, std::size_t, const std::string&)> progress;
};

/// Detects the pattern in every view, skips (and reports) views where it is not found in either
/// image, and calibrates. Throws std::invalid_argument when fewer than 3 views remain or the
/// images differ in size.
StereoCalibrationResult calibrate_stereo(const std::vector<CalibrationView>& views, const CalibrationPattern& p,
                                         const StereoCalibrationOptions& opt = {});

}  // namespace fires::vision
