#include "fires/led_identifier/led_identifier.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fires::led_identifier {

void Params::validate() const {
  pen.validate();
  identify.validate();
  parse_direction_fit(direction_fit);
  if (!(track_prior >= 0)) throw std::invalid_argument("track_prior must be >= 0 (0 = off)");
  if (!world_up.allFinite() || !(world_up.norm() > 0))
    throw std::invalid_argument("world_up must be a finite non-zero vector");
}

namespace {
const Params& validated(const Params& p) {
  p.validate();
  return p;
}
}  // namespace

LedIdentifier::LedIdentifier(const Params& p)
    : p_(validated(p)), fit_(parse_direction_fit(p.direction_fit)), up_(p.world_up.normalized()), table_(p.pen) {}

Pose LedIdentifier::process(const Frame& f) {
  std::optional<Eigen::Vector3d> prior;
  if (p_.track_prior > 0 && last_t_ns_ != 0 &&
      std::abs(static_cast<double>(f.t_ns - last_t_ns_)) * 1e-9 <= p_.track_prior)
    prior = last_dir_;
  else
    prior = f.direction_prior;
  Pose out;
  out.id = identify(f.candidates, p_.pen, p_.identify, prior);
  out.valid = out.id.visible >= 2;
  if (!out.valid) return out;
  std::array<std::optional<Eigen::Vector3d>, 4> pos;
  std::array<Eigen::Matrix3d, 4> cov;
  for (int a = 0; a < 4; ++a) {
    cov[static_cast<std::size_t>(a)] = Eigen::Matrix3d::Identity() * 1e-6;
    const int c = out.id.candidate[static_cast<std::size_t>(a)];
    if (c < 0) continue;
    pos[static_cast<std::size_t>(a)] = f.candidates[static_cast<std::size_t>(c)].position;
    cov[static_cast<std::size_t>(a)] = f.candidates[static_cast<std::size_t>(c)].covariance;
    out.leds.push_back(*pos[static_cast<std::size_t>(a)]);
  }
  out.tip = estimate_tip(pos, cov, table_, fit_);
  out.pitch = std::asin(std::clamp(out.tip.direction.dot(up_), -1.0, 1.0));
  constexpr double ref = 1e-6;  // (1 mm)²: confidence 0.5 at 1 mm RMS per axis
  out.confidence = ref / (ref + out.tip.covariance.trace() / 3);
  last_t_ns_ = f.t_ns;
  last_dir_ = out.tip.direction;
  return out;
}

}  // namespace fires::led_identifier
