// calibrate — stereo calibration of a camera pair by Zhang's method (thesis §4.1.1) through
// OpenCV, from image pairs of a chessboard or circle grid: rendered from a known rig
// (--synthetic), read from files (--left/--right), or captured live from two V4L2 devices
// (--devices). Writes the OpenCV FileStorage YAML every downstream node reads
// (fires/vision/stereo_rig.hpp).
#include <poll.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "fires/args/parse.hpp"
#include "fires/vision/file_source.hpp"
#include "fires/vision/stereo_calibration.hpp"
#include "fires/vision/v4l2_capture.hpp"

namespace fs = std::filesystem;
using namespace fires::vision;
using nlohmann::json;

namespace {

struct UsageError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

std::vector<CalibrationView> views_from_files(const std::string& left_glob, const std::string& right_glob) {
  const auto l = expand_glob(left_glob), r = expand_glob(right_glob);
  if (l.empty()) throw UsageError("no file matches --left '" + left_glob + "'");
  if (r.empty()) throw UsageError("no file matches --right '" + right_glob + "'");
  if (l.size() != r.size())
    throw UsageError("--left matches " + std::to_string(l.size()) + " files but --right matches " +
                     std::to_string(r.size()) + "; the pairs are taken in sorted order and must match one to one");
  std::vector<CalibrationView> views;
  for (std::size_t i = 0; i < l.size(); ++i) {
    CalibrationView v;
    v.name = fs::path(l[i]).filename().string() + " + " + fs::path(r[i]).filename().string();
    v.left_source = l[i];
    v.right_source = r[i];
    v.left = cv::imread(l[i], cv::IMREAD_GRAYSCALE);
    v.right = cv::imread(r[i], cv::IMREAD_GRAYSCALE);
    if (v.left.empty()) throw UsageError("'" + l[i] + "' is not an image OpenCV can read");
    if (v.right.empty()) throw UsageError("'" + r[i] + "' is not an image OpenCV can read");
    views.push_back(std::move(v));
  }
  return views;
}

std::vector<CalibrationView> views_from_devices(const std::string& devices, int width, int height, int count,
                                                double interval, double timeout, const CalibrationPattern& p) {
  const auto comma = devices.find(',');
  if (comma == std::string::npos) throw UsageError("--devices needs two devices: LEFT,RIGHT");
  V4l2Options o;
  o.width = width;
  o.height = height;
  o.fps = 15;
  o.device = devices.substr(0, comma);
  V4l2Capture left(o);  // V4l2Error (invalid_argument) names the device
  o.device = devices.substr(comma + 1);
  V4l2Capture right(o);
  left.start();
  right.start();
  std::vector<CalibrationView> views;
  cv::Mat last_l, last_r;
  const auto t0 = std::chrono::steady_clock::now();
  auto next = t0;
  while (static_cast<int>(views.size()) < count) {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > timeout) break;
    pollfd fds[2] = {{left.fd(), POLLIN, 0}, {right.fd(), POLLIN, 0}};
    ::poll(fds, 2, 100);
    while (auto f = left.read())
      last_l = cv::Mat(f->height, f->width, CV_8U, const_cast<std::uint8_t*>(f->data), f->stride).clone();
    while (auto f = right.read())
      last_r = cv::Mat(f->height, f->width, CV_8U, const_cast<std::uint8_t*>(f->data), f->stride).clone();
    if (last_l.empty() || last_r.empty() || std::chrono::steady_clock::now() < next) continue;
    next = std::chrono::steady_clock::now() +
           std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(interval));
    if (!detect_pattern(last_l, p) || !detect_pattern(last_r, p)) {
      std::cerr << "calibrate: pattern not in view of both cameras yet\n";
      continue;
    }
    CalibrationView v;
    v.name = "capture_" + std::to_string(views.size());
    v.left_source = left.description();
    v.right_source = right.description();
    v.left = last_l.clone();
    v.right = last_r.clone();
    views.push_back(std::move(v));
    std::cerr << "calibrate: captured view " << views.size() << "/" << count << " — move the board\n";
  }
  return views;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Stereo calibration (Zhang's method, OpenCV) of a camera pair from views of a chessboard or circle grid.\n"
      "Writes OpenCV FileStorage YAML: K1 D1 K2 D2 R T E F R1 R2 P1 P2 Q, image size, RMS (lengths in metres).",
      "calibrate"};
  std::string synthetic, left_glob, right_glob, devices, output, pattern_kind = "chessboard", board = "9x6", save_views,
                                                                 rig_name;
  std::string camera_names = "left,right";
  double square = 0.025, max_rms = 0.5, interval = 1.0, timeout = 300;
  int views_n = 25, width = 640, height = 480;
  std::uint64_t seed = 1;
  bool force = false, json_out = false, no_noise = false, k3 = false, no_tangential = false;
  auto* mode = app.add_option_group("source", "where the views come from (exactly one)");
  mode->add_option("--synthetic", synthetic, "render views of a simulated rig (name in config/rigs/ or a path)");
  mode->add_option("--left", left_glob, "left images (glob, sorted; paired with --right in order)");
  mode->add_option("--devices", devices, "capture live from two V4L2 devices LEFT,RIGHT");
  mode->require_option(1);
  app.add_option("--right", right_glob, "right images (glob, sorted)");
  app.add_option("-o,--output", output, "calibration file to write (atomically)")->required();
  app.add_option("--pattern", pattern_kind, "chessboard | circles | acircles")->capture_default_str();
  app.add_option("--board", board, "pattern size COLSxROWS (inner corners or dots)")->capture_default_str();
  app.add_option("--square", square, "corner / dot pitch, m")->capture_default_str();
  app.add_option("--views", views_n, "views to render (--synthetic) or capture (--devices)")->capture_default_str();
  app.add_option("--seed", seed, "random seed of the synthetic board poses and noise")->capture_default_str();
  app.add_flag("--no-noise", no_noise, "render synthetic views without sensor noise");
  app.add_option("--save-views", save_views,
                 "write the views as DIR/left_NN.png, DIR/right_NN.png (--synthetic, --devices)");
  app.add_option("--width", width, "capture width (--devices)")->capture_default_str();
  app.add_option("--height", height, "capture height (--devices)")->capture_default_str();
  app.add_option("--interval", interval, "seconds between captured views (--devices)")->capture_default_str();
  app.add_option("--timeout", timeout, "give up capturing after this many seconds (--devices)")->capture_default_str();
  app.add_option("--max-rms", max_rms, "refuse to write a calibration whose stereo RMS exceeds this, px")
      ->capture_default_str();
  app.add_flag("--force", force, "write the calibration even when its stereo RMS exceeds --max-rms");
  app.add_flag("--k3", k3, "estimate k3 too (default: k1, k2, p1, p2)");
  app.add_flag("--no-tangential", no_tangential, "fix p1 = p2 = 0");
  app.add_option("--rig-name", rig_name, "rig name stored in the file (default: the synthetic rig's name)");
  app.add_option("--cameras", camera_names, "camera names stored in the file, LEFT,RIGHT")->capture_default_str();
  app.add_flag("--json", json_out, "print a JSON summary as the last stdout line");
  if (const int code = fires::args::parse(app, argc, argv); code >= 0) return code;

  try {
    const auto pattern = CalibrationPattern::parse(pattern_kind, board, square);
    if (views_n < 3 || views_n > 500) throw UsageError("--views must be in [3, 500]");
    if (!(max_rms > 0)) throw UsageError("--max-rms must be > 0");
    const auto comma = camera_names.find(',');
    if (comma == std::string::npos || comma == 0 || comma + 1 == camera_names.size())
      throw UsageError("--cameras must be LEFT,RIGHT");
    if (!left_glob.empty() && right_glob.empty()) throw UsageError("--left needs --right");
    if (left_glob.empty() && !right_glob.empty()) throw UsageError("--right needs --left");
    const auto out_dir = fs::path(output).parent_path();
    if (!out_dir.empty() && !fs::is_directory(out_dir))
      throw UsageError("the output directory '" + out_dir.string() + "' does not exist");

    std::vector<CalibrationView> views;
    std::optional<Rig> rig;
    if (!synthetic.empty()) {
      rig = Rig::load(Rig::resolve(synthetic));
      if (rig->cameras.size() < 2) throw UsageError("rig '" + rig->name + "' has fewer than two cameras");
      if (rig->is_wiimote())
        throw UsageError("rig '" + rig->name + "' is a wiimote rig: its cameras report blobs, not images");
      std::cerr << "calibrate: rendering " << views_n << " views of the " << pattern.name() << " seen by rig '"
                << rig->name << "'\n";
      views = render_synthetic_views(*rig, pattern, views_n, seed, !no_noise);
      if (rig_name.empty()) rig_name = rig->name;
    } else if (!left_glob.empty()) {
      views = views_from_files(left_glob, right_glob);
    } else {
      views = views_from_devices(devices, width, height, views_n, interval, timeout, pattern);
    }
    if (!save_views.empty()) {
      fs::create_directories(save_views);
      for (std::size_t i = 0; i < views.size(); ++i) {
        char l[32], r[32];
        std::snprintf(l, sizeof l, "/left_%02zu.png", i);
        std::snprintf(r, sizeof r, "/right_%02zu.png", i);
        if (!cv::imwrite(save_views + l, views[i].left) || !cv::imwrite(save_views + r, views[i].right))
          throw std::runtime_error("cannot write the views into '" + save_views + "'");
      }
    }
    StereoCalibrationOptions opt;
    opt.rig_name = rig_name;
    opt.left_name = camera_names.substr(0, comma);
    opt.right_name = camera_names.substr(comma + 1);
    opt.estimate_k3 = k3;
    opt.fix_tangential = no_tangential;
    opt.progress = [](std::size_t, std::size_t, const std::string& msg) {
      if (msg.find("skipped") != std::string::npos) std::cerr << "calibrate: " << msg << "\n";
    };
    std::cerr << "calibrate: detecting the " << pattern.name() << " in " << views.size() << " view pairs\n";
    const auto res = calibrate_stereo(views, pattern, opt);
    const auto& cal = res.cal;
    std::cerr << "calibrate: " << res.used.size() << " views used, " << res.rejected.size() << " skipped; RMS left "
              << cal.rms_left << " px, right " << cal.rms_right << " px, stereo " << cal.rms_stereo << " px; baseline "
              << cal.baseline() * 1000 << " mm\n";
    json j = {{"ok", false},
              {"output", output},
              {"pattern", pattern.name()},
              {"views_used", res.used.size()},
              {"views_rejected", json::array()},
              {"rms_left", cal.rms_left},
              {"rms_right", cal.rms_right},
              {"rms_stereo", cal.rms_stereo},
              {"fx_left", cal.left.fx},
              {"fy_left", cal.left.fy},
              {"cx_left", cal.left.cx},
              {"cy_left", cal.left.cy},
              {"fx_right", cal.right.fx},
              {"fy_right", cal.right.fy},
              {"cx_right", cal.right.cx},
              {"cy_right", cal.right.cy},
              {"k1_left", cal.left.dist.k1},
              {"k1_right", cal.right.dist.k1},
              {"T", {cal.T.x(), cal.T.y(), cal.T.z()}},
              {"baseline_m", cal.baseline()}};
    for (const auto& r : res.rejected) j["views_rejected"].push_back({{"name", r.name}, {"reason", r.reason}});
    if (rig) {
      // Synthetic: the truth is known — report the errors.
      const auto ideal = rig->ideal_calibration();
      double focal = 0, pp = 0;
      for (const auto& [est, tru] : {std::pair{&cal.left, &ideal.left}, std::pair{&cal.right, &ideal.right}}) {
        focal = std::max({focal, std::abs(est->fx / tru->fx - 1), std::abs(est->fy / tru->fy - 1)});
        pp = std::max({pp, std::abs(est->cx - tru->cx), std::abs(est->cy - tru->cy)});
      }
      j["truth"] = {{"focal_rel_error_max", focal},
                    {"principal_point_error_px_max", pp},
                    {"baseline_error_mm", (cal.baseline() - ideal.baseline()) * 1000},
                    {"T_error_mm", (cal.T - ideal.T).norm() * 1000}};
      std::cerr << "calibrate: vs the rig: focal within " << focal * 100 << " %, principal point within " << pp
                << " px, baseline off by " << (cal.baseline() - ideal.baseline()) * 1000 << " mm\n";
    }
    if (cal.rms_stereo > max_rms && !force) {
      std::cerr << "calibrate: stereo RMS " << cal.rms_stereo << " px exceeds --max-rms " << max_rms
                << " px; not writing " << output << " (use --force to write it anyway)\n";
      if (json_out) std::cout << j.dump() << std::endl;
      return 2;
    }
    cal.save(output);
    j["ok"] = true;
    std::cerr << "calibrate: wrote " << output << "\n";
    if (json_out) std::cout << j.dump() << std::endl;
    return 0;
  } catch (const std::invalid_argument& e) {
    std::cerr << "calibrate: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "calibrate: failed: " << e.what() << "\n";
    return 1;
  }
}
