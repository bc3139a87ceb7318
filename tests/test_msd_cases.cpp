// Plug-in MSD cases compared with each other, and the upstream soliton of the
// Lee et al. sliding bump at Fr = 1.01.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "mpe/case.hpp"
#include "mpe/diagnostics.hpp"
#include "mpe/gauge.hpp"
#include "mpe/solver.hpp"

using namespace mpe;

namespace {

// A short tank with a semi-elliptical bump 4 l0 tall, coarse enough for seconds.
Case bump_tank(double length, double x_center, const std::string& motion, Params motion_params) {
  Case c;
  c.depth = 0.04;
  c.l0 = 0.004;
  c.add_tank(0.0, length, 0.08);
  BodySpec b;
  b.x_center = x_center;
  b.shape = {"semi_ellipse", Params("body.0.shape").set("length", 0.1).set("height", 0.016)};
  b.motion = {motion, std::move(motion_params)};
  c.bodies.push_back(b);
  return c;
}

}  // namespace

TEST_CASE("with U = 0 every motion gives the same still water", "[physics][msd]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "mpe_test_still_motions";
  fs::create_directories(dir);
  std::ofstream(dir / "zero.csv") << "t,X\n0,0\n1,0\n2,0\n";
  Params tab("body.0.motion");
  tab.set("file", (dir / "zero.csv").string());
  const std::vector<std::pair<std::string, Params>> motions{
      {"instantaneous", Params("body.0.motion").set("speed", 0.0)},
      {"translating", Params("body.0.motion").set("speed", 0.0).set("acceleration", 1.0)},
      {"oscillating", Params("body.0.motion").set("amplitude", 0.0).set("period", 1.0)},
      {"tabulated", tab}};
  std::vector<Vec2> reference;
  for (const auto& [name, params] : motions) {
    Case c = bump_tank(0.4, 0.2, name, params);
    Solver s(c);
    REQUIRE(s.counts().msd > 0);
    while (s.time() < 1.0 - 1e-9) s.step();
    const auto m = fluid_motion(s.particles());
    const double sgh = std::sqrt(c.g * c.depth);
    INFO(name << ": vrms " << m.vrms / sgh << " vmax " << m.vmax / sgh << " sqrt(gh)");
    // At l0 = h/10 and 1 s the start-up noise has not decayed to the level of the
    // still-water acceptance (h/20, 2 s, test above); this bounds it at 3x.
    CHECK(m.vrms <= 0.03 * sgh);
    CHECK(m.vmax <= 0.15 * sgh);
    // A motion that does not move leaves exactly the same state.
    if (reference.empty())
      reference = s.particles().position;
    else
      CHECK(s.particles().position == reference);
  }
}

TEST_CASE("instantaneous and ramped translating MSDs make the same waves once cruising",
          "[physics][msd]") {
  const double U = 0.5, a = 20.0;  // ramp lasts U/a = 0.025 s, lags U/(2a) in time
  const double gauge_x = 1.1;      // 0.6 m ahead of the start, reached by the bump at ~1.2 s
  auto run = [&](const std::string& motion, Params p, double lag) {
    Case c = bump_tank(2.0, 0.5, motion, std::move(p));
    Solver s(c);
    WaveGauge g("ahead", gauge_x, c.l0);
    g.set_reference(*g.level(s.particles()));
    std::vector<double> eta;  // sampled every 0.01 s of the cruise clock t - lag
    double next = 0.3 + lag;
    while (s.time() < 1.0 + lag) {
      s.step();
      if (s.time() >= next) {
        auto e = g.elevation(s.particles());
        eta.push_back(e ? *e : std::nan(""));
        next += 0.01;
      }
    }
    return eta;
  };
  const auto inst = run("instantaneous", Params("body.0.motion").set("speed", U), 0.0);
  const auto ramp = run("translating", Params("body.0.motion").set("speed", U).set("acceleration", a),
                        U / (2 * a));
  REQUIRE(inst.size() == ramp.size());
  double diff = 0, signal = 0, peak = 0;
  int n = 0;
  for (std::size_t k = 0; k < inst.size(); ++k) {
    if (std::isnan(inst[k]) || std::isnan(ramp[k])) continue;
    diff += (inst[k] - ramp[k]) * (inst[k] - ramp[k]);
    signal += inst[k] * inst[k];
    peak = std::max(peak, std::abs(inst[k]));
    ++n;
  }
  REQUIRE(n > 0.9 * inst.size());
  diff = std::sqrt(diff / n);
  signal = std::sqrt(signal / n);
  std::printf("inst vs ramp at x = %.2f m: rms signal %.3g h, rms difference %.3g h, peak %.3g h\n",
              gauge_x, signal / 0.04, diff / 0.04, peak / 0.04);
  CHECK(peak >= 0.05 * 0.04);     // there is a wave to compare
  CHECK(diff <= 0.1 * signal);    // and both starts give it (measured 0.05)
}

