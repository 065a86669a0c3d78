// tracking_experiment.hpp — shared parts of the thesis §7.1 accuracy experiments (bar-test,
// tip-test, fusion-test): the working volume of issue 8, an in-process stereo rig that renders
// emitters with the vision side's sensor model and detects them with its blob detector (or
// emulates the Wiimote's on-board tracking), the front half of the tracking chain built from the
// nodes' own stages (stereo matcher, triangulator) with their default Params, the ideal
// single-frame bound, statistics and histogram plots.
//
// Working volume (issue 8): depth z uniform in [0.2, 1.5] m, x within ±0.3 z, y within ±0.2 z
// (left camera frame), the bar / pen axis at an angle to the image plane uniform in [−45°, 45°]
// with uniform azimuth, moving smoothly (minimum-jerk moves) between such poses.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "fires/led_identifier/identify.hpp"
#include "fires/led_identifier/led_identifier.hpp"
#include "fires/motion/motion.hpp"
#include "fires/stereo_matcher/stereo_matcher.hpp"
#include "fires/triangulator/triangulator.hpp"
#include "fires/vision/blob_detector.hpp"
#include "fires/vision/epipolar_match.hpp"
#include "fires/vision/rig.hpp"
#include "fires/vision/spot_renderer.hpp"
#include "fires/vision/stereo_rig.hpp"
#include "fires/vision/triangulation.hpp"
#include "fires/vision/wiimote.hpp"

namespace fires::experiments {

/// A pose of the working volume: `centre` (the point of the bar/pen that is sampled in the
/// volume) and the unit axis.
struct VolumePose {
  Eigen::Vector3d centre;
  Eigen::Vector3d axis;
  double roll = 0;
};
VolumePose random_volume_pose(std::mt19937_64& rng);

/// A motion through `poses` random volume poses: minimum-jerk moves at a mean speed of
/// `speed` m/s (at least `min_move_s` each), the pen frame's origin placed so that the point
/// `centre_offset` along the axis is the sampled centre. Long enough for `duration_s`.
motion::PenMotion volume_motion(std::uint64_t seed, double duration_s, double centre_offset, double speed = 0.25,
                                double min_move_s = 0.6);

/// One camera frame's blobs.
struct CameraBlobs {
  std::vector<vision::BlobObs> blobs;
  std::int64_t mid_ns = 0;
};

/// The simulated rig in process: per camera the frame clock with its exposure offset, the spot
/// model, and either the image renderer + blob detector (images rigs) or the Wiimote emulation.
class SimulatedRig {
 public:
  SimulatedRig(const vision::Rig& rig, std::uint64_t seed, double fps = 0);
  const vision::Rig& rig() const { return rig_; }
  /// The rig's ideal calibration (what the tracking nodes load for it).
  const vision::StereoRig& geometry() const { return geom_; }
  double fps() const { return fps_; }
  /// Exposure mid-point of frame k of camera c, ns (frame clock origin 0).
  std::int64_t mid_ns(int camera, std::uint64_t k) const;
  /// Renders the emitters (world points) into camera c and detects the blobs. Emitters behind the
  /// camera or whose spot centre is outside the image (margin 2 px) are not rendered.
  CameraBlobs observe(int camera, std::uint64_t k, const std::vector<Eigen::Vector3d>& emitters);
  /// Ideal projection of a world point into camera c (distortion included).
  std::optional<Eigen::Vector2d> project(int camera, const Eigen::Vector3d& p) const;
  /// True when the point projects inside camera c's image with `margin` px to spare.
  bool visible(int camera, const Eigen::Vector3d& p, double margin = 3) const;
  bool is_wiimote() const { return rig_.is_wiimote(); }

 private:
  vision::Rig rig_;
  vision::StereoRig geom_;
  double fps_;
  std::vector<vision::SpotRenderer> renderers_;
  std::vector<vision::BlobDetector> detectors_;
  std::vector<vision::WiimoteCamera> wiimotes_;
  std::vector<std::uint8_t> image_;
};

/// The chain's front half, the nodes' own stages: the stereo matcher (blob tracks,
/// desynchronisation compensation, epipolar matching; every frame pair of an experiment is a pair,
/// so its frame-pairing policy is not used and the experiment gives the ordering prior) and the
/// triangulator. Feed consecutive frame pairs.
class FrontEnd {
 public:
  FrontEnd(const vision::StereoRig& rig, const stereo_matcher::Params& mp, const triangulator::Params& tp);
  struct Result {
    std::vector<led_identifier::Candidate> candidates;
    std::vector<vision::BlobObs> left, right;  // after alignment
    std::int64_t t_ref_ns = 0;
    /// Blobs of the later camera without a track (not moved to t_ref), and those of them left out
    /// of the matching.
    int unaligned = 0;
    int dropped = 0;
  };
  Result process(const CameraBlobs& left, const CameraBlobs& right, const std::optional<vision::OrderPrior>& prior);

