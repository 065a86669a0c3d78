#include "tracking_experiment.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "fires/runtime/clock.hpp"
#include "fires/vision/synthetic_camera.hpp"

namespace fires::experiments {

// ---- working volume -----------------------------------------------------------------------

VolumePose random_volume_pose(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1, 1), zd(0.2, 1.5), ang(-M_PI / 4, M_PI / 4), az(-M_PI, M_PI);
  VolumePose p;
  const double z = zd(rng);
  p.centre = {0.3 * z * u(rng), 0.2 * z * u(rng), z};
  const double a = ang(rng), phi = az(rng);
  // Angle a to the image plane (the x-y plane of the left camera), azimuth phi in that plane.
  p.axis = {std::cos(a) * std::cos(phi), std::cos(a) * std::sin(phi), std::sin(a)};
  p.roll = az(rng);
  return p;
}

motion::PenMotion volume_motion(std::uint64_t seed, double duration_s, double centre_offset, double speed,
                                double min_move_s) {
  std::mt19937_64 rng(seed);
  auto to_pose = [&](const VolumePose& v) {
    return motion::pose_from_axis(v.centre - centre_offset * v.axis, v.axis, v.roll);
  };
  VolumePose cur = random_volume_pose(rng);
  motion::MotionBuilder b(to_pose(cur));
  b.transit(0.5);
  while (b.end_time() < duration_s) {
    const VolumePose next = random_volume_pose(rng);
    const double dist =
        (next.centre - cur.centre).norm() + 0.1 * std::acos(std::clamp(next.axis.dot(cur.axis), -1.0, 1.0));
    b.move_to(to_pose(next), std::max(min_move_s, dist / speed));
    cur = next;
  }
  return b.build();
}

// ---- the rig --------------------------------------------------------------------------------

SimulatedRig::SimulatedRig(const vision::Rig& rig, std::uint64_t seed, double fps)
    : rig_(rig), geom_(rig.ideal_calibration()), fps_(fps > 0 ? fps : rig.fps) {
  if (rig_.cameras.size() < 2) throw std::invalid_argument("rig '" + rig_.name + "' needs two cameras");
  for (int c = 0; c < 2; ++c) {
    const auto& m = rig_.cameras[static_cast<std::size_t>(c)];
    const std::uint64_t s = seed * 7919 + m.seed;
    if (rig_.is_wiimote()) {
      wiimotes_.emplace_back(rig_, static_cast<std::size_t>(c), s);
    } else {
      renderers_.emplace_back(m.model.width, m.model.height, rig_.sensor, s);
      vision::BlobDetectorParams bp;
      bp.electrons_per_dn = rig_.sensor.electrons_per_dn;
      detectors_.emplace_back(bp);
    }
  }
}

std::int64_t SimulatedRig::mid_ns(int camera, std::uint64_t k) const {
  const vision::FrameClock fc{0, fps_, rig_.sensor.exposure_s,
                              rig_.cameras[static_cast<std::size_t>(camera)].exposure_offset_frames};
  return fc.exposure_mid_ns(k) + 1'000'000'000;  // one second in, so offsets never go negative
}

std::optional<Eigen::Vector2d> SimulatedRig::project(int camera, const Eigen::Vector3d& p) const {
  const auto& c = rig_.cameras[static_cast<std::size_t>(camera)];
  return c.model.project(c.pose.to_camera(p), 0.02);
}

bool SimulatedRig::visible(int camera, const Eigen::Vector3d& p, double margin) const {
  const auto px = project(camera, p);
  return px && rig_.cameras[static_cast<std::size_t>(camera)].model.in_image(*px, margin);
}

