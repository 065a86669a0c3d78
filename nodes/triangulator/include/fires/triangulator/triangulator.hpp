// fires/triangulator/triangulator.hpp — the triangulator stage (thesis §4.1.1): every candidate
// left/right pair of the stereo matcher becomes a 3D point with its first-order covariance and RMS
// reprojection error; points too near either camera or reprojecting badly are dropped and counted.
//
// Params is the only home of the stage's defaults: the node declares its parameters from it
// (visit) and the experiments construct the stage from Params{} with their flags applied.
//
//   triangulator::Params p;                      // the ideal calibration of minoru-sim, midpoint
//   triangulator::Triangulator t(p);
//   auto r = t.process({{{left_px, right_px, left_cov, right_cov}, 0, 0, /*cost*/ 1.2}});
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fires/vision/triangulation.hpp"
#include "fires/vision/stereo_rig.hpp"

namespace fires::triangulator {

struct Params {
  std::string calibration;
  std::string rig = "minoru-sim";
  std::string method = "midpoint";
  double min_depth = 0.05;
  double max_reprojection_px = 3.0;

  /// Calls v(name, field, doc) for every parameter, in the order the node declares them.
  template <class V>
  void visit(V&& v) {
    v("calibration", calibration,
      "stereo calibration file (OpenCV YAML from calibrate); empty = the rig's ideal calibration");
    v("rig", rig, "rig name in config/rigs/ or path (used when calibration is empty)");
    v("method", method, "depth-ls (eqs. 4.3-4.5) | linear (eq. 4.6) | midpoint (eqs. 4.7-4.10)");
    v("min_depth", min_depth, "points nearer than this to either camera are dropped, m");
    v("max_reprojection_px", max_reprojection_px, "points whose RMS reprojection error exceeds this are dropped, px");
  }
  /// Throws std::invalid_argument naming the first bad value (unknown method, max_reprojection_px ≤ 0).
  void validate() const;
};

/// One candidate pairing: the two blobs (pixels, covariances), their indices and the matcher's cost.
struct Pair {
  vision::PixelPair pixels;
  int left_index = -1, right_index = -1;
  /// Pairing cost (χ² + order cost), passed through to the LED identifier.
  double cost = 0;
};

struct Point {
  vision::TriangulatedPoint point;
  int left_index = -1, right_index = -1;
  double cost = 0;
};

struct Result {
  std::vector<Point> points;
  /// Pairs that gave no point (no triangulation, too near, reprojection too large, non-finite covariance).
  std::uint32_t rejected = 0;
};

class Triangulator {
 public:
  /// Loads the stereo rig named by the params (vision::load_stereo_rig). Throws std::invalid_argument.
  explicit Triangulator(const Params& p);
  Triangulator(vision::StereoRig rig, const Params& p);

  Result process(const std::vector<Pair>& pairs) const;

  vision::TriangulationMethod method() const { return method_; }
  const vision::StereoRig& rig() const { return rig_; }
  const Params& params() const { return p_; }

 private:
  vision::StereoRig rig_;
  Params p_;
  vision::TriangulationMethod method_;
};

}  // namespace fires::triangulator
