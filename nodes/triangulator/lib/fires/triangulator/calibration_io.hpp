// fires/triangulator/calibration_io.hpp — the tracking chain's stereo geometry from the vision
// side's files: a calibration written by `calibrate` (OpenCV FileStorage YAML: K1 D1 K2 D2 R T
// ..., read with fires::vision::StereoCalibration) or, for the simulated rigs, the calibration a
// perfect calibration of a rig file would produce (fires::vision::Rig::ideal_calibration).
#pragma once

#include <string>

#include "fires/triangulator/stereo_geometry.hpp"
#include "fires/vision/calibration.hpp"

namespace fires::triangulator {

/// Converts a vision calibration (left camera = world) to the chain's geometry.
StereoGeometry to_geometry(const vision::StereoCalibration& cal);

/// `calibration` non-empty: that calibration file; else the ideal calibration of `rig` (a name
/// in config/rigs/ or a path). Throws std::invalid_argument naming the file and the problem.
StereoGeometry load_stereo_geometry(const std::string& calibration, const std::string& rig);

}  // namespace fires::triangulator
