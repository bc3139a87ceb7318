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

struct Cost {
  ParticleCounts counts;       // at the start
  double particle_steps = 0;   // computed (a freeze's dormant particles not counted)
  std::size_t freezes = 0;
};

// Every gauge's elevation at every step (m), NaN where it cannot read.
std::vector<std::vector<double>> gauge_series(const Case& c, Cost* cost = nullptr) {
  Solver s(c);
  if (cost) cost->counts = s.counts();
  const std::vector<WaveGauge> gauges = make_gauges(c, s.gauge_offset());
  std::vector<std::vector<double>> eta(gauges.size());
  while (s.time() < c.t_end - 0.5 * s.dt()) {
    s.step();
    for (std::size_t g = 0; g < gauges.size(); ++g) {
      const auto e = gauges[g].elevation(s.particles());
      eta[g].push_back(e ? *e : std::nan(""));
    }
  }
  if (cost) cost->particle_steps = s.particle_steps(), cost->freezes = s.freezes_made().size();
  return eta;
}

// The largest difference between the whole and the economised scene's
// gauges, and the largest elevation the whole scene's gauges read (m); the
// economised scene must cost at most max_fraction of the whole one's
// particle-steps, and freeze water if `freezes`.
std::pair<double, double> compare_with_whole(Case c, double max_fraction, bool freezes) {
  c.trim = false;
  Cost whole_n, cut_n;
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
  const double kept = cut_n.particle_steps / whole_n.particle_steps;
  std::printf("%s: %zu of %zu particles, %zu freezes, %.1f %% of the particle-steps; largest gauge "
              "difference %.2e h, largest elevation %.3f h; %ld of %ld samples read by one scene only\n",
              c.name.c_str(), cut_n.counts.total, whole_n.counts.total, cut_n.freezes, 100 * kept, diff / c.depth,
              peak / c.depth, unread, samples);
  CHECK(whole_n.freezes == 0);
  CHECK((cut_n.freezes > 0) == freezes);
  CHECK(kept <= max_fraction);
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
  // shortens from 4 m to 1.8 m; from 0.71 s the water behind the bump
  // freezes, by the end all but 1.33-2.21 m (measured: 41.5 % of the whole
  // scene's particle-steps, the gauges within 2.6e-4 h of it).
  c.gauges = {{"x1.5", 1.5, "volume"}, {"x2.0", 2.0, "volume"}};
  c.t_end = 1.6;
  const auto [diff, peak] = compare_with_whole(c, 0.45, true);
  CHECK(peak >= 0.1 * c.depth);  // a wave to compare
  CHECK(diff <= 0.005 * c.depth);
}

