// Scene economy (economy.hpp): the cut follows the reach of the waves, and
// the economised scene gives the gauges of the whole one.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "mpe/case_file.hpp"
#include "mpe/checkpoint.hpp"
#include "mpe/economy.hpp"
#include "mpe/error.hpp"
#include "mpe/gauge.hpp"
#include "mpe/runner.hpp"
#include "mpe/solver.hpp"
#include "scenes.hpp"

namespace fs = std::filesystem;
using namespace mpe;

namespace {

// A 10 m tank 0.1 m deep, a bump started at 0.5 m/s from x = 3 m, one gauge at 5 m.
Case long_tank() {
  Case c;
  c.depth = 0.1;
  c.l0 = 0.01;
  c.add_tank(0.0, 10.0, 0.2);
  test::add_bump(c, 3.0, 0.5);
  c.bodies[0].shape.params = Params("body.0.shape").set("length", 0.2).set("height", 0.03);
  c.gauges = {{"g", 5.0, "volume"}};
  c.t_end = 2.0;
  return c;
}

Economy plan(const Case& c) { return plan_economy(c); }

// Every gauge's elevation at every step (m), NaN where it cannot read.
std::vector<std::vector<double>> gauge_series(const Case& c, ParticleCounts* counts = nullptr) {
  Solver s(c);
  if (counts) *counts = s.counts();
  const std::vector<WaveGauge> gauges = make_gauges(c, s.gauge_offset());
  std::vector<std::vector<double>> eta(gauges.size());
  while (s.time() < c.t_end - 0.5 * s.dt()) {
    s.step();
    for (std::size_t g = 0; g < gauges.size(); ++g) {
      const auto e = gauges[g].elevation(s.particles());
      eta[g].push_back(e ? *e : std::nan(""));
    }
  }
  return eta;
}

// The largest difference between the whole and the economised scene's
// gauges, and the largest elevation the whole scene's gauges read (m).
std::pair<double, double> compare_with_whole(Case c, double max_fraction_kept) {
  c.trim = false;
  ParticleCounts whole_n, cut_n;
  const auto whole = gauge_series(c, &whole_n);
  c.trim = true;
  const auto cut = gauge_series(c, &cut_n);
  REQUIRE(whole.size() == cut.size());
  double diff = 0, peak = 0;
  long unread = 0, samples = 0;
  for (std::size_t g = 0; g < whole.size(); ++g) {
    REQUIRE(whole[g].size() == cut[g].size());
    for (std::size_t k = 0; k < whole[g].size(); ++k) {
      ++samples;
      if (std::isnan(whole[g][k]) != std::isnan(cut[g][k])) ++unread;
      if (std::isnan(whole[g][k]) || std::isnan(cut[g][k])) continue;
      diff = std::max(diff, std::abs(whole[g][k] - cut[g][k]));
      peak = std::max(peak, std::abs(whole[g][k]));
    }
  }
  std::printf("%s: %zu of %zu particles; largest gauge difference %.2e h, largest elevation %.3f h; "
              "%ld of %ld samples read by one scene only\n",
              c.name.c_str(), cut_n.total, whole_n.total, diff / c.depth, peak / c.depth, unread, samples);
  CHECK(cut_n.total <= max_fraction_kept * whole_n.total);
  CHECK(unread <= samples / 1000);
  return {diff, peak};
}

}  // namespace

TEST_CASE("the economised scene reaches as far as a wave can go and come back by the end", "[economy]") {
  const Case c = long_tank();
  const Economy e = plan(c);
  REQUIRE(e.trimmed);
  const double cg = 1.5 * std::sqrt(c.g * c.depth), pad = 2 * 3.1 * c.l0;
  CHECK(e.signal_speed == Approx(cg));
  // Left: the wave leaves the bump's tail (2.9 m) at t = 0 for the cut and
  // comes back to the gauge (5 m) at t_end.
  CHECK(e.x0 == Approx(0.5 * (2.9 + 5.0 - cg * 2.0) - pad).margin(0.5 * 2 * c.l0));
  // Right: the bump's nose leaves 3.1 m at t = 0 (it is slower than the wave).
  CHECK(e.x1 == Approx(0.5 * (3.1 + 5.0 + cg * 2.0) + pad).margin(0.5 * 2 * c.l0));
  CHECK(e.full_x0 == 0.0);
  CHECK(e.full_x1 == 10.0);
  CHECK_THAT(e.note, Catch::Contains("scene.trim = false"));

  // A longer run needs more, up to the whole tank.
  Case longer = c;
  longer.t_end = 3.0;
  const Economy l = plan(longer);
  CHECK(l.x0 < e.x0);
  CHECK(l.x1 > e.x1);
  longer.t_end = 8.0;
  CHECK_FALSE(plan(longer).trimmed);

  // A bump faster than any wave: its path bounds the cut ahead, 4 h beyond its nose.
  Case fast = c;
  fast.bodies[0].motion.params.set("speed", 2.0);
  CHECK(plan(fast).x1 == Approx(3.1 + 2.0 * 2.0 + 4 * c.depth).margin(2 * c.l0));

  // Nothing to cut for: trim off, no gauge, nothing that forces the water.
  Case off = c;
  off.trim = false;
  CHECK_FALSE(plan(off).trimmed);
  Case blind = c;
  blind.gauges.clear();
  CHECK_FALSE(plan(blind).trimmed);
  Case still = c;
  still.bodies.clear();
  const Economy s = plan(still);
  CHECK_FALSE(s.trimmed);
  CHECK_THAT(s.note, Catch::Contains("nothing forces the water"));
  // ... but water above the still-water level slumps: that is a source.
  still.fluid.push_back({6.0, 7.0, 0.1, 0.15});
  const Economy hump = plan(still);
  CHECK(hump.trimmed);
  CHECK(hump.signal_speed == Approx(2 * std::sqrt(c.g * 0.15)));  // it spreads as a dam break
  CHECK(hump.x0 < 6.0 - 4 * c.depth);
  CHECK(hump.x1 > 7.0 + 4 * c.depth);
}

