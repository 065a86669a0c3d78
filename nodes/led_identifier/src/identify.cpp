#include "fires/led_identifier/identify.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>

namespace fires::led_identifier {

// ---- pen geometry and the eq. 4.13 table -------------------------------------------------------

double PenGeometry::distance(int a, int b) const {
  const auto L = l();
  return std::abs(L[static_cast<std::size_t>(a)] - L[static_cast<std::size_t>(b)]);
}

double PenGeometry::min_distance_gap() const {
  std::vector<double> d;
  for (int a = 0; a < 4; ++a)
    for (int b = a + 1; b < 4; ++b) d.push_back(distance(a, b));
  std::sort(d.begin(), d.end());
  double gap = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < d.size(); ++i) gap = std::min(gap, d[i] - d[i - 1]);
  return gap;
}

void PenGeometry::validate() const {
  for (double v : {tip_led_offset, d1, d2, d3})
    if (!std::isfinite(v)) throw std::invalid_argument("pen geometry has non-finite values");
  if (!(d1 > 0) || !(d2 > 0) || !(d3 > 0)) throw std::invalid_argument("pen LED spacings d1, d2, d3 must be > 0");
  if (tip_led_offset < 0) throw std::invalid_argument("pen tip-LED offset must be >= 0");
  if (!(min_distance_gap() > 1e-4))
    throw std::invalid_argument("pen LED spacings give two equal pairwise distances; LEDs could not be identified");
}

TipTable::TipTable(const PenGeometry& g) : l_(g.l()), tip_led_offset_(g.tip_led_offset) {
  for (unsigned m = 0; m < 16; ++m) {
    TipTableEntry& e = entries_[m];
    e.mask = static_cast<std::uint8_t>(m);
    e.visible = std::popcount(m);
    double sum = 0;
    for (int i = 0; i < 4; ++i)
      if (m & (1u << i)) sum += l_[static_cast<std::size_t>(i)];
    e.centroid = e.visible > 0 ? sum / e.visible : 0.0;  // C = Σ l_i δ_i / Σ δ_i
    e.tip_distance = e.centroid + g.tip_led_offset;      // C + T
  }
}

const TipTableEntry& TipTable::at(std::uint8_t mask) const {
  if (mask > 15 || std::popcount(static_cast<unsigned>(mask)) < 2)
    throw std::out_of_range("eq. 4.13 needs a configuration with at least two visible LEDs");
  return entries_[mask];
}

// ---- identification ---------------------------------------------------------------------------

void IdentifierParams::validate() const {
  for (double v : {abs_tolerance, sigma_gate, max_tolerance, orientation_penalty, pairing_cost_weight})
    if (!std::isfinite(v) || v < 0) throw std::invalid_argument("LED identifier parameters must be finite and >= 0");
  if (!(abs_tolerance > 0) || !(sigma_gate > 0) || !(max_tolerance >= abs_tolerance))
    throw std::invalid_argument(
        "LED identifier needs abs_tolerance > 0, sigma_gate > 0, max_tolerance >= abs_tolerance");
}

namespace {

constexpr double kNoFit = -1.0;

struct Search {
  const std::vector<Candidate>& c;
  const PenGeometry& g;
  const IdentifierParams& p;
  const std::optional<Eigen::Vector3d>& prior;
  // pair_cost[(i * n + j) * 16 + a * 4 + b]: normalised squared distance residual of candidates
  // i, j labelled a, b; kNoFit outside the gate.
  std::vector<double> pair_cost;
  int n = 0;

  std::array<int, 4> cur{-1, -1, -1, -1};
  std::array<int, 4> best{-1, -1, -1, -1};
  int best_count = 0;
  double best_cost = std::numeric_limits<double>::infinity();
  bool best_orientation_decided = true;

  double pc(int i, int j, int a, int b) const {
    return pair_cost[static_cast<std::size_t>((i * n + j) * 16 + a * 4 + b)];
  }

