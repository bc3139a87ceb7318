// Water that nothing forces stays at rest, at its depth (the accuracy issue's
// rest state): a flat tank (the shipped still-water tank of method.md §11,
// cases/still_water.toml, and a shallower one), a stationary rigid
// semi-ellipse and a stationary deforming Gaussian, each at two depths, held
// for 2 s with the defaults.
// Gauges read eta from the still-water level h (no reading of their own at
// t = 0 is subtracted), so an offset of the start shows as well as a drift.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "mpe/case.hpp"
#include "mpe/case_file.hpp"
#include "mpe/diagnostics.hpp"
#include "mpe/gauge.hpp"
#include "mpe/solver.hpp"

using namespace mpe;

namespace {

struct Rest {
  double eta = 0;         // largest |eta| over the gauges and the run (m)
  double vrms = 0, vmax = 0;  // largest over the run (m/s)
  double bed = 0;         // largest |p_bed / p_hydrostatic - 1| over the run, flat bed away from bodies
};

// The pressure of weakly compressible water at rest at depth d below the
// surface: dp/dy = -rho(p) g with the Tait density rho (1 + gamma p /
// (rho c^2))^(1/gamma) (2 % above rho g d at the bed for c = 5 sqrt(g h)).
double hydrostatic_pressure(const Case& c, double sound_speed, double d) {
  double p = 0;
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    const double rho = c.rho * std::pow(1 + c.gamma * p / (c.rho * sound_speed * sound_speed), 1 / c.gamma);
    p += rho * c.g * d / n;
  }
  return p;
}

// Mean pressure of the bed's first layer of particles (wall, or a deforming
// bed's own) with x in [x0, x1], half a spacing under the bed's surface f(x),
// against the pressure the bed carries there, hydrostatic(h - f(x)).
template <class F, class H>
double bed_layer_pressure(const Particles& p, double l0, double x0, double x1, F f, H hydrostatic) {
  double sum = 0, expected = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec2& r = p.position[i];
    if ((p.kind[i] == Kind::wall || p.kind[i] == Kind::msd) && r.x() >= x0 && r.x() <= x1 &&
        std::abs(r.y() - f(r.x()) + 0.5 * l0) < 0.25 * l0)
      sum += p.pressure[i], expected += hydrostatic(f(r.x()));
  }
  return sum / expected;
}

// The scene of hold() below.
Case rest_case(const std::string& scene, double depth, double length) {
  Case c;
  c.depth = depth;
  c.l0 = 0.002;
  // The Gaussian widens with depth: at h = 0.05 m a 0.3 m tank would cut it
  // 0.36 l0 high at the walls, which the scene refuses (scene.cpp).
  if (scene == "gauss") length = std::max(length, 8.4 * depth);
  c.add_tank(0.0, length, 2 * depth);
  if (scene != "flat") {
    BodySpec b;
    b.x_center = 0.5 * length;
    if (scene == "ellipse") {
      b.shape = {"semi_ellipse", Params("body.0.shape").set("length", 2.5 * depth).set("height", 0.25 * depth)};
    } else {
      b.mode = "deforming";
      b.shape = {"gaussian", Params("body.0.shape").set("amplitude", 0.2 * depth).set("beta", 7.3 * 0.04 / (depth * depth))};
      // (the shape of the Michele et al. case, h = 0.2 m, scaled to this depth)
    }
    b.motion = {"instantaneous", Params("body.0.motion").set("speed", 0.0)};
    c.bodies.push_back(b);
  }
  for (double f : {0.1, 0.3, 0.45, 0.5, 0.55, 0.7, 0.9})
    c.gauges.push_back({"x" + std::to_string(f), f * length});  // names are unique (Case::validate)
  return c;
}

// The relaxation's progress polls (one every 32 steps): how many steps it took.
RelaxationPoll counting(int& polls) {
  return [&polls](double, double) { return ++polls, true; };
}

Rest hold(const std::string& scene, double depth, double length = 0.3, double settle_courant = Case{}.settle_courant,
          int* polls = nullptr) {
  Case c = rest_case(scene, depth, length);
  length = c.fluid.front().x1;  // the tank from x = 0, widened for the Gaussian
  c.settle_courant = settle_courant;
  if (polls) c.settle_cache = false;  // relaxed here, not read back
  Solver s(c, polls ? counting(*polls) : RelaxationPoll{});
  const auto gauges = make_gauges(c, s.gauge_offset());
  // The pressure the bed carries, that of the depth over it (the layer stands
  // for the bed's surface, as the extrapolated wall pressure of method.md §8 reads it).
  auto p_hydro = [&](double f) { return hydrostatic_pressure(c, s.context().sound_speed, depth - f); };
  const double A = 0.2 * depth, beta = 7.3 * 0.04 / (depth * depth);
  auto bed = [&](double x) {
    const double d = x - 0.5 * length;
    return scene == "gauss" ? A * std::exp(-beta * d * d) : 0.0;
  };
  Rest r;
  auto sample = [&] {
    for (const auto& g : gauges) {
      const auto e = g.elevation(s.particles());
      REQUIRE(e);  // at rest every gauge reads
      r.eta = std::max(r.eta, std::abs(*e));
    }
    const auto m = fluid_motion(s.particles());
    r.vrms = std::max(r.vrms, m.vrms);
    r.vmax = std::max(r.vmax, m.vmax);
    // The bed under the water clear of the body and of the end walls.
    for (auto [x0, x1] : {std::pair{0.05 * length, 0.3 * length}, std::pair{0.7 * length, 0.95 * length}})
      r.bed = std::max(r.bed, std::abs(bed_layer_pressure(s.particles(), c.l0, x0, x1, bed, p_hydro) - 1));
  };
  sample();
  while (s.time() < 2.0 - 1e-9) {
    s.step();
    if (s.steps() % 200 == 0) sample();
  }
  const double sgh = std::sqrt(c.g * depth);
  std::printf("rest, %s at h = %.3f m (l0 = h/%.0f): max |eta| %.3f l0, vrms %.4f, vmax %.4f sqrt(gh), "
              "bed pressure within %.2f %% of hydrostatic\n",
              scene.c_str(), depth, depth / c.l0, r.eta / c.l0,
              r.vrms / sgh, r.vmax / sgh, 100 * r.bed);
  r.eta /= c.l0;
  r.vrms /= sgh;
  r.vmax /= sgh;
  return r;
}

}  // namespace

