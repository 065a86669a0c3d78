// fires/led_identifier/identify.hpp — labelling triangulated points as the pen's LEDs and
// estimating the pen tip (thesis §4.1.2, eqs. 4.11–4.13, Fig. 4.4).
//
// Identification. The candidates are the triangulated points of every plausible left/right blob
// pairing (the stereo matcher keeps ambiguous pairings: on a parallel rig all LEDs of a
// horizontal pen lie on one epipolar line). A labelling assigns to each LED 1..4 at most one
// candidate such that no blob is used twice and every pair of labelled points is as far apart as
// the two LEDs are on the pen, |d_ij − |l_a − l_b|| ≤ max(abs_tolerance, sigma_gate·σ_ij) (σ_ij
// from the point covariances along the pair, capped at max_tolerance). Because the six physical
// distances differ, a distance says which two LEDs a pair is (Fig. 4.4's distSample vs
// realDist); candidates in no consistent labelling — interference, reflections, wrong pairings —
// are discarded. Among consistent labellings the one with most LEDs wins, then the lowest cost
// (Σ normalised squared distance residuals + the matcher's pairing cost + an orientation term).
// With three or more LEDs the distances fix which end is the tip; with two (e.g. LEDs 1 and 2)
// they do not, and the pen direction prior decides (the fuser's last direction or the IMU pitch,
// thesis §4: "the pen orientation is estimated and used by the matching process to correctly
// order the image points"); without a prior the cheaper labelling is kept and flagged ambiguous.
//
// Tip (eq. 4.13): p = C' + v_pen (C + T) where C' is the centroid of the identified points, C and
// T come from the precomputed table for the visibility configuration, and v_pen is the unit
// direction from the LEDs toward the tip: the least-squares line through the points when more
// than two are visible (oriented by the labels), the line through both when two.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "fires/led_identifier/pen_geometry.hpp"

namespace fires::led_identifier {

/// One triangulated point: a left/right blob pairing.
struct Candidate {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity() * 1e-6;
  int left_index = -1;
  int right_index = -1;
  /// Pairing cost from the matcher (≥ 0, e.g. the epipolar χ²); added to the labelling cost.
  double cost = 0;
};

struct IdentifierParams {
  /// Distance gate floor, m (calibration error, blob shape effects).
  double abs_tolerance = 0.003;
  /// Gate in standard deviations of the measured distance.
  double sigma_gate = 4.0;
  /// Gate cap, m; keep below half the smallest distance gap (5 mm for 70/40/50 mm).
  double max_tolerance = 0.0049;
  /// Cost added when the labelling's tip → LEDs direction points against the prior.
  double orientation_penalty = 25.0;
  /// Weight of the matcher's pairing cost.
  double pairing_cost_weight = 1.0;
  /// Throws std::invalid_argument for non-positive or non-finite values.
  void validate() const;
};

struct Identification {
  /// Candidate index per LED 1..4, −1 when not identified.
  std::array<int, 4> candidate{-1, -1, -1, -1};
  /// Bit i set when LED i+1 was identified.
  std::uint8_t mask = 0;
  int visible = 0;
  /// LED label 1..4 per candidate, 0 = not used.
  std::vector<int> label;
  /// Candidates whose blobs no identified LED uses (separate spots: interference, reflections).
  int interference = 0;
  /// Candidates not used (interference plus discarded alternative pairings).
  int rejected = 0;
  double cost = 0;
  /// Two LEDs and no prior: which end is the tip was not decided by the data. False when ≥ 3
  /// LEDs were identified or a prior decided.
  bool orientation_ambiguous = false;
};

/// Labels the candidates. `direction_prior`: approximate unit pen direction (tip → LEDs,
/// world), if known. Returns an Identification with visible < 2 when no consistent pair exists.
Identification identify(const std::vector<Candidate>& candidates, const PenGeometry& g, const IdentifierParams& p,
                        const std::optional<Eigen::Vector3d>& direction_prior);

enum class DirectionFit {
  /// The thesis's least-squares line (principal axis of the points).
  LeastSquaresLine,
  /// Regression of the points on their known coordinates l_i (uses the spacing too).
  KnownSpacing,
};
/// "ls-line" | "known-spacing"; throws std::invalid_argument otherwise.
DirectionFit parse_direction_fit(std::string_view name);

struct TipEstimate {
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();
  /// Unit pen axis from the tip toward the LEDs (−v_pen).
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();
  /// First-order covariance of the tip from the point covariances, m².
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  /// First-order covariances of the LED centroid C' (m²) and of the unit direction.
  Eigen::Matrix3d centroid_covariance = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d direction_covariance = Eigen::Matrix3d::Zero();
  /// C + T of eq. 4.13: distance from the tip to C' along the axis, m.
  double lever = 0;
  /// RMS distance of the LEDs to the fitted line, m.
  double residual = 0;
  std::uint8_t mask = 0;
};

/// Eq. 4.13 for the LEDs given by label (std::nullopt = not visible). Throws
/// std::invalid_argument when fewer than two are given.
TipEstimate estimate_tip(const std::array<std::optional<Eigen::Vector3d>, 4>& leds,
                         const std::array<Eigen::Matrix3d, 4>& covariances, const TipTable& table,
                         DirectionFit fit = DirectionFit::LeastSquaresLine);

}  // namespace fires::led_identifier