CameraBlobs SimulatedRig::observe(int camera, std::uint64_t k, const std::vector<Eigen::Vector3d>& emitters) {
  const auto& cam = rig_.cameras[static_cast<std::size_t>(camera)].model;
  const auto& pose = rig_.cameras[static_cast<std::size_t>(camera)].pose;
  std::vector<vision::Spot> spots;
  for (const auto& p : emitters) {
    const Eigen::Vector3d pc = pose.to_camera(p);
    if (pc.z() < 0.02) continue;
    const auto px = cam.project(pc, 0.02);
    if (!px || !cam.in_image(*px, 2)) continue;
    spots.push_back({*px, rig_.spot.sigma_at(pc.z()), rig_.spot.flux_at(pc.norm())});
  }
  CameraBlobs out;
  out.mid_ns = mid_ns(camera, k);
  if (rig_.is_wiimote()) {
    // The node's default reported σ (fires-camera-capture wiimote_sigma_px).
    for (const auto& r : wiimotes_[static_cast<std::size_t>(camera)].observe(spots))
      out.blobs.push_back({Eigen::Vector2d(r.x, r.y), Eigen::Matrix2d::Identity()});
    return out;
  }
  const int w = cam.width, h = cam.height;
  image_.resize(static_cast<std::size_t>(w * h));
  renderers_[static_cast<std::size_t>(camera)].render(spots, image_.data(), w);
  const auto d = detectors_[static_cast<std::size_t>(camera)].detect(image_.data(), w, h, w);
  for (const auto& b : d.blobs) out.blobs.push_back({b.centroid, b.covariance});
  return out;
}

// ---- the chain's front half ---------------------------------------------------------------

FrontEnd::FrontEnd(const vision::StereoRig& rig, const stereo_matcher::Params& mp, const triangulator::Params& tp)
    // The experiments' clock starts at 1 s: the tracks run on seconds since 0.
    : matcher_(rig, mp, std::int64_t{0}), triangulator_(rig, tp) {}

FrontEnd::Result FrontEnd::process(const CameraBlobs& left, const CameraBlobs& right,
                                   const std::optional<vision::OrderPrior>& prior) {
  const stereo_matcher::BlobFrame fl{frame_, left.mid_ns, left.mid_ns, left.blobs};
  const stereo_matcher::BlobFrame fr{frame_, right.mid_ns, right.mid_ns, right.blobs};
  ++frame_;
  matcher_.track(stereo_matcher::Side::Left, fl);
  matcher_.track(stereo_matcher::Side::Right, fr);
  const auto m = matcher_.match_pair(fl, fr, prior);
  std::vector<triangulator::Pair> pairs;
  for (const auto& x : m.matches) {
    const auto& bl = m.left[static_cast<std::size_t>(x.left)];
    const auto& br = m.right[static_cast<std::size_t>(x.right)];
    pairs.push_back({{bl.px, br.px, bl.cov, br.cov}, x.left, x.right, x.cost});
  }
  Result r;
  for (const auto& p : triangulator_.process(pairs).points)
    r.candidates.push_back({p.point.position, p.point.covariance, p.left_index, p.right_index, p.cost});
  r.left = m.left;
  r.right = m.right;
  r.t_ref_ns = m.t_ref_ns;
  r.unaligned = static_cast<int>(m.unaligned);
  r.dropped = static_cast<int>(m.dropped);
  return r;
}

// ---- centroid noise and the ideal bound ------------------------------------------------------

void CentroidNoise::add(double depth, const Eigen::Vector2d& e, const Eigen::Matrix2d& reported) {
  reported_ += reported.diagonal();
  const int b = std::clamp(static_cast<int>(depth / 0.1), 0, kBins - 1);
  sum2_[static_cast<std::size_t>(b)] += e.cwiseProduct(e);
  ++cnt_[static_cast<std::size_t>(b)];
  errors_[static_cast<std::size_t>(b)].push_back(e);
  all2_ += e.cwiseProduct(e);
  ++n_;
}

Eigen::Vector2d CentroidNoise::overall() const {
  return n_ ? Eigen::Vector2d((all2_ / static_cast<double>(n_)).cwiseSqrt()) : Eigen::Vector2d(0.05, 0.05);
}

Eigen::Vector2d CentroidNoise::sigma(double depth) const {
  const int b = std::clamp(static_cast<int>(depth / 0.1), 0, kBins - 1);
  for (int d = 0; d < kBins; ++d)
    for (int s : {b - d, b + d}) {
      if (s < 0 || s >= kBins || cnt_[static_cast<std::size_t>(s)] < 20) continue;
      return (sum2_[static_cast<std::size_t>(s)] / static_cast<double>(cnt_[static_cast<std::size_t>(s)])).cwiseSqrt();
    }
  return overall();
}

