// Stereo rigs and the pen's LED layout shared by the vision unit tests and the stereo matcher's
// (header-only test fixture; the rigs are ideal, not calibrations).
#pragma once

#include <array>
#include <cmath>

#include <Eigen/Geometry>

#include "fires/vision/stereo_rig.hpp"

namespace fires::vision::test_rigs {

/// The Minoru-like rig of docs/architecture.md §7: 640×480, 60° horizontal FOV, 60 mm baseline,
/// k1 = −0.05.
inline StereoRig minoru() {
  return StereoRig::parallel(320.0 / std::tan(M_PI / 6), 319.5, 239.5, 640, 480, 0.060, -0.05);
}

/// A converging rig with every distortion coefficient and a skewless but anisotropic K, so no
/// code path relies on the parallel special case.
inline StereoRig converging() {
  StereoRig g;
  Eigen::Matrix3d K;
  K << 800, 0, 512, 0, 790, 380, 0, 0, 1;
  g.left = CameraModel::from_K("left", K, {-0.08, 0.01, 0.0005, -0.0003, 0.001}, 1024, 768);
  K(0, 2) = 500;
  g.right = CameraModel::from_K("right", K, {-0.06, 0.02, -0.0004, 0.0002, 0.0}, 1024, 768);
  g.R = Eigen::AngleAxisd(-0.12, Eigen::Vector3d::UnitY()).toRotationMatrix() *
        Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitX()).toRotationMatrix();
  g.T = Eigen::Vector3d(-0.20, 0.004, 0.01);
  return g;
}

/// The pen's four LEDs along its axis, 0, 70, 110 and 160 mm from the tip (metres).
struct PenLeds {
  Eigen::Vector3d dir;
  std::array<Eigen::Vector3d, 4> p;
};
inline PenLeds pen_at(const Eigen::Vector3d& tip, const Eigen::Vector3d& dir) {
  PenLeds L;
  L.dir = dir.normalized();
  const double l[4] = {0, 0.070, 0.110, 0.160};
  for (int i = 0; i < 4; ++i) L.p[i] = tip + l[i] * L.dir;
  return L;
}

}  // namespace fires::vision::test_rigs
