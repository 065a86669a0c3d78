// fusion-test — the tip error of vision alone, of the Kalman fuser (thesis §4.1.4) and of its
// dead-reckoned spans on a moving trajectory with occlusions. In process: the synthetic rig's
// images and the blob detector, the chain's matcher, triangulator and LED identifier (eq. 4.13),
// the smart pen's IMU model (fires-pen-sim's physics: lever arm, bias, noise, 16-bit counts) read
// back through the pen driver's conversion, and the fuser.
//
// Strokes: the drawing motion holds the draw button for each figure; the fused poses of each
// stroke go through the curve smoother's final chain (curve_smoother::finalize, default
// parameters) and the curve's RMS distance to the true tip path is compared with the per-frame
// tip errors of the same stroke (temporal fusion goal of issue 8: curve ≤ 0.5 × per-frame).
//
// Occlusions: every `--occlusion-every` seconds the pen disappears from both cameras for a span
// cycling through 0.1, 0.2, 0.3 and 0.45 s (the last one longer than the 0.3 s the fuser may
// dead-reckon), so the run has vision-only frames, fused frames, dead-reckoned frames and frames
// with no estimate at all.
//
//   build/bin/fusion-test --seed 1 --rig minoru-sim --frames 3000 --out /tmp
// Last stdout line: {"experiment":"fusion-test","vision_rmse_mm":a,"fused_rmse_mm":b,
// "dead_reckoned_rmse_mm":c, ...}
#include <cstdio>
#include <iostream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "fires/curve_smoother/stroke.hpp"
#include "fires/firmware_sim/imu_model.hpp"
#include "fires/kalman_fuser/kalman_fuser.hpp"
#include "fires/pen_driver/imu_convert.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/clock.hpp"
#include "tracking_experiment.hpp"

using namespace fires;
using namespace fires::runtime;
using namespace fires::experiments;
using nlohmann::json;