TEST_CASE("the translating Gaussian, coarse: the economised scene gives the whole one's gauges within 0.005 h",
          "[economy][physics][gaussian]") {
  const Case c = load_case(fs::path(MPE_SOURCE_DIR) / "cases" / "gaussian_michele_coarse.toml");
  // The bed's path and 4 h beyond it leave nothing to freeze (measured: 70.9 %
  // of the particle-steps, the gauges within 2.3e-4 h).
  const auto [diff, peak] = compare_with_whole(c, 0.8, false);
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

TEST_CASE("water the gauges can no longer see freezes into the walls; a run resumed across a freeze is the same",
          "[economy][checkpoint]") {
  Case c = long_tank();
  c.l0 = 0.02;
  c.settle_time = 0;
  c.start = "lattice";
  const Economy e = plan(c);
  REQUIRE(e.freezes.size() >= 2);
  // Each freeze's edges within the modelled water, moving in.
  for (std::size_t k = 0; k < e.freezes.size(); ++k) {
    CHECK(e.freezes[k].x0 >= e.x0);
    CHECK(e.freezes[k].x1 <= e.x1);
    CHECK(e.freezes[k].x0 < c.gauges[0].x);
    CHECK(e.freezes[k].x1 > c.gauges[0].x);
    if (k > 0) CHECK((e.freezes[k].x0 > e.freezes[k - 1].x0 || e.freezes[k].x1 < e.freezes[k - 1].x1));
    // No signal leaving a frozen edge at the freeze reaches the gauge by
    // t_end, nor comes within 4 h of it.
    for (const double gap : {e.freezes[k].x0 > e.x0 ? c.gauges[0].x - e.freezes[k].x0 : INFINITY,
                             e.freezes[k].x1 < e.x1 ? e.freezes[k].x1 - c.gauges[0].x : INFINITY})
      CHECK(e.freezes[k].time + (gap - 4 * c.depth) / e.signal_speed >= c.t_end - 1e-9);
  }
  Case off = c;
  off.freeze = false;
  CHECK(plan(off).freezes.empty());

  // Two freezes in: what froze stands still as walls and dummies.
  const double t_half = e.freezes[1].time + 0.05;
  Solver s(c);
  while (s.time() < t_half) s.step();
  REQUIRE(s.freezes_made().size() >= 2);
  const Particles& p = s.particles();
  std::vector<Vec2> frozen_at;
  std::size_t frozen = 0, walls = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!s.frozen()[i]) continue;
    ++frozen;
    walls += p.kind[i] == Kind::wall;
    CHECK((p.kind[i] == Kind::wall || p.kind[i] == Kind::dummy));
    CHECK(p.velocity[i].squaredNorm() == 0.0);
    const double x = p.position[i].x();
    CHECK((x < s.freezes_made().back().x0 || x > s.freezes_made().back().x1));
  }
  CHECK(frozen > 50);
  CHECK(walls > 0);
  CHECK(walls < frozen);  // the water far from the edge lies dormant
  CHECK(s.particle_steps() < static_cast<double>(p.size()) * s.steps());
  for (std::size_t i = 0; i < p.size(); ++i)
    if (s.frozen()[i]) frozen_at.push_back(p.position[i]);
  const Checkpoint k = s.checkpoint();
  for (int n = 0; n < 100; ++n) s.step();
  std::size_t m = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (s.frozen()[i] && m < frozen_at.size()) CHECK(p.position[i] == frozen_at[m++]);

  // Continued from the checkpoint: the same state, bit for bit, through the next freeze.
  Solver whole(c), resumed(c, k);
  while (whole.time() < c.t_end) whole.step();
  while (resumed.time() < c.t_end) resumed.step();
  CHECK(resumed.freezes_made().size() == whole.freezes_made().size());
  CHECK(resumed.particles().position == whole.particles().position);
  CHECK(resumed.particles().velocity == whole.particles().velocity);
  CHECK(resumed.particles().kind == whole.particles().kind);
  CHECK(resumed.frozen_volume() == whole.frozen_volume());

  // What a later end allows: not these freezes.
  Case later = c;
  later.t_end = 2.5;
  const Economy l = plan(later);
  for (const Economy::Freeze& f : e.freezes) CHECK(e.allows(f));
  CHECK_FALSE(l.allows(e.freezes.back()));
}

TEST_CASE("a run resumed to a later end is refused if the water it froze is needed", "[economy][checkpoint]") {
  // The whole tank is modelled (the reach covers it at t = 0), and the water
  // far from the gauge freezes after about 4.8 s.
  Case c = long_tank();
  c.l0 = 0.025;
  c.settle_time = 0;
  c.start = "lattice";
  c.t_end = 8.0;
  const Economy e = plan(c);
  REQUIRE_FALSE(e.trimmed);
  REQUIRE_FALSE(e.freezes.empty());
  Solver s(c);
  while (s.freezes_made().empty()) s.step();
  const Checkpoint k = s.checkpoint();
  CHECK_NOTHROW(Solver(c, k));
  Case later = c;
  later.t_end = 9.0;
  CHECK_THROWS_WITH(Solver(later, k), Catch::Contains("scene.freeze") && Catch::Contains("time.end = 9"));
}
