// bench-vision: blob detection frames/s on one core for minoru-sim frames (640×480, 4 LEDs + 2
// interference spots, default noise) — fires::vision::BlobDetector against two OpenCV peers run
// in the same process on the same frames: the cvBlob-style pipeline FIRES V2 used (full-frame
// threshold + connectedComponentsWithStats + component centroids) and cv::SimpleBlobDetector —
// with each one's centroid RMS against the truth; and the synthetic stereo rendering rate
// (two 640×480 cameras) against an OpenCV rendering of the same frames (cv::randn noise +
// point-sampled spots). Goal (issue 5): ≥ 2000 detections/s (the rig needs 2 × 120).
//   build/bin/bench-vision [--seconds 2] [--json]
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "fires/vision/blob_detector.hpp"
#include "fires/vision/rig.hpp"
#include "fires/vision/spot_renderer.hpp"
#include "fires/vision/synthetic_camera.hpp"

using namespace fires::vision;

namespace {

struct Frame {
  cv::Mat img;
  std::vector<Eigen::Vector2d> truth;  // all six spots
};

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// Calls per second of CPU time of this thread (the machine is shared: wall time would measure
/// the other processes too); runs for `seconds` of CPU time.
template <class F>
double rate(double seconds, std::size_t n, F&& f) {
  std::size_t i = 0, done = 0;
  const double t0 = thread_cpu_s();
  double el = 0;
  do {
    for (int k = 0; k < 16; ++k, ++done) f(i++ % n);
    el = thread_cpu_s() - t0;
  } while (el < seconds);
  return static_cast<double>(done) / el;
}

struct Accuracy {
  double sq = 0;
  int n = 0, missed = 0;
  void add(const std::vector<Eigen::Vector2d>& found, const std::vector<Eigen::Vector2d>& truth) {
    for (const auto& t : truth) {
      double best = 1e9;
      for (const auto& f : found) best = std::min(best, (f - t).norm());
      if (best > 1.5) {
        ++missed;
        continue;
      }
      sq += best * best;
      ++n;
    }
  }
  double rms() const { return std::sqrt(sq / std::max(1, n)); }
};

}  // namespace

