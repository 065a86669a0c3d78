// fires/led_identifier/pen_geometry.hpp — the pen's four collinear LEDs as the identifier sees
// them (thesis §4.1.2, Fig. 4.3): 1-D coordinates l_i along the axis (eq. 4.11), the six
// pairwise distances the identification matches, and the per-configuration table of eq. 4.13.
//
//   PenGeometry g;                    // d1 = 70, d2 = 40, d3 = 50 mm, tip LED at the tip (§7.1)
//   TipTable table(g);
//   const TipTableEntry& e = table.at(0b1110);   // LEDs 2, 3, 4 visible
//   // tip = C' + v_pen (C + T) with v_pen pointing from the LEDs to the tip (eq. 4.13)
#pragma once

#include <array>
#include <cstdint>

namespace fires::led_identifier {

struct PenGeometry {
  /// Distance T from the pen tip to the tip LED (LED 1), m.
  double tip_led_offset = 0.0;
  /// LED spacings d1 (LED1–LED2), d2 (LED2–LED3), d3 (LED3–LED4), m.
  double d1 = 0.070, d2 = 0.040, d3 = 0.050;

  /// l_1..l_4 of eq. 4.11: 0, d1, d1 + d2, d1 + d2 + d3 (origin at the tip LED).
  std::array<double, 4> l() const { return {0.0, d1, d1 + d2, d1 + d2 + d3}; }
  /// |l_a − l_b| for LED indices a, b in 0..3.
  double distance(int a, int b) const;
  /// Smallest gap between two of the six pairwise distances, m: the identification is
  /// unambiguous only while distance errors stay below half of it.
  double min_distance_gap() const;
  /// Throws std::invalid_argument when a spacing is ≤ 0, the offset is negative or two of the six
  /// pairwise distances coincide (the identification needs them distinct, thesis §4.1.2).
  void validate() const;
};

/// One row of the table precomputed for eq. 4.13.
struct TipTableEntry {
  /// Bit i set when LED i+1 is visible (δ_i of eq. 4.12).
  std::uint8_t mask = 0;
  int visible = 0;
  /// C = Σ l_i δ_i / Σ δ_i, m from the tip LED.
  double centroid = 0;
  /// C + T: distance from the pen tip to the centroid along the axis, m.
  double tip_distance = 0;
};

/// Entries for the 11 masks with at least two visible LEDs.
class TipTable {
 public:
  explicit TipTable(const PenGeometry& g);
  /// Entry for `mask` (bits 0..3). Throws std::out_of_range for masks with fewer than two bits.
  const TipTableEntry& at(std::uint8_t mask) const;
  const std::array<TipTableEntry, 16>& entries() const { return entries_; }
  /// The l_i of eq. 4.11 and the tip offset T the table was built from.
  const std::array<double, 4>& l() const { return l_; }
  double tip_led_offset() const { return tip_led_offset_; }

 private:
  std::array<TipTableEntry, 16> entries_{};
  std::array<double, 4> l_{};
  double tip_led_offset_ = 0;
};

}  // namespace fires::led_identifier