namespace {

// A drawing session at 0.5–1 m: figure-eights, circles and lines, pen tilted like a pen.
motion::PenMotion drawing_motion(double duration_s) {
  using namespace fires::motion;
  MotionBuilder b(pose_from_axis({0, 0.02, 0.7}, {0.2, -0.9, -0.4}, 0.2));
  b.hold(1.0);
  int k = 0;
  while (b.end_time() < duration_s) {
    const double z = 0.55 + 0.1 * (k % 4);
    switch (k % 3) {
      case 0:
        b.figure_eight({.center = {0.0, 0.02, z},
                        .width = 0.16,
                        .height = 0.08,
                        .normal = {0, 0, 1},
                        .period_s = 4.0,
                        .turns = 1,
                        .ease = true},
                       true);
        break;
      case 1:
        b.circle({.center = {0.03, 0.0, z},
                  .radius = 0.05,
                  .normal = {0, 0.3, 1},
                  .period_s = 3.0,
                  .turns = 1,
                  .ease = true},
                 true);
        break;
      default: b.polyline({{-0.06, 0.04, z}, {0.06, 0.04, z}, {0.06, -0.03, z + 0.03}}, 0.15, true); break;
    }
    ++k;
  }
  return b.build();
}

struct SpanStats {
  std::vector<double> e;
  void add(double x) { e.push_back(x); }
};

void plot_timeline(const std::string& path, const std::vector<std::array<double, 4>>& rows, double t0, double t1) {
  // rows: t, vision error (mm or NaN), fused error, dead-reckoned error
  const int W = 1100, H = 420, L = 70, R = 20, T = 40, B = 50;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const double ymax = 8.0;
  auto X = [&](double t) { return L + static_cast<int>((t - t0) / (t1 - t0) * (W - L - R)); };
  auto Y = [&](double mm) { return H - B - static_cast<int>(std::min(mm, ymax) / ymax * (H - T - B)); };
  cv::rectangle(img, {L, T}, {W - R, H - B}, cv::Scalar(0, 0, 0));
  for (int k = 0; k <= 8; ++k) {
    cv::putText(img, std::to_string(k), {L - 25, Y(k) + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
    cv::line(img, {L - 4, Y(k)}, {L, Y(k)}, cv::Scalar(0, 0, 0));
  }
  const cv::Scalar col[3] = {cv::Scalar(160, 160, 160), cv::Scalar(40, 40, 220), cv::Scalar(220, 80, 40)};
  for (int s = 0; s < 3; ++s) {
    cv::Point prev(-1, -1);
    for (const auto& r : rows) {
      if (r[0] < t0 || r[0] > t1) continue;
      const double v = r[static_cast<std::size_t>(s + 1)];
      if (!std::isfinite(v)) {
        prev = {-1, -1};
        continue;
      }
      const cv::Point p(X(r[0]), Y(v));
      if (prev.x >= 0)
        cv::line(img, prev, p, col[s], s == 0 ? 1 : 2, cv::LINE_AA);
      else
        cv::circle(img, p, 1, col[s], -1);
      prev = p;
    }
  }
  cv::putText(img, "tip error (mm): vision only (grey), fused (red), dead reckoned (blue)", {L, 28},
              cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  char buf[64];
  std::snprintf(buf, sizeof buf, "time (s) %.0f - %.0f", t0, t1);
  cv::putText(img, buf, {W / 2 - 60, H - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  const std::string tmp = path + ".tmp.png";
  if (!cv::imwrite(tmp, img) || std::rename(tmp.c_str(), path.c_str()) != 0)
    throw std::runtime_error("cannot write " + path);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  o.frames = 3000;
  double occlusion_every = 2.0, imu_rate = 100.0, imu_offset_ms = 0.0;
  std::string fit_name = "ls-line";
  double window = curve_smoother::SmootherParams{}.window_s, span = curve_smoother::SmootherParams{}.span_length;
  double min_confidence = curve_smoother::SmootherParams{}.min_confidence;
  double corner_angle = curve_smoother::SmootherParams{}.corner_angle_deg;
  bool correct_drift = curve_smoother::SmootherParams{}.correct_drift;
  if (const int rc = parse_options(
          argc, argv, "fusion-test", "vision-only vs fused vs dead-reckoned tip error with occlusions", o,
          [&](CLI::App& app) {
            app.add_option("--occlusion-every", occlusion_every, "seconds between occlusions")->capture_default_str();
            app.add_option("--imu-rate", imu_rate, "IMU samples per second")->capture_default_str();
            app.add_option("--imu-time-offset-ms", imu_offset_ms,
                           "error of the IMU time stamps (device clock estimate), ms")
                ->capture_default_str();
            app.add_option("--direction-fit", fit_name, "ls-line | known-spacing")->capture_default_str();
            app.add_option("--window", window, "curve smoother: Gaussian window, s")->capture_default_str();
            app.add_option("--span", span, "curve smoother: B-spline span, m")->capture_default_str();
            app.add_option("--correct-drift", correct_drift,
                           "curve smoother: remove the dead-reckoning drift seen when vision returns")
                ->capture_default_str();
            app.add_option("--corner-angle", corner_angle, "curve smoother: corner turn, deg (0 = no corners)")
                ->capture_default_str();
            app.add_option("--min-confidence", min_confidence,
                           "curve smoother: poses below this confidence are left out of the curve")
                ->capture_default_str()
                ->check(CLI::Range(0.0, 1.0));
          });
      rc >= 0)
    return rc;
  try {
    if (!(occlusion_every > 1.0 || occlusion_every == 0))
      throw std::invalid_argument("--occlusion-every must exceed 1 s (0 = no occlusions)");
    if (!(imu_rate >= 10)) throw std::invalid_argument("--imu-rate must be at least 10 Hz");
    const vision::Rig rig = load_rig(o);
    SimulatedRig srig(rig, o.seed, o.fps);
    const double fps = srig.fps();
    const double duration = static_cast<double>(o.frames) / fps + 1.0;
    const motion::PenMotion motion =
        o.trajectory.empty() ? drawing_motion(duration) : motion::PenMotion::from_spec(o.trajectory);
    const motion::PenGeometry pg;
    led_identifier::LedIdentifier identifier(identifier_params(pg, fit_name));
    FrontEnd fe(srig.geometry(), matcher_params(o, rig), triangulator_params(o));

    firmware_sim::ImuModelConfig ic;
    ic.seed = o.seed;
    firmware_sim::ImuModel imu(ic);
    const pen_driver::ImuScales scales;
    kalman_fuser::Params kp;
    kp.filter.imu_position = ic.imu_position;
    const kalman_fuser::FuserParams& fp = kp.filter;
    kalman_fuser::PenFuser fuser(fp);

    const double spans[] = {0.1, 0.2, 0.3, 0.45};
    auto occluded = [&](double t) {
      if (occlusion_every == 0) return false;
      const double phase = std::fmod(t, occlusion_every);
      const int idx = static_cast<int>(t / occlusion_every) % 4;
      return t > 1.5 && phase < spans[idx];
    };

    SpanStats vis_e, fused_e, dr_e, vis_aligned_e;
    std::array<SpanStats, 3> dr_by_age;  // 0–0.1, 0.1–0.2, 0.2–0.3 s since the last fix
    long invalid = 0, vision_frames = 0, occluded_frames = 0, mis = 0;
    double nees_sum = 0, led_nees = 0;
    long led_n = 0;  // consistency of the vision tip covariance (3 when calibrated)
    long nees_n = 0;
    std::vector<std::array<double, 4>> rows;
    std::optional<Eigen::Vector3d> last_dir, last_tip;
    std::uint64_t imu_k = 0;
    // Strokes (draw button of the scripted motion) through the curve smoother.
    curve_smoother::SmootherParams sp;  // the node's defaults, with the flags applied
    sp.window_s = window;
    sp.span_length = span;
    sp.min_confidence = min_confidence;
    sp.corner_angle_deg = corner_angle;
    sp.correct_drift = correct_drift;
    curve_smoother::StrokeRecorder strokes(sp);
    struct StrokeEval {
      double t0 = 0, t1 = 0;
      std::vector<double> vision_err, vision_path_dist;
    };
    std::vector<StrokeEval> evals;
    bool drawing = false;
    std::vector<curve_smoother::RawStroke> finished;
    auto to_ns = [](double t) { return static_cast<std::int64_t>(std::llround(t * 1e9)); };
    const double imu_dt = 1.0 / imu_rate;
    Progress prog("fusion-test", o.frames);
    for (long k = 0; k < o.frames; ++k) {
      prog.tick(k);
      std::array<std::vector<Eigen::Vector3d>, 2> em;
      for (int c = 0; c < 2; ++c) {
        const double t = ns_to_s(srig.mid_ns(c, static_cast<std::uint64_t>(k)) - 1'000'000'000);
        if (occluded(t)) continue;
        const auto L = motion.at(t).leds(pg);
        em[static_cast<std::size_t>(c)].assign(L.begin(), L.end());
      }
      const CameraBlobs bl = srig.observe(0, static_cast<std::uint64_t>(k), em[0]);
      const CameraBlobs br = srig.observe(1, static_cast<std::uint64_t>(k), em[1]);
      const Eigen::Vector3d prior_dir = last_dir ? *last_dir : Eigen::Vector3d(0, -1, 0);
      const auto res =
          fe.process(bl, br, vision::OrderPrior{prior_dir, last_tip ? *last_tip : Eigen::Vector3d(0, 0, 0.7)});
      const double t_ref = ns_to_s(res.t_ref_ns - 1'000'000'000);
      // The IMU samples up to the frame instant (the fuser orders them itself).
      while (imu_k * imu_dt <= t_ref + 0.02) {
        const double ti = static_cast<double>(imu_k) * imu_dt;
        const auto counts = imu.measure(imu.truth(motion.at(ti)));
        kalman_fuser::ImuInput in;
        in.t = ti + imu_offset_ms * 1e-3;
        in.accel = scales.accel.to_pen(counts.accel);
        in.gyro = scales.gyro.to_pen(counts.gyro);
        fuser.add_imu(in);
        ++imu_k;
      }
      const led_identifier::Pose pose = identifier.process({res.t_ref_ns, res.candidates, prior_dir});
      const auto& id = pose.id;
      kalman_fuser::VisionInput v;
      v.t = t_ref;
      v.valid = pose.valid;
      // v.confidence stays 1 as this experiment always had it (the node chain passes the identifier's
      // confidence, which the fuser hands on to the curve fit's weights).
      if (v.valid) {
        const auto& est = pose.tip;
        v.tip = est.tip;
        v.direction = est.direction;
        v.tip_cov = est.covariance;
        v.direction_cov = est.direction_covariance;
        v.centroid_cov = est.centroid_covariance;
        v.lever = est.lever;
        last_dir = est.direction;
        last_tip = est.tip;
      }
      const kalman_fuser::FusedPose f = fuser.add_vision(v);
      const Eigen::Vector3d truth = motion.at(t_ref).tip;
      const bool draw_now = (motion.buttons_at(t_ref) & 1) != 0;
      if (draw_now && !drawing) {
        strokes.begin(to_ns(t_ref), 1);
        evals.push_back({t_ref, t_ref, {}, {}});
      }
      if (!draw_now && drawing) {
        strokes.end(to_ns(t_ref));
        evals.back().t1 = t_ref;
      }
      drawing = draw_now;
      if (f.valid) strokes.add({to_ns(t_ref), f.tip, f.confidence, f.source == kalman_fuser::Source::DeadReckoned});
      for (auto& s : strokes.take_finished(to_ns(t_ref))) finished.push_back(std::move(s));
      if (drawing && v.valid) evals.back().vision_err.push_back((v.tip - truth).norm());
      if (id.visible >= 2 && t_ref > 2.0) {
        const auto L = motion.at(t_ref).leds(pg);
        for (int a = 0; a < 4; ++a) {
          const int ci = id.candidate[static_cast<std::size_t>(a)];
          if (ci < 0) continue;
          const auto& c = res.candidates[static_cast<std::size_t>(ci)];
          const Eigen::Vector3d e = c.position - L[static_cast<std::size_t>(a)];
          led_nees += e.dot(c.covariance.ldlt().solve(e));
          ++led_n;
        }
      }
      const bool occ = occluded(t_ref);
      occluded_frames += occ ? 1 : 0;
      std::array<double, 4> row{t_ref, NAN, NAN, NAN};
      if (t_ref > 2.0) {  // after the filters settled
        if (v.valid) {
          ++vision_frames;
          const double ev = (v.tip - truth).norm();
          if (ev > 0.02) ++mis;
          vis_e.add(ev);
          if (res.unaligned == 0) vis_aligned_e.add(ev);
          nees_sum += (v.tip - truth).dot(v.tip_cov.ldlt().solve(v.tip - truth));
          ++nees_n;
          row[1] = ev * 1e3;
          if (f.valid && f.source == kalman_fuser::Source::Fused) {
            fused_e.add((f.tip - truth).norm());
            row[2] = (f.tip - truth).norm() * 1e3;
          }
        } else if (f.valid && f.source == kalman_fuser::Source::DeadReckoned) {
          const double e = (f.tip - truth).norm();
          dr_e.add(e);
          dr_by_age[static_cast<std::size_t>(std::clamp(static_cast<int>(f.since_vision_s / 0.1), 0, 2))].add(e);
          row[3] = e * 1e3;
        } else {
          ++invalid;
        }
        rows.push_back(row);
      }
    }
    prog.done();
    if (drawing) {
      strokes.end(to_ns(1e6));
      evals.back().t1 = motion.duration();
    }
    for (auto& s : strokes.take_finished(std::numeric_limits<std::int64_t>::max())) finished.push_back(std::move(s));
    // Curves against the true tip path of their stroke.
    auto path_of = [&](double t0, double t1) {
      std::vector<Eigen::Vector3d> p;
      for (double t = t0; t <= t1; t += 0.001) p.push_back(motion.at(t).tip);
      return p;
    };
    auto distance_to = [](const std::vector<Eigen::Vector3d>& path, const Eigen::Vector3d& q) {
      double d = std::numeric_limits<double>::infinity();
      for (std::size_t i = 1; i < path.size(); ++i) {
        const Eigen::Vector3d ab = path[i] - path[i - 1];
        const double L2 = ab.squaredNorm();
        const double u = L2 > 0 ? std::clamp((q - path[i - 1]).dot(ab) / L2, 0.0, 1.0) : 0.0;
        d = std::min(d, (path[i - 1] + u * ab - q).norm());
      }
      return d;
    };
    // Where the curve error sits: each curve point is classed by its nearest point on the true
    // path — within 1 cm of arc from a stroke end ("ends"), within 1 cm of arc from a corner of
    // the true path (direction turning by more than 30° over ±5 mm of arc: the polyline's
    // vertices) ("corners"), or elsewhere ("middle").
    struct PathInfo {
      std::vector<Eigen::Vector3d> p;
      std::vector<double> s;  // arc length
      std::vector<bool> near_corner;
    };
    auto path_info = [](std::vector<Eigen::Vector3d> p) {
      PathInfo pi;
      pi.p = std::move(p);
      pi.s.assign(pi.p.size(), 0.0);
      for (std::size_t i = 1; i < pi.p.size(); ++i) pi.s[i] = pi.s[i - 1] + (pi.p[i] - pi.p[i - 1]).norm();
      std::vector<double> corner_s;
      std::size_t a = 0, b = 0;
      for (std::size_t i = 0; i < pi.p.size(); ++i) {
        while (a < i && pi.s[a + 1] <= pi.s[i] - 0.005) ++a;
        while (b + 1 < pi.p.size() && pi.s[b] < pi.s[i] + 0.005) ++b;
        const Eigen::Vector3d u = pi.p[i] - pi.p[a], v = pi.p[b] - pi.p[i];
        if (u.norm() > 0.004 && v.norm() > 0.004 && u.normalized().dot(v.normalized()) < std::cos(30 * M_PI / 180))
          corner_s.push_back(pi.s[i]);
      }
      pi.near_corner.assign(pi.p.size(), false);
      for (std::size_t i = 0; i < pi.p.size(); ++i)
        for (double cs : corner_s)
          if (std::abs(pi.s[i] - cs) <= 0.01) pi.near_corner[i] = true;
      return pi;
    };
    auto nearest_index = [](const PathInfo& pi, const Eigen::Vector3d& q) {
      std::size_t best = 0;
      double d = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < pi.p.size(); ++i)
        if (const double di = (pi.p[i] - q).squaredNorm(); di < d) {
          d = di;
          best = i;
        }
      return best;
    };
    std::array<std::vector<double>, 3> split;  // ends, corners, middle
    std::array<std::vector<double>, 3>
        by_occlusion;  // seen (> 0.2 s after an occlusion), within 0.2 s after one, occluded
    std::vector<double> stage_fused, stage_gauss;  // distance to the path of the fused poses and of the Gaussian output
    json stroke_json = json::array();
    std::vector<double> all_curve, all_vision, smooth_curve, smooth_vision;
    static const char* kinds[] = {"figure-eight", "circle", "polyline (sharp corner)"};
    for (std::size_t i = 0; i < finished.size() && i < evals.size(); ++i) {
      const auto& e = evals[i];
      if (e.t0 < 2.0) continue;  // filters still settling
      const auto c = curve_smoother::finalize(finished[i], sp);
      if (!c) continue;
      const auto path = path_of(e.t0, e.t1);
      std::vector<double> d;
      for (const auto& q : c->points) d.push_back(distance_to(path, q));
      {
        const PathInfo pi = path_info(path);
        for (const auto& q : c->points) {
          const std::size_t n = nearest_index(pi, q);
          const double dq = distance_to(path, q);
          const bool end = pi.s[n] <= 0.01 || pi.s.back() - pi.s[n] <= 0.01;
          split[end ? 0 : pi.near_corner[n] ? 1 : 2].push_back(dq);
          // The path is sampled every 1 ms from e.t0: the nearest point's time.
          const double tn = e.t0 + 0.001 * static_cast<double>(n);
          const double since_occ = [&] {
            for (double back = 0; back <= 0.6; back += 0.001)
              if (occluded(tn - back)) return back;
            return 1.0;
          }();
          by_occlusion[occluded(tn) ? 2 : since_occ < 0.2 ? 1 : 0].push_back(dq);
        }
        std::vector<double> tt;
        std::vector<Eigen::Vector3d> xx;
        std::vector<bool> dd;
        for (const auto& q : finished[i].samples) {
          if (q.confidence < sp.min_confidence) continue;
          tt.push_back(static_cast<double>(q.t_ns - finished[i].begin_ns) * 1e-9);
          xx.push_back(q.tip);
          dd.push_back(q.dead_reckoned);
          stage_fused.push_back(distance_to(path, q.tip));
        }
        if (sp.correct_drift) curve_smoother::correct_drift(tt, xx, dd);
        for (const auto& g : curve_smoother::gaussian_smooth(
                 tt, xx, curve_smoother::GaussianKernel(sp.window_s, sp.kernel_taps), sp.passes))
          stage_gauss.push_back(distance_to(path, g));
      }
      const double curve_rms = rmse(d), vision_rms = rmse(e.vision_err);
      all_curve.insert(all_curve.end(), d.begin(), d.end());
      all_vision.insert(all_vision.end(), e.vision_err.begin(), e.vision_err.end());
      // The built-in drawing session cycles figure-eight, circle, polyline.
      const std::string kind = o.trajectory.empty() ? kinds[i % 3] : "trajectory";
      if (o.trajectory.empty() && i % 3 != 2) {
        smooth_curve.insert(smooth_curve.end(), d.begin(), d.end());
        smooth_vision.insert(smooth_vision.end(), e.vision_err.begin(), e.vision_err.end());
      }
      stroke_json.push_back({{"kind", kind},
                             {"t_s", {e.t0, e.t1}},
                             {"depth_m", motion.at(0.5 * (e.t0 + e.t1)).tip.z()},
                             {"curve_rms_to_path_mm", curve_rms * 1e3},
                             {"per_frame_tip_rmse_mm", vision_rms * 1e3},
                             {"ratio", vision_rms > 0 ? curve_rms / vision_rms : 0.0},
                             {"curve_points", c->points.size()},
                             {"poses", c->raw_samples}});
    }
    json j;
    j["experiment"] = "fusion-test";
    j["rig"] = rig.name;
    j["frames"] = o.frames;
    j["fps"] = fps;
    j["imu_rate_hz"] = imu_rate;
    j["seed"] = o.seed;
    j["desync"] = o.desync;
    j["align"] = o.align;
    j["vision_rmse_mm"] = rmse(vis_e.e) * 1e3;
    j["fused_rmse_mm"] = rmse(fused_e.e) * 1e3;
    j["dead_reckoned_rmse_mm"] = rmse(dr_e.e) * 1e3;
    // Vision frames whose later-camera blobs all had a track (the first frame after an occlusion
    // has none: it is triangulated across the cameras' exposure offset).
    j["vision_rmse_mm_tracked_blobs"] = rmse(vis_aligned_e.e) * 1e3;
    j["vision_frames_untracked_blobs"] = vis_e.e.size() - vis_aligned_e.e.size();
    j["vision_frames"] = vision_frames;
    j["fused_frames"] = fused_e.e.size();
    j["dead_reckoned_frames"] = dr_e.e.size();
    j["no_estimate_frames"] = invalid;
    j["occluded_frames"] = occluded_frames;
    j["vision_outliers_over_20mm"] = mis;
    // Consistency of the published covariances: mean normalised squared error (3 = calibrated).
    j["led_point_nees"] = led_n ? led_nees / static_cast<double>(led_n) : 0.0;
    j["vision_tip_nees"] = nees_n ? nees_sum / static_cast<double>(nees_n) : 0.0;
    j["max_dead_reckoning_s"] = fp.max_dead_reckoning_s;
    json age = json::array();
    for (int a = 0; a < 3; ++a)
      age.push_back({{"since_fix_s", {0.1 * a, 0.1 * (a + 1)}},
                     {"frames", dr_by_age[static_cast<std::size_t>(a)].e.size()},
                     {"rmse_mm", rmse(dr_by_age[static_cast<std::size_t>(a)].e) * 1e3}});
    j["dead_reckoned_by_age"] = age;
    j["strokes"] = stroke_json;
    j["curve_rms_to_path_mm"] = rmse(all_curve) * 1e3;
    j["per_frame_tip_rmse_in_strokes_mm"] = rmse(all_vision) * 1e3;
    j["curve_to_per_frame_ratio"] = rmse(all_vision) > 0 ? rmse(all_curve) / rmse(all_vision) : 0.0;
    j["curve_to_per_frame_ratio_smooth_strokes"] =
        rmse(smooth_vision) > 0 ? rmse(smooth_curve) / rmse(smooth_vision) : 0.0;
    static const char* split_names[] = {"ends", "corners", "middle"};
    json sj;
    for (int k = 0; k < 3; ++k)
      sj[split_names[k]] = {{"points", split[static_cast<std::size_t>(k)].size()},
                            {"rms_mm", rmse(split[static_cast<std::size_t>(k)]) * 1e3}};
    j["curve_error_split"] = sj;
    static const char* occ_names[] = {"seen", "after_occlusion_0.2s", "occluded"};
    json oj;
    for (int k = 0; k < 3; ++k)
      oj[occ_names[k]] = {{"points", by_occlusion[static_cast<std::size_t>(k)].size()},
                          {"rms_mm", rmse(by_occlusion[static_cast<std::size_t>(k)]) * 1e3}};
    j["curve_error_by_occlusion"] = oj;
    // Distance to the true path after each stage (poses, Gaussian, final curve).
    j["stage_rms_to_path_mm"] = {{"fused_poses", rmse(stage_fused) * 1e3},
                                 {"gaussian", rmse(stage_gauss) * 1e3},
                                 {"curve", rmse(all_curve) * 1e3}};
    j["smoother_window_s"] = sp.window_s;
    j["smoother_min_confidence"] = sp.min_confidence;
    j["smoother_corner_angle_deg"] = sp.corner_angle_deg;
    j["smoother_correct_drift"] = sp.correct_drift;
    j["late_imu"] = fuser.late_imu();
    j["rejected_vision"] = fuser.rejected_vision();
    const std::string png = o.out_dir + "/fusion-test-" + rig.name + ".png";
    plot_timeline(png, rows, 2.0, std::min(22.0, rows.empty() ? 22.0 : rows.back()[0]));
    j["plots"] = {png};
    if (!o.json_only)
      std::printf(
          "fusion test on %s: vision %.3f mm RMS (%ld frames), fused %.3f mm (%zu), dead reckoned %.3f mm (%zu), no "
          "estimate %ld\n",
          rig.name.c_str(), rmse(vis_e.e) * 1e3, vision_frames, rmse(fused_e.e) * 1e3, fused_e.e.size(),
          rmse(dr_e.e) * 1e3, dr_e.e.size(), invalid);
    std::cout << j.dump() << std::endl;
    return 0;
  } catch (const std::invalid_argument& e) {
    std::cerr << "fusion-test: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "fusion-test: " << e.what() << "\n";
    return 1;
  }
}
