// fires/curve_smoother/curve_smoother.hpp — the curve smoother stage (thesis §4.1.3): brackets
// the fused pose stream into strokes with the pen's events (stroke.hpp's StrokeRecorder), keeps
// the causal preview of the stroke being drawn, and runs the final chain (finalize) on every
// finished stroke. The tool of a stroke is the last one selected (Draw at start).
//
// Params is the only home of the stage's defaults: the node declares its parameters from it
// (visit), the experiments construct SmootherParams from Params{}.smoother with their flags.
//
//   curve_smoother::CurveSmoother s(curve_smoother::Params{});
//   s.on_event(Event::StrokeBegin, 0, t0);  s.on_pose({t, tip, confidence});  ...
//   for (const auto& f : s.flush(now)) publish(f.stroke, f.curve);   // curve empty: f.dropped says why
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "fires/curve_smoother/stroke.hpp"

namespace fires::curve_smoother {

struct Params {
  SmootherParams smoother;
  /// Publish the live preview.
  bool preview = true;

  /// Calls v(name, field, doc) for every parameter, in the order the node declares them.
  template <class V>
  void visit(V&& v) {
    auto& s = smoother;
    v("window", s.window_s, "final Gaussian window, s (kernel over ±window/2, σ = window/6)");
    v("kernel_taps", s.kernel_taps, "points of the discretised kernel (thesis: 300)");
    v("passes", s.passes, "convolution passes (thesis: 3)");
    v("sample_distance", s.sample_distance, "distance-threshold sampling, m");
    v("span_length", s.span_length, "B-spline knot span, m");
    v("smoothness", s.smoothness, "B-spline second-difference regulariser (relative)");
    v("corner_angle", s.corner_angle_deg,
      "turn (deg) over ±corner_arm of arc that makes a C0 corner in the spline (0 = none)");
    v("corner_arm", s.corner_arm, "arc before and after a point over which its turn is measured, m");
    v("correct_drift", s.correct_drift, "final curve: move a dead-reckoned span by the drift seen when vision returns");
    v("spacing", s.spacing, "arc-length resampling spacing, m");
    v("min_length", s.min_length, "strokes shorter than this are dropped (diagnostic), m");
    v("min_samples", s.min_samples, "strokes with fewer poses are dropped");
    v("min_confidence", s.min_confidence, "poses below this confidence are left out");
    v("preview_lag", s.preview_lag_s, "preview smoothing lag (kernel half-width), s");
    v("preview", preview, "publish the live preview");
    v("end_grace", s.end_grace_s, "after the button is released, wait at most this long for the last poses, s");
  }
  /// Throws std::invalid_argument naming the first bad value.
  void validate() const { smoother.validate(); }
};

/// Pen events, with the values of fires.msgs.PenEventKind; the stage acts on StrokeBegin,
/// StrokeEnd, SharpCorner, ToolSelected and Disconnected and ignores the others.
enum class Event : std::uint8_t {
  ButtonsChanged = 0,
  StrokeBegin = 1,
  StrokeEnd = 2,
  ToolSelected = 3,
  SharpCorner = 4,
  Connected = 5,
  Disconnected = 6
};

/// A finished stroke: its raw poses and its final curve, or why the curve was dropped.
struct Finished {
  RawStroke stroke;
  std::optional<FinalCurve> curve;
  std::string dropped;
};

class CurveSmoother {
 public:
  /// Throws std::invalid_argument for bad params.
  explicit CurveSmoother(const Params& p);

  /// An event at t_ns; `tool` matters for ToolSelected (fires.msgs.Tool values, 0 = none).
  void on_event(Event e, std::uint8_t tool, std::int64_t t_ns);
  /// A fused pose (valid, finite tip). Returns true when the live preview changed and is published.
  bool on_pose(const PoseSample& s);
  /// Strokes that are complete at now_ns (see StrokeRecorder::take_finished), finalised.
  std::vector<Finished> flush(std::int64_t now_ns);
  /// Ends the stroke being drawn at now_ns and finalises everything.
  std::vector<Finished> stop(std::int64_t now_ns);

  const StrokeRecorder& recorder() const { return rec_; }
  const Params& params() const { return p_; }

 private:
  std::vector<Finished> finish(std::vector<RawStroke> strokes) const;
  Params p_;
  StrokeRecorder rec_;
  std::uint8_t tool_ = 1;  // Draw
};

}  // namespace fires::curve_smoother
