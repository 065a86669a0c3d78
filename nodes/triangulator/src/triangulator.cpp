#include "fires/triangulator/triangulator.hpp"

#include <stdexcept>

namespace fires::triangulator {

void Params::validate() const {
  vision::parse_triangulation_method(method);
  if (!(max_reprojection_px > 0)) throw std::invalid_argument("max_reprojection_px must be > 0");
}

Triangulator::Triangulator(const Params& p) : Triangulator(vision::load_stereo_rig(p.calibration, p.rig), p) {}

Triangulator::Triangulator(vision::StereoRig rig, const Params& p)
    : rig_(std::move(rig)), p_(p), method_(vision::parse_triangulation_method(p.method)) {
  p_.validate();
  rig_.validate();
}

Result Triangulator::process(const std::vector<Pair>& pairs) const {
  Result r;
  for (const auto& x : pairs) {
    const auto t = vision::triangulate(rig_, method_, x.pixels);
    if (!t || t->depth_left < p_.min_depth || t->depth_right < p_.min_depth ||
        !(t->reprojection_error_px <= p_.max_reprojection_px) || !t->covariance.allFinite()) {
      ++r.rejected;
      continue;
    }
    r.points.push_back({*t, x.left_index, x.right_index, x.cost});
  }
  return r;
}

}  // namespace fires::triangulator
