// fires/vision/rig.hpp — a camera rig description (`config/rigs/*.yaml`, docs/architecture.md §7): the
// cameras (intrinsics, distortion, pose), their frame rate and exposure offsets, and — for the
// simulated rigs — the sensor noise model and the apparent size and brightness of an IR LED.
//
// File format (every key documented in config/rigs/minoru-sim.yaml):
//   rig: minoru-sim
//   kind: images            # images (8-bit frames) | wiimote (on-board tracking, BlobList)
//   fps: 30
//   cameras:
//     - {name: left,  width: 640, height: 480, hfov_deg: 60, distortion: [-0.05, 0, 0, 0, 0],
//        position: [0, 0, 0], exposure_offset_frames: 0}
//     - {name: right, ..., position: [0.06, 0, 0], exposure_offset_frames: 0.3}
//   sensor: {bit_depth: 8, background_dn: 10, read_noise_dn: 2, electrons_per_dn: 10, exposure_s: 0.004}
//   spot: {sigma_px: 1.2, ref_depth_m: 0.5, flux_dn: 2000}
//   wiimote: {sensor_width: 128, sensor_height: 96, max_blobs: 4, threshold_dn: 40}
//
// A camera takes either `hfov_deg` (square pixels, centred principal point) or explicit
// `fx, fy, cx, cy`; `rotation` (9 numbers, row-major, world → camera) defaults to identity.
// The first camera should sit at the origin with identity rotation: the world is its frame.
#pragma once

#include <string>
#include <vector>

#include "fires/vision/camera_model.hpp"
#include "fires/vision/stereo_rig.hpp"

namespace fires::vision {

/// Pixel noise of a simulated sensor (DN = digital numbers of the output image).
struct SensorModel {
  int bit_depth = 8;
  /// Black level + ambient, DN (added without shot noise).
  double background_dn = 10;
  /// Gaussian read noise, DN.
  double read_noise_dn = 2;
  /// Conversion gain for shot noise on the signal: variance = signal_dn / electrons_per_dn
  /// (0 = no shot noise).
  double electrons_per_dn = 10;
  /// Exposure time, s (ground truth is evaluated at the exposure mid-point).
  double exposure_s = 0.004;
  double max_dn() const { return static_cast<double>((1 << bit_depth) - 1); }
};

/// Apparent IR LED: a Gaussian spot whose σ falls as 1/depth and whose integrated signal falls
/// as 1/range² (docs/architecture.md §7), so the peak stays about constant with distance.
struct SpotModel {
  /// σ at the reference depth, px.
  double sigma_px = 1.2;
  double ref_depth_m = 0.5;
  /// Integrated signal of an LED facing the camera at the reference range, DN.
  double flux_dn = 2000;
  double sigma_at(double depth_m) const { return sigma_px * ref_depth_m / depth_m; }
  double flux_at(double range_m) const { return flux_dn * (ref_depth_m * ref_depth_m) / (range_m * range_m); }
};

/// On-board blob tracking of the Wiimote camera (thesis §4: 128×96 sensor, 1024×768 reports,
/// up to 4 blobs, 100 Hz).
struct WiimoteModel {
  int sensor_width = 128;
  int sensor_height = 96;
  int max_blobs = 4;
  /// On-board threshold above the sensor background, DN.
  double threshold_dn = 40;
  /// Largest reported blob size (the extended-mode 4-bit size field).
  int max_size = 15;
};

struct RigCamera {
  CameraModel model;
  /// Where the camera sits: world → camera.
  Pose pose;
  /// Exposure start offset relative to the frame clock, in frames (desynchronisation, §4.1.3).
  double exposure_offset_frames = 0;
  /// Seed of this camera's noise generator.
  std::uint64_t seed = 1;
};

struct Rig {
  std::string name;
  /// "images" or "wiimote".
  std::string kind = "images";
  double fps = 30;
  std::vector<RigCamera> cameras;
  SensorModel sensor;
  SpotModel spot;
  WiimoteModel wiimote;
  /// File it was read from ("" when parsed from text).
  std::string path;

  bool is_wiimote() const { return kind == "wiimote"; }
  /// Index of the camera named `name`; throws std::invalid_argument listing the names otherwise.
  std::size_t camera_index(const std::string& name) const;
  const RigCamera& camera(const std::string& name) const { return cameras[camera_index(name)]; }

  /// The stereo rig a perfect calibration of this rig would produce (first two cameras: left,
  /// right, expressed in the left camera's frame), with its rectification and RMS 0. Throws
  /// std::invalid_argument when the rig has fewer than two cameras.
  StereoRig ideal_calibration() const;

  /// Reads a rig file. Throws std::invalid_argument "FILE:LINE: problem".
  static Rig load(const std::string& path);
  static Rig parse(const std::string& yaml_text, const std::string& name = "<rig>");
  /// Resolves a rig given by path or by name: an existing path as is; otherwise NAME →
  /// $FIRES_CONFIG_DIR/rigs/NAME.yaml, then the source tree's config/rigs/NAME.yaml.
  /// Throws std::invalid_argument naming the places searched.
  static std::string resolve(const std::string& path_or_name);
};

}  // namespace fires::vision