  void prepare() {
    n = static_cast<int>(c.size());
    pair_cost.assign(static_cast<std::size_t>(n * n * 16), kNoFit);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        if (i == j) continue;
        const Eigen::Vector3d dv = c[j].position - c[i].position;
        const double d = dv.norm();
        if (!(d > 0)) continue;
        const Eigen::Vector3d u = dv / d;
        const double var = u.dot((c[i].covariance + c[j].covariance) * u);
        const double gate = std::clamp(p.sigma_gate * std::sqrt(std::max(var, 0.0)), p.abs_tolerance, p.max_tolerance);
        const double s = gate / p.sigma_gate;
        for (int a = 0; a < 4; ++a)
          for (int b = 0; b < 4; ++b) {
            if (a == b) continue;
            const double r = d - g.distance(a, b);
            if (std::abs(r) <= gate)
              pair_cost[static_cast<std::size_t>((i * n + j) * 16 + a * 4 + b)] = (r / s) * (r / s);
          }
      }
  }

  bool uses_blob(int label_limit, int cand) const {
    for (int k = 0; k < label_limit; ++k) {
      const int o = cur[static_cast<std::size_t>(k)];
      if (o < 0) continue;
      if (c[o].left_index == c[cand].left_index || c[o].right_index == c[cand].right_index) return true;
    }
    return false;
  }

  void evaluate() {
    int count = 0, lo = -1, hi = -1;
    double cost = 0;
    for (int a = 0; a < 4; ++a) {
      const int i = cur[static_cast<std::size_t>(a)];
      if (i < 0) continue;
      ++count;
      if (lo < 0) lo = a;
      hi = a;
      cost += p.pairing_cost_weight * c[i].cost;
      for (int b = a + 1; b < 4; ++b) {
        const int j = cur[static_cast<std::size_t>(b)];
        if (j >= 0) cost += pc(i, j, a, b);
      }
    }
    if (count < 2) return;
    bool decided = count >= 3;
    if (prior) {
      const Eigen::Vector3d dir =
          c[cur[static_cast<std::size_t>(hi)]].position - c[cur[static_cast<std::size_t>(lo)]].position;
      if (dir.dot(*prior) < 0) cost += p.orientation_penalty;
      decided = true;
    }
    if (count > best_count || (count == best_count && cost < best_cost)) {
      best_count = count;
      best_cost = cost;
      best = cur;
      best_orientation_decided = decided;
    }
  }

  void dfs(int label, int count) {
    if (count + (4 - label) < best_count) return;  // cannot reach the best count any more
    if (label == 4) {
      evaluate();
      return;
    }
    // Option: LED `label` not visible.
    cur[static_cast<std::size_t>(label)] = -1;
    dfs(label + 1, count);
    for (int i = 0; i < n; ++i) {
      if (uses_blob(label, i)) continue;
      bool ok = true;
      for (int a = 0; a < label && ok; ++a) {
        const int o = cur[static_cast<std::size_t>(a)];
        if (o >= 0 && pc(o, i, a, label) == kNoFit) ok = false;
      }
      if (!ok) continue;
      cur[static_cast<std::size_t>(label)] = i;
      dfs(label + 1, count + 1);
      cur[static_cast<std::size_t>(label)] = -1;
    }
  }
};

}  // namespace

Identification identify(const std::vector<Candidate>& candidates, const PenGeometry& g, const IdentifierParams& p,
                        const std::optional<Eigen::Vector3d>& direction_prior) {
  Identification out;
  out.label.assign(candidates.size(), 0);
  Search s{candidates, g, p, direction_prior, {}};
  s.prepare();
  s.dfs(0, 0);
  if (s.best_count >= 2) {
    out.candidate = s.best;
    out.visible = s.best_count;
    out.cost = s.best_cost;
    out.orientation_ambiguous = !s.best_orientation_decided;
    for (int a = 0; a < 4; ++a) {
      const int i = s.best[static_cast<std::size_t>(a)];
      if (i < 0) continue;
      out.mask = static_cast<std::uint8_t>(out.mask | (1u << a));
      out.label[static_cast<std::size_t>(i)] = a + 1;
    }
  }
  // Bookkeeping of what was discarded.
  std::vector<int> used_left, seen_left;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const int li = candidates[i].left_index;
    if (out.label[i] > 0)
      used_left.push_back(li);
    else
      ++out.rejected;
    if (std::find(seen_left.begin(), seen_left.end(), li) == seen_left.end()) seen_left.push_back(li);
  }
  for (int li : seen_left)
    if (std::find(used_left.begin(), used_left.end(), li) == used_left.end()) ++out.interference;
  return out;
}

// ---- eq. 4.13 -------------------------------------------------------------------------------