TEST_CASE("Lee Fr = 1.01: an elevation wave leads the bump and outruns it", "[physics][lee]") {
  // Paper resolution (l0 = 0.002 m, bump 3.25 l0 tall), flume cut to 1.8 m,
  // 0.2 m of it behind the bump: a wave reflected there never catches up.
  // The crest keeps pace with the bump until about 0.8 s (0.6-1.0 s: 0.633
  // m/s, the bump's speed), then draws ahead (0.8-1.4 s: 0.652 m/s, 0.276 h).
  Case c;
  c.depth = 0.04;
  c.l0 = 0.002;
  c.add_tank(0.0, 1.8, 0.08);
  const double U = 1.01 * std::sqrt(c.g * c.depth), x0 = 0.2;
  BodySpec b;
  b.x_center = x0;
  b.shape = {"semi_ellipse", Params("body.0.shape").set("length", 0.049).set("height", 0.0065)};
  b.motion = {"instantaneous", Params("body.0.motion").set("speed", U)};
  c.bodies.push_back(b);
  // The wave is this test's, not the rest state: relaxed acoustically (10 h / c
  // damped at 0.3 h / c, c = 5 U), a tenth of the default's cost.
  c.settle_time = 10 * c.depth / (5 * U);
  c.settle_damping = 0.3 * c.depth / (5 * U);
  Solver s(c);
  const double level0 = surface_level(s.particles(), 0.1, 1.9);
  // Position and height of the highest crest ahead of the bump.
  auto crest = [&] {
    const double xb = x0 + U * s.time() + 0.0245, dx = 2 * c.l0;
    const auto y = surface_profile(s.particles(), xb, xb + 0.4, dx);
    std::size_t best = 0;
    for (std::size_t k = 0; k < y.size(); ++k)
      if (!std::isnan(y[k]) && (std::isnan(y[best]) || y[k] > y[best])) best = k;
    return std::pair{xb + (best + 0.5) * dx, y[best] - level0};
  };
  while (s.time() < 0.8) s.step();
  const auto [x1, a1] = crest();
  const double t1 = s.time();
  while (s.time() < 1.4) s.step();
  const auto [x2, a2] = crest();
  const double t2 = s.time();
  const double speed = (x2 - x1) / (t2 - t1);
  std::printf("Lee Fr=1.01: crest %.4f h at %.3f m (t %.2f), %.4f h at %.3f m (t %.2f); "
              "crest speed %.4f, bump %.4f m/s\n",
              a1 / c.depth, x1, t1, a2 / c.depth, x2, t2, speed, U);
  CHECK(a2 >= 0.05 * c.depth);          // a real elevation, not noise
  CHECK(x2 > x0 + U * t2 + 0.0245);     // ahead of the bump
  CHECK(speed > U);                     // and moving away from it
}

TEST_CASE("the artificial viscosity gives the same in the solver's viscosity pass as in its own",
          "[physics][msd]") {
  // The first artificial viscosity of a case is added in the solver's
  // viscosity pass (Stabiliser::pair_viscosity), a second one in a pass of
  // its own; the term is linear in alpha, so two of 0.02 must make the
  // same flow as one of 0.04, up to rounding. Every wall mode, over a bump
  // that moves (msd pairs) in a tank with walls (wall and dummy pairs).
  for (const char* walls : {"fixed", "slip", "noslip"}) {
    auto run = [&](std::vector<double> alphas) {
      Case c = bump_tank(0.4, 0.15, "instantaneous", Params("body.0.motion").set("speed", 0.4));
      c.settle_time = 0;
      c.t_end = 0.1;  // 60 steps; the bump reaches the wall at 0.5 s
      c.stabilisers = {{"filtered_viscosity", Params("stabiliser.0")}};
      for (double a : alphas)
        c.stabilisers.push_back({"artificial_viscosity", Params("stabiliser.1").set("alpha", a).set("walls", walls)});
      Solver s(c);
      for (int k = 0; k < 60; ++k) s.step();
      return s.particles().position;
    };
    const auto fused = run({0.04}), split = run({0.02, 0.02}), plain = run({0.02});
    double diff = 0, effect = 0;
    for (std::size_t i = 0; i < fused.size(); ++i) {
      diff = std::max(diff, (fused[i] - split[i]).norm());
      effect = std::max(effect, (fused[i] - plain[i]).norm());
    }
    INFO("walls = " << walls << ": fused against split " << diff << " m, alpha 0.04 against 0.02 " << effect << " m");
    CHECK(diff < 1e-12);
    CHECK(effect > 1e3 * diff);  // the viscosity did act
  }
}
