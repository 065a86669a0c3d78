// bar-test — thesis §7.1, first experiment (Fig. 7.1a): a bar with two IR LEDs 81.0 mm apart
// moved through the working volume; the error of its measured length, grouped by depth, against
// the ideal single-frame bound (the same poses triangulated from projections perturbed only by the
// blob detector's measured centroid noise, perfect matching).
//
//   build/bin/bar-test --seed 1 --rig minoru-sim --frames 15000 --out /tmp
// Last stdout line: {"experiment":"bar-test","rig":..,"frames":N,"groups":[{"range_m":[lo,hi],
// "frames":n,"within_1mm_pct":..,"within_2mm_pct":..,"rmse_mm":..,"ideal_within_1mm_pct":..,
// "ideal_within_2mm_pct":..}],"within_1mm_pct_upto_1m":..,"within_2mm_pct_upto_1m":.., ...}
#include <cstdio>
#include <iostream>

#include "fires/runtime/clock.hpp"
#include "tracking_experiment.hpp"

using namespace fires;
using namespace fires::runtime;
using namespace fires::experiments;
using nlohmann::json;

namespace {
constexpr double kBar = 0.081;
}

int main(int argc, char** argv) {
  Options o;
  int mc = 4;
  if (const int rc =
          parse_options(argc, argv, "bar-test", "thesis §7.1 bar test: length error of an 81 mm two-LED bar", o,
                        [&](CLI::App& app) {
                          app.add_option("--mc", mc, "ideal-bound Monte Carlo draws per frame")->capture_default_str();
                        });
      rc >= 0)
    return rc;
  try {
    const vision::Rig rig = load_rig(o);
    const auto method = vision::parse_triangulation_method(o.method);
    SimulatedRig srig(rig, o.seed, o.fps);
    const double fps = srig.fps();
    const motion::PenMotion motion = o.trajectory.empty()
                                         ? volume_motion(o.seed, static_cast<double>(o.frames) / fps + 2.0, 0.5 * kBar)
                                         : motion::PenMotion::from_spec(o.trajectory);
    FrontEnd fe(srig.geometry(), matcher_params(o, rig), triangulator_params(o));
    // Ordering prior for the bar: image x (ghost pairings on a shared epipolar line cross over).
    const vision::OrderPrior x_order{{1, 0, 0}, {0, 0, 1}};

    auto groups = depth_groups();
    CentroidNoise noise;
    struct Scored {
      int group;
      std::array<Eigen::Vector3d, 2> truth;
    };
    std::vector<Scored> scored;
    long not_visible = 0, not_found = 0, far_off = 0;
    const Eigen::Vector3d a_pen(0, 0, 0), b_pen(kBar, 0, 0);
    Progress prog("bar-test", o.frames);
    for (long k = 0; k < o.frames; ++k) {
      prog.tick(k);
      std::array<std::vector<Eigen::Vector3d>, 2> em;
      for (int c = 0; c < 2; ++c) {
        const motion::PenState s = motion.at(ns_to_s(srig.mid_ns(c, static_cast<std::uint64_t>(k)) - 1'000'000'000));
        em[static_cast<std::size_t>(c)] = {s.point(a_pen), s.point(b_pen)};
      }
      const CameraBlobs bl = srig.observe(0, static_cast<std::uint64_t>(k), em[0]);
      const CameraBlobs br = srig.observe(1, static_cast<std::uint64_t>(k), em[1]);
      const auto res = fe.process(bl, br, x_order);
      bool vis = true;
      for (int c = 0; c < 2; ++c)
        for (const auto& p : em[static_cast<std::size_t>(c)]) vis = vis && srig.visible(c, p);
      if (!vis) {
        ++not_visible;
        continue;
      }
      // Centroid errors against the ideal projections (each camera at its own exposure).
      add_centroid_errors(noise, srig, em, bl, br);
      // The truth at the instant the chain reports (the earlier exposure).
      const motion::PenState s_ref = motion.at(ns_to_s(res.t_ref_ns - 1'000'000'000));
      const std::array<Eigen::Vector3d, 2> truth{s_ref.point(a_pen), s_ref.point(b_pen)};
      const int g = group_of(groups, 0.5 * (truth[0].z() + truth[1].z()));
      if (g < 0) continue;
      // The two cheapest disjoint candidate pairs are the bar's LEDs.
      const auto& c = res.candidates;
      double best = std::numeric_limits<double>::infinity();
      int bi = -1, bj = -1;
      for (std::size_t i = 0; i < c.size(); ++i)
        for (std::size_t j = i + 1; j < c.size(); ++j) {
          if (c[i].left_index == c[j].left_index || c[i].right_index == c[j].right_index) continue;
          if (c[i].cost + c[j].cost < best) {
            best = c[i].cost + c[j].cost;
            bi = static_cast<int>(i);
            bj = static_cast<int>(j);
          }
        }
      if (bi < 0) {
        ++not_found;
        groups[static_cast<std::size_t>(g)].error.push_back(std::numeric_limits<double>::infinity());
      } else {
        const Eigen::Vector3d p = c[static_cast<std::size_t>(bi)].position,
                              q = c[static_cast<std::size_t>(bj)].position;
        const double d1 =
            std::min((p - truth[0]).norm() + (q - truth[1]).norm(), (p - truth[1]).norm() + (q - truth[0]).norm());
        if (d1 > 0.02) ++far_off;  // a wrong pairing, or a point more than 2 cm off (Wiimote pixel locking)
        groups[static_cast<std::size_t>(g)].error.push_back((p - q).norm() - kBar);
      }
      scored.push_back({g, truth});
    }
    prog.done();

    // The ideal single-frame bound, on the same poses, with the measured centroid noise.
    std::mt19937_64 rng(o.seed * 31 + 7);
    for (const auto& s : scored)
      for (int r = 0; r < mc; ++r) {
        const auto p = ideal_triangulation(srig, method, {s.truth[0], s.truth[1]}, noise, rng);
        groups[static_cast<std::size_t>(s.group)].ideal_error.push_back((p[0] - p[1]).norm() - kBar);
      }

    json j;
    j["experiment"] = "bar-test";
    j["rig"] = rig.name;
    j["frames"] = scored.size();
    j["frames_run"] = o.frames;
    j["fps"] = fps;
    j["seed"] = o.seed;
    j["desync"] = o.desync;
    j["align"] = o.align;
    j["method"] = o.method;
    j["bar_length_mm"] = kBar * 1e3;
    j["skipped_not_in_view"] = not_visible;
    j["pairs_not_found"] = not_found;
    j["points_off_over_20mm"] = far_off;
    j["centroid_noise"] = noise.to_json();
    json gj = json::array();
    std::vector<double> upto, upto_ideal;
    for (const auto& g : groups) {
      gj.push_back({{"range_m", {g.lo, g.hi}},
                    {"frames", g.error.size()},
                    {"within_1mm_pct", pct_within(g.error, 0.001)},
                    {"within_2mm_pct", pct_within(g.error, 0.002)},
                    {"rmse_mm", rmse(g.error) * 1e3},
                    {"no_result", failures(g.error)},
                    {"ideal_within_1mm_pct", pct_within(g.ideal_error, 0.001)},
                    {"ideal_within_2mm_pct", pct_within(g.ideal_error, 0.002)},
                    {"ideal_rmse_mm", rmse(g.ideal_error) * 1e3}});
      if (g.hi <= 1.0 + 1e-9) {
        upto.insert(upto.end(), g.error.begin(), g.error.end());
        upto_ideal.insert(upto_ideal.end(), g.ideal_error.begin(), g.ideal_error.end());
      }
    }
    j["groups"] = gj;
    j["within_1mm_pct_upto_1m"] = pct_within(upto, 0.001);
    j["within_2mm_pct_upto_1m"] = pct_within(upto, 0.002);
    j["ideal_within_1mm_pct_upto_1m"] = pct_within(upto_ideal, 0.001);
    j["ideal_within_2mm_pct_upto_1m"] = pct_within(upto_ideal, 0.002);
    const std::string png = o.out_dir + "/bar-test-" + rig.name + ".png";
    histogram_png(png, groups, -10, 10, 80, "bar test (" + rig.name + "): length error, 81 mm bar",
                  "measured - true length (mm)");
    auto ideal_groups = groups;
    for (auto& g : ideal_groups) g.error = g.ideal_error;
    const std::string png_ideal = o.out_dir + "/bar-test-" + rig.name + "-ideal.png";
    histogram_png(png_ideal, ideal_groups, -10, 10, 80, "bar test (" + rig.name + "): ideal single-frame bound",
                  "length error (mm)");
    j["plots"] = {png, png_ideal};
    if (!o.json_only) {
      std::printf("bar test on %s, %zu frames scored (%ld not in view)\n", rig.name.c_str(), scored.size(),
                  not_visible);
      std::printf("%-10s %7s %9s %9s %8s %9s %9s\n", "depth m", "frames", "±1mm %", "±2mm %", "RMSE mm", "ideal±1",
                  "ideal±2");
      for (const auto& g : gj)
        std::printf("%4.1f-%-5.1f %7d %9.1f %9.1f %8.3f %9.1f %9.1f\n", g["range_m"][0].get<double>(),
                    g["range_m"][1].get<double>(), g["frames"].get<int>(), g["within_1mm_pct"].get<double>(),
                    g["within_2mm_pct"].get<double>(), g["rmse_mm"].get<double>(),
                    g["ideal_within_1mm_pct"].get<double>(), g["ideal_within_2mm_pct"].get<double>());
    }
    std::cout << j.dump() << std::endl;
    return 0;
  } catch (const std::invalid_argument& e) {
    std::cerr << "bar-test: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "bar-test: " << e.what() << "\n";
    return 1;
  }
}