DirectionFit parse_direction_fit(std::string_view name) {
  if (name == "ls-line") return DirectionFit::LeastSquaresLine;
  if (name == "known-spacing") return DirectionFit::KnownSpacing;
  throw std::invalid_argument("unknown direction fit '" + std::string(name) + "' (expected ls-line or known-spacing)");
}

TipEstimate estimate_tip(const std::array<std::optional<Eigen::Vector3d>, 4>& leds,
                         const std::array<Eigen::Matrix3d, 4>& covariances, const TipTable& table, DirectionFit fit) {
  std::uint8_t mask = 0;
  for (int i = 0; i < 4; ++i)
    if (leds[static_cast<std::size_t>(i)]) mask = static_cast<std::uint8_t>(mask | (1u << i));
  if (std::popcount(static_cast<unsigned>(mask)) < 2)
    throw std::invalid_argument("the pen tip needs at least two identified LEDs");
  const TipTableEntry& e = table.at(mask);
  const auto& L = table.l();

  // C', the centroid of the identified points.
  Eigen::Vector3d Cp = Eigen::Vector3d::Zero();
  for (const auto& q : leds)
    if (q) Cp += *q;
  Cp /= e.visible;

  // Known-spacing regression p_i ≈ C' + (l_i − C) u (also the first-order weights of the tip).
  double S = 0;
  Eigen::Vector3d u = Eigen::Vector3d::Zero();
  for (int i = 0; i < 4; ++i) {
    const auto& q = leds[static_cast<std::size_t>(i)];
    if (!q) continue;
    const double dl = L[static_cast<std::size_t>(i)] - e.centroid;
    S += dl * dl;
    u += dl * (*q - Cp);
  }
  u /= S;

  TipEstimate out;
  out.mask = mask;
  Eigen::Vector3d dir;
  if (e.visible == 2 || fit == DirectionFit::KnownSpacing) {
    dir = u.normalized();  // two LEDs: the line through both, oriented from lower to higher label
  } else {
    // The least-squares line: principal axis of the scatter, oriented by the labels.
    Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
    for (const auto& q : leds)
      if (q) M += (*q - Cp) * (*q - Cp).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(M);
    dir = es.eigenvectors().col(2);
    if (dir.dot(u) < 0) dir = -dir;
  }
  out.direction = dir;
  // eq. 4.13 with v_pen = −dir: p = C' + v_pen (C + T). The known-spacing fit extrapolates
  // with the regression slope itself (unbiased under noise), the others with the unit direction.
  const Eigen::Vector3d step = (fit == DirectionFit::KnownSpacing) ? u : dir;
  out.tip = Cp - step * e.tip_distance;

  // First-order covariances. δC' = Σ δp_i / n; the slope error is δu = Σ w_i δp_i with
  // w_i = (l_i − C)/S, and a unit direction only turns with its part across the axis, P⊥ δu.
  // Tip: δtip = Σ A_i δp_i with A_i = I/n − (C+T) w_i I for the known-spacing fit (which steps
  // with u itself) and A_i = I/n − (C+T) w_i P⊥ for the unit direction (the least-squares line,
  // two LEDs): with depth-dominated point noise the two differ in shape, not just in size.
  const Eigen::Matrix3d Pp = Eigen::Matrix3d::Identity() - dir * dir.transpose();
  double r2 = 0;
  for (int i = 0; i < 4; ++i) {
    const auto& q = leds[static_cast<std::size_t>(i)];
    if (!q) continue;
    const Eigen::Vector3d d = *q - Cp;
    r2 += (d - d.dot(dir) * dir).squaredNorm();
    const double w = (L[static_cast<std::size_t>(i)] - e.centroid) / S;
    const Eigen::Matrix3d& Si = covariances[static_cast<std::size_t>(i)];
    const Eigen::Matrix3d A =
        Eigen::Matrix3d::Identity() / e.visible -
        e.tip_distance * w * (fit == DirectionFit::KnownSpacing ? Eigen::Matrix3d::Identity() : Pp);
    out.covariance += A * Si * A.transpose();
    out.centroid_covariance += Si / (e.visible * e.visible);
    out.direction_covariance += w * w * Si;
  }
  out.direction_covariance = Pp * out.direction_covariance * Pp;
  out.lever = e.tip_distance;
  out.residual = std::sqrt(r2 / e.visible);
  return out;
}

}  // namespace fires::led_identifier
