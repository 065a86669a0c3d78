// fires/led_identifier/led_identifier.hpp — the LED identifier stage (thesis §4.1.2): labels the
// triangulated candidates of one frame as LEDs 1–4 (identify.hpp), estimates the tip by eq. 4.13
// and reports the vision pose: valid with at least two LEDs, pitch against world_up, a confidence
// from the tip covariance.
//
// Direction prior: the previous valid frame's direction when at most track_prior seconds old (the
// pen turns little in one frame), else the one given with the frame (the matcher's: fused pose or
// IMU pitch); track_prior 0 always uses the given one.
//
// Params is the only home of the stage's defaults: the node declares its parameters from it
// (visit), the experiments construct the stage from Params{} with their flags applied.
//
//   led_identifier::LedIdentifier id(led_identifier::Params{});
//   const auto pose = id.process({t_ns, candidates, prior});   // pose.valid, pose.tip.tip ...
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "fires/led_identifier/identify.hpp"
#include "fires/led_identifier/pen_geometry.hpp"

namespace fires::led_identifier {

struct Params {
  PenGeometry pen;
  IdentifierParams identify;
  std::string direction_fit = "ls-line";
  double track_prior = 0.2;
  Eigen::Vector3d world_up{0, -1, 0};

  /// Calls v(name, field, doc) for every parameter, in the order the node declares them.
  template <class V>
  void visit(V&& v) {
    v("d1", pen.d1, "LED 1 to LED 2, m");
    v("d2", pen.d2, "LED 2 to LED 3, m");
    v("d3", pen.d3, "LED 3 to LED 4, m");
    v("tip_led_offset", pen.tip_led_offset, "pen tip to LED 1, m");
    v("abs_tolerance", identify.abs_tolerance, "distance gate floor, m");
    v("sigma_gate", identify.sigma_gate, "distance gate in standard deviations of the measured distance");
    v("max_tolerance", identify.max_tolerance,
      "distance gate cap, m (below half the smallest gap between the six distances)");
    v("orientation_penalty", identify.orientation_penalty, "cost of a labelling pointing against the direction prior");
    v("direction_fit", direction_fit, "ls-line (the thesis's least-squares line) | known-spacing (regression on l_i)");
    v("track_prior", track_prior, "use the previous frame's direction as prior when at most this old, s (0 = off)");
    v("world_up", world_up, "up in the world frame (for the reported pitch)");
  }
  /// Throws std::invalid_argument naming the first bad value.
  void validate() const;
};

/// One frame: its time, the triangulated candidates (finite positions and covariances) and the
/// matcher's direction prior.
struct Frame {
  std::int64_t t_ns = 0;
  std::vector<Candidate> candidates;
  std::optional<Eigen::Vector3d> direction_prior;
};

struct Pose {
  /// At least two LEDs identified.
  bool valid = false;
  Identification id;
  /// Eq. 4.13 (meaningful when valid).
  TipEstimate tip;
  /// Identified LED positions, LED order.
  std::vector<Eigen::Vector3d> leds;
  /// asin(direction · world_up), rad.
  double pitch = 0;
  /// (1 mm)² / ((1 mm)² + trace(tip covariance)/3): 0.5 at 1 mm RMS per axis; 0 when not valid.
  double confidence = 0;
};

class LedIdentifier {
 public:
  /// Throws std::invalid_argument for bad params.
  explicit LedIdentifier(const Params& p);
  Pose process(const Frame& frame);
  const Params& params() const { return p_; }
  const TipTable& table() const { return table_; }

 private:
  Params p_;
  DirectionFit fit_;
  Eigen::Vector3d up_;
  TipTable table_;
  std::int64_t last_t_ns_ = 0;
  Eigen::Vector3d last_dir_ = Eigen::Vector3d::Zero();
};

}  // namespace fires::led_identifier