Eigen::Vector2d CentroidNoise::draw(double depth, std::mt19937_64& rng) const {
  const int b = std::clamp(static_cast<int>(depth / 0.1), 0, kBins - 1);
  for (int d = 0; d < kBins; ++d)
    for (int s : {b - d, b + d}) {
      if (s < 0 || s >= kBins || cnt_[static_cast<std::size_t>(s)] < 20) continue;
      const auto& v = errors_[static_cast<std::size_t>(s)];
      return v[std::uniform_int_distribution<std::size_t>(0, v.size() - 1)(rng)];
    }
  std::normal_distribution<double> n(0, 1);
  const Eigen::Vector2d o = overall();
  return {o.x() * n(rng), o.y() * n(rng)};
}

nlohmann::json CentroidNoise::to_json() const {
  nlohmann::json bins = nlohmann::json::array();
  for (int b = 0; b < kBins; ++b) {
    const auto n = cnt_[static_cast<std::size_t>(b)];
    if (n == 0) continue;
    const Eigen::Vector2d s = (sum2_[static_cast<std::size_t>(b)] / static_cast<double>(n)).cwiseSqrt();
    bins.push_back({{"depth_m", {0.1 * b, 0.1 * (b + 1)}}, {"blobs", n}, {"sigma_x_px", s.x()}, {"sigma_y_px", s.y()}});
  }
  const Eigen::Vector2d o = overall();
  const Eigen::Vector2d rep =
      n_ ? Eigen::Vector2d((reported_ / static_cast<double>(n_)).cwiseSqrt()) : Eigen::Vector2d::Zero();
  return {{"blobs", n_},
          {"sigma_x_px", o.x()},
          {"sigma_y_px", o.y()},
          {"reported_sigma_x_px", rep.x()},
          {"reported_sigma_y_px", rep.y()},
          {"by_depth", bins}};
}