// The targets: every gauge within 0.05 l0 of h, vrms <= 0.002 and
// vmax <= 0.01 sqrt(gh), bed pressure within 1 % of hydrostatic (that of
// the weakly compressible column, 2 % above rho g h at k_c = 5), after the
// default relaxation (20 sqrt(h / g), damped at sqrt(h / g), at c dt / l0 =
// 0.5 but its last 3 damping times). Measured at h = 0.03 / 0.05 m, with
// the former acoustic relaxation (10 h / c damped at 0.3 h / c) in brackets:
//   flat tank:   |eta| 0.006 l0 at 0.03 m (0.016 / 0.020), vrms 0.0001,
//                vmax 0.0010 (0.0132 / 0.0086), bed 0.69 %; the shipped
//                tank (h = 0.04 m, 0.5 m long), which replaced the 0.05 m
//                one: 0.009 l0, 0.0001, 0.0007, 0.52 %;
//   semi-ellipse: 0.023 / 0.041 l0 (0.068 / 0.068), vrms 0.0006 / 0.0009,
//                vmax 0.0034 / 0.0046 (0.0197 / 0.0109), bed 0.77 / 0.47 %;
//   Gaussian:    0.038 / 0.029 l0 (0.039 / 0.061), vrms 0.0008 / 0.0006
//                (0.0022 / 0.0014), vmax 0.0031 / 0.0048 (0.0166 / 0.0095),
//                bed 0.73 / 0.44 %.
// Over a body the fill's rows change count from column to column, and that
// dislocation rings gravity modes the acoustic relaxation left to the run.
static void check_targets(const Rest& r) {
  CHECK(r.eta <= 0.05);
  CHECK(r.vrms <= 0.002);
  CHECK(r.vmax <= 0.01);
  CHECK(r.bed <= 0.01);
}

TEST_CASE("a flat tank stays at rest at its depth", "[physics][rest][still]") {
  // The shipped tank, 0.5 m x 0.04 m (5000 fluid particles), then 0.3 m x 0.03 m.
  const Case shipped = load_case(std::string(MPE_SOURCE_DIR) + "/cases/still_water.toml");
  REQUIRE(shipped.l0 == 0.002);  // hold's spacing
  REQUIRE(shipped.fluid.size() == 1);
  REQUIRE(shipped.fluid.front().x0 == 0.0);
  check_targets(hold("flat", shipped.depth, shipped.fluid.front().x1));
  check_targets(hold("flat", 0.03));
}

TEST_CASE("water over a stationary rigid semi-ellipse stays at rest", "[physics][rest]") {
  for (double depth : {0.03, 0.05}) check_targets(hold("ellipse", depth));
}

TEST_CASE("water over a stationary deforming Gaussian stays at rest", "[physics][rest]") {
  for (double depth : {0.03, 0.05}) check_targets(hold("gauss", depth));
}

// scene.settle_courant: the relaxation at c dt / l0 = 0.5 (the default) but
// its last 3 damping times (the run's 0.3) takes (17 * 0.3 / 0.5 + 3) / 20 =
// 0.66 of the steps of one at the run's step throughout (settle_courant = 0,
// measured 104 polls against 157), and leaves the water as much at rest
// (the flat tank at 0.03 m above, against the run's step here: |eta| 0.006
// l0, vmax 0.0010 sqrt(gh), bed 0.69 % against 0.006 l0, 0.0010, 0.71 %).
TEST_CASE("a relaxation at a larger step takes a third fewer steps and leaves the water as much at rest",
          "[physics][rest]") {
  int run_step = 0, larger = 0;
  {
    Case c = rest_case("flat", 0.03, 0.3);
    c.settle_cache = false;
    Solver s(c, counting(larger));
  }
  check_targets(hold("flat", 0.03, 0.3, 0.0, &run_step));
  std::printf("relaxation polls: %d at settle_courant = 0.5, %d at the run's step\n", larger, run_step);
  CHECK(larger == Approx(0.66 * run_step).epsilon(0.05));
}
