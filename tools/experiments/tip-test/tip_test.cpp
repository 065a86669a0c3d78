// tip-test — thesis §7.1, second experiment (Fig. 7.1b): a pen whose tip LED sits at the tip,
// moved through the working volume; on frames where all four LEDs are identified, the tip is
// estimated from the upper three only (eq. 4.13) and compared with the tip LED — the true one
// (the simulation knows it; primary) and the triangulated one (the thesis's ground truth,
// reported as *_vs_tip_led). Grouped by the tip's depth, against the ideal single-frame bound.
//
//   build/bin/tip-test --seed 1 --rig minoru-sim --frames 15000 --out /tmp
#include <cstdio>
#include <iostream>

#include "fires/runtime/clock.hpp"
#include "tracking_experiment.hpp"

using namespace fires;
using namespace fires::runtime;
using namespace fires::experiments;
using nlohmann::json;

int main(int argc, char** argv) {
  Options o;
  int mc = 4;
  std::string fit_name = "ls-line";
  if (const int rc =
          parse_options(argc, argv, "tip-test", "thesis §7.1 tip test: eq. 4.13 tip from the upper three LEDs", o,
                        [&](CLI::App& app) {
                          app.add_option("--mc", mc, "ideal-bound Monte Carlo draws per frame")->capture_default_str();
                          app.add_option("--direction-fit", fit_name, "ls-line | known-spacing")->capture_default_str();
                        });
      rc >= 0)
    return rc;
  try {
    const vision::Rig rig = load_rig(o);
    const auto method = vision::parse_triangulation_method(o.method);
    const auto fit = led_identifier::parse_direction_fit(fit_name);
    SimulatedRig srig(rig, o.seed, o.fps);
    const double fps = srig.fps();
    const motion::PenGeometry pg;  // tip LED at the tip (§7.1)
    led_identifier::LedIdentifier identifier(identifier_params(pg, fit_name));
    const led_identifier::TipTable& table = identifier.table();
    const double centre = 0.25 * (0 + pg.d1 + (pg.d1 + pg.d2) + (pg.d1 + pg.d2 + pg.d3));
    const motion::PenMotion motion = o.trajectory.empty()
                                         ? volume_motion(o.seed, static_cast<double>(o.frames) / fps + 2.0, centre)
                                         : motion::PenMotion::from_spec(o.trajectory);
    FrontEnd fe(srig.geometry(), matcher_params(o, rig), triangulator_params(o));

    auto groups = depth_groups();
    auto groups_led = depth_groups();  // thesis-style: against the triangulated tip LED
    CentroidNoise noise;
    struct Scored {
      int group;
      std::array<Eigen::Vector3d, 4> leds;
    };
    std::vector<Scored> scored;
    long not_visible = 0, not_identified = 0, misidentified = 0, visible_frames = 0;
    std::optional<Eigen::Vector3d> last_dir, last_tip;
    Progress prog("tip-test", o.frames);
    for (long k = 0; k < o.frames; ++k) {
      prog.tick(k);
      std::array<std::vector<Eigen::Vector3d>, 2> em;
      for (int c = 0; c < 2; ++c) {
        const motion::PenState s = motion.at(ns_to_s(srig.mid_ns(c, static_cast<std::uint64_t>(k)) - 1'000'000'000));
        const auto L = s.leds(pg);
        em[static_cast<std::size_t>(c)].assign(L.begin(), L.end());
      }
      const CameraBlobs bl = srig.observe(0, static_cast<std::uint64_t>(k), em[0]);
      const CameraBlobs br = srig.observe(1, static_cast<std::uint64_t>(k), em[1]);
      const Eigen::Vector3d up(0, -1, 0);
      const auto prior_dir = last_dir ? *last_dir : up;
      const auto res =
          fe.process(bl, br, vision::OrderPrior{prior_dir, last_tip ? *last_tip : Eigen::Vector3d(0, 0, 0.8)});
      const led_identifier::Pose pose = identifier.process({res.t_ref_ns, res.candidates, prior_dir});
      const auto& id = pose.id;
      last_dir.reset();
      bool vis = true;
      for (int c = 0; c < 2; ++c)
        for (const auto& p : em[static_cast<std::size_t>(c)]) vis = vis && srig.visible(c, p);
      std::array<std::optional<Eigen::Vector3d>, 4> pos;
      std::array<Eigen::Matrix3d, 4> cov;
      for (int a = 0; a < 4; ++a) {
        cov[static_cast<std::size_t>(a)] = Eigen::Matrix3d::Identity() * 1e-6;
        const int ci = id.candidate[static_cast<std::size_t>(a)];
        if (ci < 0) continue;
        pos[static_cast<std::size_t>(a)] = res.candidates[static_cast<std::size_t>(ci)].position;
        cov[static_cast<std::size_t>(a)] = res.candidates[static_cast<std::size_t>(ci)].covariance;
      }
      last_tip.reset();
      if (pose.valid) {
        last_dir = pose.tip.direction;
        last_tip = pose.tip.tip;
      }
      if (!vis) {
        ++not_visible;
        continue;
      }
      ++visible_frames;
      add_centroid_errors(noise, srig, em, bl, br);
      // The thesis keeps only frames where all four LEDs are seen and identified.
      if (id.mask != 0b1111) {
        ++not_identified;
        continue;
      }
      const motion::PenState s_ref = motion.at(ns_to_s(res.t_ref_ns - 1'000'000'000));
      const auto truth = s_ref.leds(pg);
      const int g = group_of(groups, truth[0].z());
      if (g < 0) continue;
      bool wrong = false;
      for (int a = 0; a < 4; ++a)
        wrong = wrong || (*pos[static_cast<std::size_t>(a)] - truth[static_cast<std::size_t>(a)]).norm() > 0.02;
      if (wrong) ++misidentified;
      // Forcing the system to use the three upper LEDs only (eq. 4.13, configuration 0b1110).
      std::array<std::optional<Eigen::Vector3d>, 4> upper = pos;
      upper[0].reset();
      const auto est = led_identifier::estimate_tip(upper, cov, table, fit);
      groups[static_cast<std::size_t>(g)].error.push_back((est.tip - truth[0]).norm());
      groups_led[static_cast<std::size_t>(g)].error.push_back((est.tip - *pos[0]).norm());
      scored.push_back({g, truth});
    }
    prog.done();

    std::mt19937_64 rng(o.seed * 31 + 11);
    for (const auto& s : scored)
      for (int r = 0; r < mc; ++r) {
        const auto p = ideal_triangulation(srig, method, {s.leds.begin(), s.leds.end()}, noise, rng);
        std::array<std::optional<Eigen::Vector3d>, 4> upper{std::nullopt, p[1], p[2], p[3]};
        std::array<Eigen::Matrix3d, 4> cov;
        cov.fill(Eigen::Matrix3d::Identity() * 1e-6);
        const auto est = led_identifier::estimate_tip(upper, cov, table, fit);
        groups[static_cast<std::size_t>(s.group)].ideal_error.push_back((est.tip - s.leds[0]).norm());
        groups_led[static_cast<std::size_t>(s.group)].ideal_error.push_back((est.tip - p[0]).norm());
      }

    json j;
    j["experiment"] = "tip-test";
    j["rig"] = rig.name;
    j["frames"] = scored.size();
    j["frames_run"] = o.frames;
    j["frames_all_four_visible"] = visible_frames;
    j["fps"] = fps;
    j["seed"] = o.seed;
    j["desync"] = o.desync;
    j["align"] = o.align;
    j["method"] = o.method;
    j["direction_fit"] = fit_name;
    j["skipped_not_in_view"] = not_visible;
    j["skipped_not_all_identified"] = not_identified;
    j["misidentified"] = misidentified;
    j["centroid_noise"] = noise.to_json();
    auto group_json = [](const std::vector<Group>& gs, std::vector<double>& upto, std::vector<double>& upto_ideal,
                         std::vector<double>& all) {
      json gj = json::array();
      for (const auto& g : gs) {
        gj.push_back({{"range_m", {g.lo, g.hi}},
                      {"frames", g.error.size()},
                      {"under_1mm_pct", pct_within(g.error, 0.001)},
                      {"under_2mm_pct", pct_within(g.error, 0.002)},
                      {"rmse_mm", rmse(g.error) * 1e3},
                      {"no_result", failures(g.error)},
                      {"ideal_under_1mm_pct", pct_within(g.ideal_error, 0.001)},
                      {"ideal_under_2mm_pct", pct_within(g.ideal_error, 0.002)},
                      {"ideal_rmse_mm", rmse(g.ideal_error) * 1e3}});
        all.insert(all.end(), g.error.begin(), g.error.end());
        if (g.hi <= 1.0 + 1e-9) {
          upto.insert(upto.end(), g.error.begin(), g.error.end());
          upto_ideal.insert(upto_ideal.end(), g.ideal_error.begin(), g.ideal_error.end());
        }
      }
      return gj;
    };
    std::vector<double> upto, upto_ideal, all, upto2, upto_ideal2, all2;
    j["groups"] = group_json(groups, upto, upto_ideal, all);
    j["under_1mm_pct_upto_1m"] = pct_within(upto, 0.001);
    j["under_2mm_pct_upto_1m"] = pct_within(upto, 0.002);
    j["ideal_under_1mm_pct_upto_1m"] = pct_within(upto_ideal, 0.001);
    j["ideal_under_2mm_pct_upto_1m"] = pct_within(upto_ideal, 0.002);
    j["rmse_mm"] = rmse(all) * 1e3;
    j["under_2mm_pct_all"] = pct_within(all, 0.002);
    j["groups_vs_tip_led"] = group_json(groups_led, upto2, upto_ideal2, all2);
    j["under_2mm_pct_all_vs_tip_led"] = pct_within(all2, 0.002);
    const std::string png = o.out_dir + "/tip-test-" + rig.name + ".png";
    histogram_png(png, groups, 0, 10, 50, "tip test (" + rig.name + "): eq. 4.13 from LEDs 2-4 vs the tip",
                  "tip error (mm)");
    auto ideal_groups = groups;
    for (auto& g : ideal_groups) g.error = g.ideal_error;
    const std::string png_ideal = o.out_dir + "/tip-test-" + rig.name + "-ideal.png";
    histogram_png(png_ideal, ideal_groups, 0, 10, 50, "tip test (" + rig.name + "): ideal single-frame bound",
                  "tip error (mm)");
    j["plots"] = {png, png_ideal};
    if (!o.json_only) {
      std::printf("tip test on %s, %zu frames scored (%ld not in view, %ld not all identified, %ld misidentified)\n",
                  rig.name.c_str(), scored.size(), not_visible, not_identified, misidentified);
      std::printf("%-10s %7s %9s %9s %8s %9s %9s\n", "depth m", "frames", "<1mm %", "<2mm %", "RMSE mm", "ideal<1",
                  "ideal<2");
      for (const auto& g : j["groups"])
        std::printf("%4.1f-%-5.1f %7d %9.1f %9.1f %8.3f %9.1f %9.1f\n", g["range_m"][0].get<double>(),
                    g["range_m"][1].get<double>(), g["frames"].get<int>(), g["under_1mm_pct"].get<double>(),
                    g["under_2mm_pct"].get<double>(), g["rmse_mm"].get<double>(),
                    g["ideal_under_1mm_pct"].get<double>(), g["ideal_under_2mm_pct"].get<double>());
    }
    std::cout << j.dump() << std::endl;
    return 0;
  } catch (const std::invalid_argument& e) {
    std::cerr << "tip-test: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "tip-test: " << e.what() << "\n";
    return 1;
  }
}
