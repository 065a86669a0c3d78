// fires/vision/synthetic_scene.hpp — what each camera of a simulated rig sees of the pen and its
// surroundings: the four IR LEDs (shared pen-motion model, motion/include/fires/motion/
// motion.hpp), specular reflections of LEDs on planar surfaces, static lamps, and spherical
// occluders; LEDs can also face away from a camera (emission cone).
//
// Scene file (YAML; every key optional, see config/scenes/interference.yaml):
//   pen: {tip_led_offset: 0, d1: 0.07, d2: 0.04, d3: 0.05}           # m (docs/architecture.md §7)
//   led_emission: {axis_pen: [0, 0, -1], half_angle_deg: 75}          # default: all directions
//   lamps:       [{position: [0.2, -0.1, 1.2], flux_dn: 3000, size_scale: 1.5}]
//   reflections: [{point: [0, 0.12, 0], normal: [0, -1, 0], reflectivity: 0.3, leds: [1, 2]}]
//   occluders:   [{centre: [0.03, 0, 0.3], radius: 0.02}]
// Lamp flux is at the spot model's reference range (falls as 1/range²) and its σ is the LED σ
// at its depth times size_scale. A reflection is the mirror image L' of the LED in the plane,
// seen when the LED and the camera are on the side the normal points to; its flux is
// reflectivity × an LED's at range |C − L'|, its σ the LED σ at the depth of L'.
//
// Visibility of an LED in a camera: in front of it (depth > 2 cm), projected inside the image,
// inside the emission cone as seen from the camera, and no occluder on the line of sight.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "fires/motion/motion.hpp"
#include "fires/vision/camera_model.hpp"
#include "fires/vision/rig.hpp"
#include "fires/vision/spot_renderer.hpp"

namespace fires::vision {

struct LedEmission {
  /// Emission axis in the pen frame; zero = the LEDs shine in every direction.
  Eigen::Vector3d axis_pen = Eigen::Vector3d::Zero();
  double half_angle_deg = 90;
};

struct Lamp {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double flux_dn = 2000;
  double size_scale = 1.0;
};

struct Reflection {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = {0, -1, 0};
  double reflectivity = 0.3;
  /// LEDs reflected, 0-based (empty = all four).
  std::vector<int> leds;
};

struct Occluder {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0.01;
};

struct Scene {
  motion::PenGeometry pen;
  LedEmission emission;
  std::vector<Lamp> lamps;
  std::vector<Reflection> reflections;
  std::vector<Occluder> occluders;

  /// Throws std::invalid_argument "FILE:LINE: problem".
  static Scene load(const std::string& path);
  static Scene parse(const std::string& yaml_text, const std::string& name = "<scene>");
};

enum class SpotSource : std::uint8_t { Led = 0, Reflection = 1, Lamp = 2 };

/// One spot a camera sees, with where it comes from.
struct SceneSpot {
  Spot spot;
  SpotSource source = SpotSource::Led;
  /// LED index (0..3) for LEDs and reflections, lamp index for lamps.
  int index = 0;
  /// World position of the (virtual) emitter.
  Eigen::Vector3d world = Eigen::Vector3d::Zero();
};

/// What one camera sees at one instant.
struct CameraView {
  std::vector<SceneSpot> spots;
  /// World LED centres, LED 1..4.
  std::array<Eigen::Vector3d, 4> leds;
  /// Ideal projections (distortion included) of the LED centres; nullopt when not visible.
  std::array<std::optional<Eigen::Vector2d>, 4> led_pixels;
  /// Bit i set when LED i+1 is visible.
  std::uint8_t visible = 0;
};

/// Projects the scene with the pen in `state` into `cam` placed at `pose` using the spot model
/// (σ ∝ 1/depth, flux ∝ 1/range²).
CameraView view_scene(const CameraModel& cam, const Pose& pose, const SpotModel& spot_model, const Scene& scene,
                      const motion::PenState& state);

/// True when the segment from `from` to `to` passes through an occluder.
bool occluded(const Scene& scene, const Eigen::Vector3d& from, const Eigen::Vector3d& to);

}  // namespace fires::vision