std::vector<Eigen::Vector3d> ideal_triangulation(const SimulatedRig& rig, vision::TriangulationMethod method,
                                                 const std::vector<Eigen::Vector3d>& truth, const CentroidNoise& noise,
                                                 std::mt19937_64& rng) {
  std::vector<Eigen::Vector3d> out;
  const auto& g = rig.geometry();
  for (const auto& p : truth) {
    const auto pl = rig.project(0, p), pr = rig.project(1, p);
    if (!pl || !pr) {
      out.push_back(Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
      continue;
    }
    const Eigen::Vector2d sl = noise.sigma(p.z()), sr = noise.sigma(g.to_right(p).z());
    vision::PixelPair pp{*pl + noise.draw(p.z(), rng), *pr + noise.draw(g.to_right(p).z(), rng),
                         Eigen::Matrix2d(sl.cwiseProduct(sl).asDiagonal()),
                         Eigen::Matrix2d(sr.cwiseProduct(sr).asDiagonal())};
    const auto t = vision::triangulate(g, method, pp);
    out.push_back(t ? t->position : Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
  }
  return out;
}

// ---- statistics -----------------------------------------------------------------------------

double pct_within(const std::vector<double>& e, double bound) {
  if (e.empty()) return 0;
  const auto n =
      std::count_if(e.begin(), e.end(), [bound](double x) { return std::isfinite(x) && std::abs(x) <= bound; });
  return 100.0 * static_cast<double>(n) / static_cast<double>(e.size());
}

double rmse(const std::vector<double>& e) {
  double s = 0;
  std::size_t n = 0;
  for (double x : e)
    if (std::isfinite(x)) {
      s += x * x;
      ++n;
    }
  return n ? std::sqrt(s / static_cast<double>(n)) : 0.0;
}

std::size_t failures(const std::vector<double>& e) {
  return static_cast<std::size_t>(std::count_if(e.begin(), e.end(), [](double x) { return !std::isfinite(x); }));
}

std::vector<Group> depth_groups() { return {{0.0, 0.5, {}, {}}, {0.5, 1.0, {}, {}}, {1.0, 1.5, {}, {}}}; }

int group_of(const std::vector<Group>& g, double z) {
  for (std::size_t i = 0; i < g.size(); ++i)
    if (z >= g[i].lo && (z < g[i].hi || (i + 1 == g.size() && z <= g[i].hi))) return static_cast<int>(i);
  return -1;
}

void histogram_png(const std::string& path, const std::vector<Group>& groups, double lo_mm, double hi_mm, int bins,
                   const std::string& title, const std::string& xlabel) {
  const int W = 960, H = 560, L = 80, R = 30, T = 50, B = 70;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar colours[] = {cv::Scalar(40, 40, 220), cv::Scalar(40, 170, 40), cv::Scalar(220, 80, 40),
                                cv::Scalar(60, 60, 60)};
  std::vector<std::vector<double>> frac(groups.size(), std::vector<double>(static_cast<std::size_t>(bins), 0.0));
  double ymax = 1e-9;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    for (double e : groups[g].error) {
      const double mm = e * 1e3;
      const int b = static_cast<int>(std::floor((mm - lo_mm) / (hi_mm - lo_mm) * bins));
      if (b >= 0 && b < bins) frac[g][static_cast<std::size_t>(b)] += 1.0;
    }
    for (auto& f : frac[g]) {
      f = groups[g].error.empty() ? 0 : 100.0 * f / static_cast<double>(groups[g].error.size());
      ymax = std::max(ymax, f);
    }
  }
  auto X = [&](double mm) { return L + static_cast<int>((mm - lo_mm) / (hi_mm - lo_mm) * (W - L - R)); };
  auto Y = [&](double pct) { return H - B - static_cast<int>(pct / (ymax * 1.1) * (H - T - B)); };
  cv::rectangle(img, {L, T}, {W - R, H - B}, cv::Scalar(0, 0, 0), 1);
  for (int k = 0; k <= 10; ++k) {
    const double mm = lo_mm + (hi_mm - lo_mm) * k / 10.0;
    cv::line(img, {X(mm), H - B}, {X(mm), H - B + 5}, cv::Scalar(0, 0, 0));
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f", mm);
    cv::putText(img, buf, {X(mm) - 14, H - B + 22}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
  }
  for (int k = 0; k <= 5; ++k) {
    const double pct = ymax * 1.1 * k / 5.0;
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f%%", pct);
    cv::putText(img, buf, {8, Y(pct) + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    cv::line(img, {L - 5, Y(pct)}, {L, Y(pct)}, cv::Scalar(0, 0, 0));
  }
  const double bw = (hi_mm - lo_mm) / bins;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    std::vector<cv::Point> pts;
    for (int b = 0; b < bins; ++b) pts.emplace_back(X(lo_mm + (b + 0.5) * bw), Y(frac[g][static_cast<std::size_t>(b)]));
    cv::polylines(img, pts, false, colours[g % 4], 2, cv::LINE_AA);
    char buf[96];
    std::snprintf(buf, sizeof buf, "%.1f-%.1f m: %zu frames", groups[g].lo, groups[g].hi, groups[g].error.size());
    cv::putText(img, buf, {W - R - 260, T + 25 + 22 * static_cast<int>(g)}, cv::FONT_HERSHEY_SIMPLEX, 0.55,
                colours[g % 4], 1, cv::LINE_AA);
  }
  cv::putText(img, title, {L, 32}, cv::FONT_HERSHEY_SIMPLEX, 0.7, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, xlabel, {W / 2 - 120, H - 20}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, "% of the group's frames", {L + 6, T + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(80, 80, 80),
              1, cv::LINE_AA);
  const std::string tmp = path + ".tmp.png";
  if (!cv::imwrite(tmp, img)) throw std::runtime_error("cannot write " + tmp);
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot rename " + tmp + " to " + path + ": " + ec.message());
}

vision::Rig load_rig(const Options& o) {
  vision::Rig r = vision::Rig::load(vision::Rig::resolve(o.rig));
  for (auto& c : r.cameras) c.exposure_offset_frames *= o.desync;
  return r;
}

stereo_matcher::Params matcher_params(const Options& o, const vision::Rig& rig) {
  stereo_matcher::Params p;
  p.align = o.align;
  if (rig.is_wiimote()) {
    p.match.max_epipolar_px = 6;
    p.match.sigma_floor_px = 0.5;
  }
  return p;
}

triangulator::Params triangulator_params(const Options& o) {
  triangulator::Params p;
  p.method = o.method;
  return p;
}

led_identifier::Params identifier_params(const motion::PenGeometry& pen, const std::string& fit) {
  led_identifier::Params p;
  p.pen.tip_led_offset = pen.tip_led_offset;
  p.pen.d1 = pen.d1;
  p.pen.d2 = pen.d2;
  p.pen.d3 = pen.d3;
  p.direction_fit = fit;
  p.track_prior = 0;
  return p;
}

// ---- command line and progress --------------------------------------------------------------

int parse_options(int argc, char** argv, const std::string& name, const std::string& description, Options& o,
                  const std::function<void(CLI::App&)>& extra) {
  CLI::App app(description, name);
  app.add_option("--seed", o.seed, "random seed (motion, sensor noise, Monte Carlo)")->capture_default_str();
  app.add_option("--rig", o.rig, "rig: a name in config/rigs/ (minoru-sim, wiimote-sim) or a path")
      ->capture_default_str();
  app.add_option("--frames", o.frames, "camera frames to run")
      ->capture_default_str()
      ->check(CLI::Range(1L, 100000000L));
  app.add_option("--trajectory", o.trajectory,
                 "pen motion file (.yaml/.csv) instead of the random working-volume motion");
  app.add_option("--out", o.out_dir, "directory for the PNG plots")->capture_default_str();
  app.add_option("--method", o.method, "triangulation: depth-ls | linear | midpoint")->capture_default_str();
  app.add_option("--fps", o.fps, "camera rate (0 = the rig's)")->capture_default_str();
  app.add_option("--desync", o.desync, "scale of the rig's exposure offsets (0 = synchronised cameras)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.5));
  app.add_option("--align", o.align, "compensate desynchronisation on the blob tracks")->capture_default_str();
  app.add_flag("--json", o.json_only, "print only the JSON summary (always the last stdout line)");
  if (extra) extra(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::ParseError& e) {
    std::cerr << name << ": " << e.what() << " (try --help)\n";
    return 2;
  }
  // The plots are written after the run: make sure they can be, before it starts.
  std::error_code ec;
  std::filesystem::create_directories(o.out_dir, ec);
  if (ec || !std::filesystem::is_directory(o.out_dir)) {
    std::cerr << name << ": --out '" << o.out_dir << "' is not a directory that can be created (" << ec.message()
              << ")\n";
    return 2;
  }
  return -1;
}

void Progress::tick(long done) {
  const std::int64_t now = runtime::now_ns();
  if (now - last_ns_ < 1'000'000'000) return;
  last_ns_ = now;
  std::fprintf(stderr, "%s: %ld/%ld\n", name_.c_str(), done, total_);
}

void Progress::done() { std::fprintf(stderr, "%s: %ld/%ld done\n", name_.c_str(), total_, total_); }

void add_centroid_errors(CentroidNoise& noise, const SimulatedRig& rig,
                         const std::array<std::vector<Eigen::Vector3d>, 2>& emitters, const CameraBlobs& left,
                         const CameraBlobs& right) {
  constexpr double kMatchPx = 2.0;
  for (int c = 0; c < 2; ++c) {
    const auto& blobs = c == 0 ? left.blobs : right.blobs;
    for (const auto& p : emitters[static_cast<std::size_t>(c)]) {
      const auto ideal = rig.project(c, p);
      if (!ideal) continue;
      const vision::BlobObs* nearest = nullptr;
      double best = kMatchPx;
      for (const auto& b : blobs)
        if ((b.px - *ideal).norm() < best) {
          best = (b.px - *ideal).norm();
          nearest = &b;
        }
      if (nearest) noise.add(c == 0 ? p.z() : rig.geometry().to_right(p).z(), nearest->px - *ideal, nearest->cov);
    }
  }
}

}  // namespace fires::experiments
