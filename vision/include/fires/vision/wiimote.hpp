// fires/vision/wiimote.hpp — emulation of the Wiimote IR camera (thesis §4, FIRES V1): a
// 128×96 monochrome sensor with an on-board processor that tracks up to 4 IR sources and reports
// them on a 1024×768 "virtual" grid at 100 Hz.
//
// Model of the on-board processing (the PixArt chip is undocumented; this is the behaviour the
// reports show): the sensor image is thresholded `threshold_dn` above its black level, 8-connected
// components are found, each one's intensity-weighted centroid s (sensor px, origin at the centre
// of the top-left pixel) is reported as the integer
//   x = clamp(floor((s_x + ½) · 8), 0, 1023),   y = clamp(floor((s_y + ½) · 8), 0, 767),
// i.e. 1/8-pixel steps; the size field is the component's pixel count capped at 15 (extended
// mode's 4 bits). Slots: a blob keeps its slot while it stays within 4 sensor px of where it was;
// new blobs take free slots in raster order; with more than 4 components the ones already
// tracked win, then the first in raster order. Report grid coordinates use the same pixel-centre
// convention, so a report x is the virtual pixel whose cell holds the centroid.
//
//   WiimoteCamera cam(rig, 0, /*seed*/ 1);
//   auto reports = cam.observe(spots_on_the_1024x768_grid);   // ≤ 4 WiimoteReport
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "fires/vision/rig.hpp"
#include "fires/vision/spot_renderer.hpp"

namespace fires::vision {

struct WiimoteReport {
  /// Slot 0..max_blobs−1.
  int slot = 0;
  /// Report-grid coordinates (integers: 0..1023, 0..767).
  int x = 0, y = 0;
  /// Pixel count on the sensor, capped at max_size.
  int size = 0;
  /// Unquantised on-board centroid, sensor px (for tests and diagnostics; not on the real wire).
  Eigen::Vector2d sensor_centroid = Eigen::Vector2d::Zero();
};

class WiimoteCamera {
 public:
  /// Throws std::invalid_argument when the rig is not a wiimote rig or has no camera `camera`.
  WiimoteCamera(const Rig& rig, std::size_t camera, std::uint64_t seed);

  int scale() const { return scale_; }
  int sensor_width() const { return model_.sensor_width; }
  int sensor_height() const { return model_.sensor_height; }
  /// Report grid ↔ sensor coordinates (pixel centres at integers on both).
  Eigen::Vector2d report_to_sensor(const Eigen::Vector2d& v) const { return (v.array() + 0.5) / scale_ - 0.5; }
  Eigen::Vector2d sensor_to_report(const Eigen::Vector2d& s) const { return (s.array() + 0.5) * scale_ - 0.5; }

  /// Renders spots given on the report grid onto the sensor (σ and centre scaled by 1/8) and
  /// runs the on-board tracking.
  std::vector<WiimoteReport> observe(const std::vector<Spot>& report_grid_spots, bool noise = true);
  /// On-board tracking of a sensor image (sensor_width × sensor_height, rows `stride` apart).
  std::vector<WiimoteReport> track(const std::uint8_t* sensor, int stride);
  /// The last rendered sensor image.
  const std::vector<std::uint8_t>& sensor_image() const { return image_; }

 private:
  WiimoteModel model_;
  SensorModel sensor_;
  int scale_ = 8;
  int report_w_ = 1024, report_h_ = 768;
  SpotRenderer renderer_;
  std::vector<std::uint8_t> image_;
  std::vector<int> labels_;
  std::vector<std::optional<Eigen::Vector2d>> slots_;
};

}  // namespace fires::vision