int main(int argc, char** argv) {
  double seconds = 2;
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--seconds" && i + 1 < argc)
      seconds = std::atof(argv[++i]);
    else if (a == "--json")
      json = true;
    else if (a == "-h" || a == "--help") {
      std::puts(
          "bench-vision [--seconds S] [--json]: blob detection and synthetic rendering rates on one core, with OpenCV "
          "peers");
      return 0;
    } else {
      std::fprintf(stderr, "bench-vision: unknown option '%s' (try --help)\n", a.c_str());
      return 2;
    }
  }
  if (!(seconds > 0)) {
    std::fprintf(stderr, "bench-vision: --seconds must be > 0\n");
    return 2;
  }
  cv::setNumThreads(1);  // one core for everyone
  const Rig rig = Rig::load(Rig::resolve("minoru-sim"));
  SpotRenderer renderer(640, 480, rig.sensor, 11);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> ux(60, 580), uy(60, 420), uz(0.5, 1.0), u01(0, 1);
  std::vector<Frame> frames(64);
  for (auto& f : frames) {
    std::vector<Spot> spots;
    const double z = uz(rng);
    const Eigen::Vector2d start(ux(rng) * 0.6, uy(rng));
    const Eigen::Vector2d dir = Eigen::Vector2d(1, 0.3 * (u01(rng) - 0.5)).normalized();
    const double px_per_m = rig.cameras[0].model.fx / z;
    for (double l : {0.0, 0.07, 0.11, 0.16})
      spots.push_back({start + dir * l * px_per_m, rig.spot.sigma_at(z), rig.spot.flux_at(z)});
    spots.push_back(
        {spots[0].centre + Eigen::Vector2d(0, 40), rig.spot.sigma_at(z), 0.4 * rig.spot.flux_at(z)});  // reflection
    spots.push_back({{ux(rng), uy(rng)}, 1.8, 3000});                                                  // lamp
    f.img = cv::Mat(480, 640, CV_8U);
    renderer.render(spots, f.img.ptr(), 640);
    for (const auto& s : spots) f.truth.push_back(s.centre);
  }

  // fires::vision::BlobDetector
  BlobDetector det(BlobDetectorParams{.electrons_per_dn = rig.sensor.electrons_per_dn});
  Accuracy acc_ours, acc_cc, acc_sbd;
  std::size_t found = 0;
  for (const auto& f : frames) {
    const auto d = det.detect(f.img);
    std::vector<Eigen::Vector2d> c;
    for (const auto& b : d.blobs) c.push_back(b.centroid);
    found += c.size();
    acc_ours.add(c, f.truth);
  }
  const double fps_ours = rate(seconds, frames.size(), [&](std::size_t i) { (void)det.detect(frames[i].img); });

  // Peer 1: cvBlob-style (what FIRES V2 ran): fixed threshold, full-frame labelling, centroids.
  cv::Mat bin, labels, stats, cents;
  auto cc = [&](const cv::Mat& img) {
    cv::threshold(img, bin, 22, 255, cv::THRESH_BINARY);
    return cv::connectedComponentsWithStats(bin, labels, stats, cents, 8, CV_32S);
  };
  for (const auto& f : frames) {
    const int n = cc(f.img);
    std::vector<Eigen::Vector2d> c;
    for (int l = 1; l < n; ++l) c.emplace_back(cents.at<double>(l, 0), cents.at<double>(l, 1));
    acc_cc.add(c, f.truth);
  }
  const double fps_cc = rate(seconds, frames.size(), [&](std::size_t i) { (void)cc(frames[i].img); });

  // Peer 2: cv::SimpleBlobDetector tuned for bright, small spots.
  cv::SimpleBlobDetector::Params sp;
  sp.blobColor = 255;
  sp.minThreshold = 22;
  sp.maxThreshold = 200;
  sp.thresholdStep = 20;
  sp.minArea = 1;
  sp.filterByArea = true;
  sp.filterByCircularity = sp.filterByConvexity = sp.filterByInertia = false;
  sp.minDistBetweenBlobs = 2;
  auto sbd = cv::SimpleBlobDetector::create(sp);
  std::vector<cv::KeyPoint> kps;
  for (const auto& f : frames) {
    sbd->detect(f.img, kps);
    std::vector<Eigen::Vector2d> c;
    for (const auto& k : kps) c.emplace_back(k.pt.x, k.pt.y);
    acc_sbd.add(c, f.truth);
  }
  const double fps_sbd =
      rate(std::min(seconds, 1.0), frames.size(), [&](std::size_t i) { sbd->detect(frames[i].img, kps); });

  // Synthetic stereo rendering: both cameras of minoru-sim, pen on the figure-eight.
  const auto motion = fires::motion::PenMotion::builtin("figure-eight");
  SyntheticCamera left(rig, 0, Scene{}, motion, {0, 1.0}), right(rig, 1, Scene{}, motion, {0, 1.0});
  std::vector<std::uint8_t> pl(640 * 480), pr(640 * 480);
  std::uint64_t k = 0;
  const double pairs = rate(seconds, 1, [&](std::size_t) {
    left.render(k, pl.data(), 640);
    right.render(k, pr.data(), 640);
    ++k;
  });
  // Peer: OpenCV rendering of the same spots (point-sampled Gaussians + cv::randn + convertTo).
  cv::Mat acc(480, 640, CV_32F), noise(480, 640, CV_32F), out8;
  std::uint64_t k2 = 0;
  const double pairs_cv = rate(seconds, 1, [&](std::size_t) {
    for (auto* cam : {&left, &right}) {
      const auto fr = cam->frame(k2);
      cv::randn(noise, rig.sensor.background_dn, rig.sensor.read_noise_dn);
      acc = noise;
      for (const auto& s : cam->spots(fr)) {
        const int r = SpotRenderer::window_radius(s.sigma);
        for (int y = std::max(0, static_cast<int>(s.centre.y()) - r);
             y <= std::min(479, static_cast<int>(s.centre.y()) + r); ++y)
          for (int x = std::max(0, static_cast<int>(s.centre.x()) - r);
               x <= std::min(639, static_cast<int>(s.centre.x()) + r); ++x) {
            const double d2 = (x - s.centre.x()) * (x - s.centre.x()) + (y - s.centre.y()) * (y - s.centre.y());
            acc.at<float>(y, x) +=
                static_cast<float>(s.flux / (2 * M_PI * s.sigma * s.sigma) * std::exp(-0.5 * d2 / (s.sigma * s.sigma)));
          }
      }
      acc.convertTo(out8, CV_8U);
    }
    ++k2;
  });

  std::printf(
      "blob detection, 640x480 minoru-sim frames (4 LEDs + reflection + lamp, default noise), one core (per "
      "CPU-second):\n");
  std::printf("  %-44s %9.0f frames/s  centroid RMS %.4f px  missed %d/%zu\n", "fires::vision::BlobDetector", fps_ours,
              acc_ours.rms(), acc_ours.missed, frames.size() * 6);
  std::printf("  %-44s %9.0f frames/s  centroid RMS %.4f px  missed %d/%zu   (ours ×%.1f)\n",
              "OpenCV threshold + connectedComponents (cvBlob)", fps_cc, acc_cc.rms(), acc_cc.missed, frames.size() * 6,
              fps_ours / fps_cc);
  std::printf("  %-44s %9.0f frames/s  centroid RMS %.4f px  missed %d/%zu   (ours ×%.1f)\n", "cv::SimpleBlobDetector",
              fps_sbd, acc_sbd.rms(), acc_sbd.missed, frames.size() * 6, fps_ours / fps_sbd);
  std::printf("  goal ≥ 2000 frames/s: %s\n", fps_ours >= 2000 ? "met" : "NOT met");
  std::printf(
      "synthetic stereo rendering (2 × 640x480, exact pixel-integrated spots + noise): %.0f pairs/s; "
      "OpenCV point-sampled + cv::randn: %.0f pairs/s (ours ×%.1f)\n",
      pairs, pairs_cv, pairs / pairs_cv);
  if (json)
    std::printf(
        "{\"detect_fps\":%.1f,\"detect_rms_px\":%.5f,\"cc_fps\":%.1f,\"cc_rms_px\":%.5f,\"sbd_fps\":%.1f,\"sbd_rms_"
        "px\":%.5f,"
        "\"render_pairs_per_s\":%.1f,\"render_cv_pairs_per_s\":%.1f,\"goal_met\":%s}\n",
        fps_ours, acc_ours.rms(), fps_cc, acc_cc.rms(), fps_sbd, acc_sbd.rms(), pairs, pairs_cv,
        fps_ours >= 2000 ? "true" : "false");
  (void)found;
  return 0;
}
