#include "fires/triangulator/calibration_io.hpp"

#include <stdexcept>

#include "fires/vision/rig.hpp"

namespace fires::triangulator {

namespace {
CameraModel to_camera(const vision::CameraModel& c) {
  CameraModel m;
  m.K = c.intr.K();
  m.distortion = {c.intr.dist.k1, c.intr.dist.k2, c.intr.dist.p1, c.intr.dist.p2, c.intr.dist.k3};
  m.width = c.intr.width;
  m.height = c.intr.height;
  return m;
}
}  // namespace

StereoGeometry to_geometry(const vision::StereoCalibration& cal) {
  StereoGeometry g;
  g.left = to_camera(cal.left);
  g.right = to_camera(cal.right);
  // The calibration's left camera is the world: R, t of the right camera are stereo R, T.
  if (!cal.left.R.isIdentity(1e-9) || !cal.left.t.isZero(1e-12))
    throw std::invalid_argument("calibration '" + cal.rig + "': the left camera must define the world (identity pose)");
  g.R = cal.right.R;
  g.T = cal.right.t;
  g.validate();
  return g;
}

StereoGeometry load_stereo_geometry(const std::string& calibration, const std::string& rig) {
  if (!calibration.empty()) return to_geometry(vision::StereoCalibration::load(calibration));
  if (rig.empty()) throw std::invalid_argument("no calibration file and no rig given");
  const vision::Rig r = vision::Rig::load(vision::Rig::resolve(rig));
  return to_geometry(r.ideal_calibration());
}

}  // namespace fires::triangulator