TEST_CASE("the cut scene is the whole one's water and walls within the cut, closed by walls", "[economy]") {
  Case c = long_tank();
  c.walls.push_back({8.0, 8.2, 0.0, 0.05});  // a step beyond the cut
  const Case t = trim_case(c, 1.0, 7.0);
  REQUIRE(t.fluid.size() == 1);
  CHECK(t.fluid[0].x0 == 1.0);
  CHECK(t.fluid[0].x1 == 7.0);
  CHECK(t.fluid[0].y1 == c.depth);
  double x_min = INFINITY, x_max = -INFINITY;
  int tall = 0;
  for (const Rect& r : t.walls) {
    x_min = std::min(x_min, r.x0), x_max = std::max(x_max, r.x1);
    tall += r.y1 >= 0.2 && (r.x1 == 1.0 || r.x0 == 7.0);
  }
  CHECK(x_min == Approx(1.0 - 8 * c.l0));
  CHECK(x_max == Approx(7.0 + 8 * c.l0));  // the step at 8 m is gone
  CHECK(tall == 2);  // the two cuts, as tall as the tank's walls
  CHECK(t.gauges.size() == c.gauges.size());
  CHECK(t.bodies.size() == c.bodies.size());
}

TEST_CASE("Lee Fr = 1.01, coarse: the economised scene gives the whole one's gauges within 0.005 h",
          "[economy][physics][lee]") {
  Case c = load_case(fs::path(MPE_SOURCE_DIR) / "cases" / "lee_fr101_coarse.toml");
  // Gauges the leading wave and the bump pass within the run, which the cut
  // shortens from 4 m to 1.9 m.
  c.gauges = {{"x1.5", 1.5, "volume"}, {"x2.0", 2.0, "volume"}};
  c.t_end = 1.6;
  const auto [diff, peak] = compare_with_whole(c, 0.6);
  CHECK(peak >= 0.1 * c.depth);  // a wave to compare
  CHECK(diff <= 0.005 * c.depth);
}

TEST_CASE("the translating Gaussian, coarse: the economised scene gives the whole one's gauges within 0.005 h",
          "[economy][physics][gaussian]") {
  const Case c = load_case(fs::path(MPE_SOURCE_DIR) / "cases" / "gaussian_michele_coarse.toml");
  const auto [diff, peak] = compare_with_whole(c, 0.8);
  CHECK(peak >= 0.05 * c.depth);
  CHECK(diff <= 0.005 * c.depth);
}

TEST_CASE("a trimmed run resumes in the scene it was built with, and refuses an end its cut cannot reach",
          "[economy][checkpoint]") {
  const fs::path out = fs::temp_directory_path() / "mpe_test_economy_resume";
  fs::remove_all(out);
  Case c = long_tank();
  c.l0 = 0.02;
  c.settle_time = 0;
  c.start = "lattice";
  c.t_end = 0.02;
  c.output_interval = 0;
  RunOptions o;
  o.threads = 1;
  o.out_dir = out;
  const RunSummary first = run_case(c, o);
  CHECK(first.full_particles > first.particles);
  const Checkpoint k = read_checkpoint(out / "checkpoint.bin");
  const Economy e = plan(c);
  CHECK(k.modelled_x0 == e.x0);
  CHECK(k.modelled_x1 == e.x1);

  // Continued to an end that needs more water than it was built with: refused.
  o.resume = true;
  Case on = c;
  on.t_end = 2.0;
  CHECK(plan(on).x1 > e.x1);
  CHECK_THROWS_WITH(run_case(on, o), Catch::Contains("scene.trim") && Catch::Contains("time.end"));
  // The same end time resumes (nothing left to run: the checkpoint is at it).
  CHECK_NOTHROW(run_case(c, o));
}