 private:
  stereo_matcher::StereoMatcher matcher_;
  triangulator::Triangulator triangulator_;
  std::uint64_t frame_ = 0;
};

/// Measured blob-centroid errors by depth (bins of 0.1 m), for the ideal bound. The bound's
/// Monte Carlo draws from the measured errors themselves (bootstrap from the depth bin), so
/// their distribution — a narrow core with a few wide errors (blended spots, pixel locking) — is
/// kept; a Gaussian of the same RMS would put too much mass in between.
class CentroidNoise {
 public:
  /// One measured error drawn at random from the bin of `depth` (nearest bin with ≥ 20 errors).
  Eigen::Vector2d draw(double depth, std::mt19937_64& rng) const;
  /// `reported`: the detector's covariance of that blob (for the calibration ratio).
  void add(double depth, const Eigen::Vector2d& error, const Eigen::Matrix2d& reported = Eigen::Matrix2d::Zero());
  /// RMS per axis at this depth (nearest populated bin; falls back to the overall RMS).
  Eigen::Vector2d sigma(double depth) const;
  Eigen::Vector2d overall() const;
  nlohmann::json to_json() const;
  std::size_t count() const { return n_; }

 private:
  static constexpr int kBins = 40;
  // Eigen vectors are not zeroed by value-initialisation: filled explicitly.
  std::array<Eigen::Vector2d, kBins> sum2_ = [] {
    std::array<Eigen::Vector2d, kBins> a;
    a.fill(Eigen::Vector2d::Zero());
    return a;
  }();
  std::array<std::size_t, kBins> cnt_{};
  std::array<std::vector<Eigen::Vector2d>, kBins> errors_;
  Eigen::Vector2d all2_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d reported_ = Eigen::Vector2d::Zero();
  std::size_t n_ = 0;
};

/// Adds to `noise` the centroid error of every emitter of one frame pair: each emitter's ideal
/// projection in camera c (at that camera's own exposure, `emitters[c]`) against the nearest
/// detected blob within 2 px; emitters without such a blob add nothing. Depth is the emitter's z
/// in that camera's frame.
void add_centroid_errors(CentroidNoise& noise, const SimulatedRig& rig,
                         const std::array<std::vector<Eigen::Vector3d>, 2>& emitters, const CameraBlobs& left,
                         const CameraBlobs& right);

/// Monte Carlo of the ideal single-frame bound: projections of the true points (both cameras at
/// one instant) perturbed only by the measured centroid errors (CentroidNoise::draw), perfect
/// matching; triangulated like the chain. Non-finite when a point does not project.
std::vector<Eigen::Vector3d> ideal_triangulation(const SimulatedRig& rig, vision::TriangulationMethod method,
                                                 const std::vector<Eigen::Vector3d>& truth, const CentroidNoise& noise,
                                                 std::mt19937_64& rng);

/// A depth group of an experiment.
struct Group {
  double lo = 0, hi = 0;
  std::vector<double> error;        // signed or unsigned, m
  std::vector<double> ideal_error;  // same for the ideal bound
};
/// Percentage of |e| ≤ bound (non-finite entries count as outside).
double pct_within(const std::vector<double>& e, double bound);
/// RMS over the finite entries.
double rmse(const std::vector<double>& e);
/// Non-finite entries (frames without a result).
std::size_t failures(const std::vector<double>& e);
std::vector<Group> depth_groups();
/// Index of the group for depth z, −1 outside.
int group_of(const std::vector<Group>& g, double z);

/// Histogram of the groups' errors (mm) in [lo, hi] like thesis Fig. 7.1, one colour per group;
/// written atomically (temp file + rename). Throws std::runtime_error when it cannot be written.
void histogram_png(const std::string& path, const std::vector<Group>& groups, double lo_mm, double hi_mm, int bins,
                   const std::string& title, const std::string& xlabel);

/// Common command line: --seed, --rig, --frames, --trajectory, --out, --json, --method.
struct Options {
  std::uint64_t seed = 1;
  std::string rig = "minoru-sim";
  long frames = 15000;
  std::string trajectory;
  std::string out_dir = ".";
  bool json_only = false;
  std::string method = "midpoint";
  double fps = 0;
  /// Scale of the rig's exposure offsets (camera desynchronisation), like fires-camera-capture's.
  double desync = 1.0;
  /// Move the later camera's blobs to the earlier exposure (the matcher's `align`).
  bool align = true;
};
/// The rig file with the options applied (desync scale).
vision::Rig load_rig(const Options& o);
/// The stages' Params{} with the options applied: the matcher's `align`, the triangulator's
/// `method`, and for a Wiimote rig the matcher gates of config/wiimote-sim-tracking.yaml
/// (max_epipolar_px 6, sigma_floor_px 0.5: 1/8-pixel reports of 8× larger sensor pixels).
stereo_matcher::Params matcher_params(const Options& o, const vision::Rig& rig);
triangulator::Params triangulator_params(const Options& o);
/// The LED identifier's Params{} for the simulated pen `pen` and the direction fit `fit`. The
/// experiments give the prior themselves (the previous frame's direction, else up) with every
/// frame, so the stage's own tracking prior is off (track_prior 0).
led_identifier::Params identifier_params(const motion::PenGeometry& pen, const std::string& fit);
/// Parses argv (CLI11). Returns the exit code to use when parsing ended the program (help: 0,
/// bad usage: 2), or -1 to continue.
int parse_options(int argc, char** argv, const std::string& name, const std::string& description, Options& o,
                  const std::function<void(CLI::App&)>& extra = {});

/// Prints progress on stderr at most every second: "NAME: done/total".
class Progress {
 public:
  Progress(std::string name, long total) : name_(std::move(name)), total_(total) {}
  void tick(long done);
  void done();

 private:
  std::string name_;
  long total_;
  std::int64_t last_ns_ = 0;
};

}  // namespace fires::experiments
