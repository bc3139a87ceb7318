// Still water must stay still: the acceptance of method.md §11 in the
// 0.5 m x 0.04 m tank at l0 = 0.002 m, with the default start and
// stabiliser, held to the accuracy issue's targets.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include "mpe/case.hpp"
#include "mpe/diagnostics.hpp"
#include "mpe/gauge.hpp"
#include "mpe/solver.hpp"

using namespace mpe;

TEST_CASE("still water stays still for 2 s (default stabiliser)", "[physics][still]") {
  Case c;
  c.depth = 0.04;
  c.l0 = 0.002;
  c.add_tank(0.0, 0.5, 0.08);
  for (double x : {0.05, 0.25, 0.45}) c.gauges.push_back({"x" + std::to_string(x), x});
  Solver s(c);
  REQUIRE(s.counts().fluid == 5000);
  const auto gauges = make_gauges(c, s.gauge_offset());
  const double sgh = std::sqrt(c.g * c.depth), l0 = c.l0;
  double vrms = 0, vmax = 0, eta = 0;
  auto sample = [&] {
    const auto m = fluid_motion(s.particles());
    vrms = std::max(vrms, m.vrms);
    vmax = std::max(vmax, m.vmax);
    for (const auto& g : gauges) {
      const auto e = g.elevation(s.particles());
      REQUIRE(e);
      eta = std::max(eta, std::abs(*e));
    }
  };
  Cadence every{0.05};
  sample();
  while (s.time() < 2.0 - 1e-9) {
    s.step();
    if (every.due(s.time())) sample();
  }
  const double p_bed = bed_pressure(s.particles(), l0, 0.1, 0.4) / (c.rho * c.g * c.depth);
  std::printf("still water over 2 s: vrms %.5f, vmax %.5f sqrt(gh); max |eta| %.4f l0; "
              "bed pressure %.4f rho g h at 2 s\n",
              vrms / sgh, vmax / sgh, eta / l0, p_bed);
  CHECK(vrms <= 0.002 * sgh);
  CHECK(vmax <= 0.01 * sgh);  // measured 0.0099 (0.0088 with the artificial viscosity's walls at rest)
  CHECK(eta <= 0.05 * l0);
  // The first wall layer carries the weight of the weakly compressible
  // column: rho g h and 1-2 % more (the rest-state test checks it to 1.5 %).
  CHECK(p_bed >= 1.0);
  CHECK(p_bed <= 1.03);
}

// A stabiliser of zero strength changes nothing, so the solver leaves it out
// and spends no pass on it (issue 12: no pass whose strength is zero). The
// run is the same bit for bit as one without it; the same set at a small
// strength moves the water (the comparison can fail).
TEST_CASE("stabilisers of zero strength are left out, and the run is the same", "[economy][stabiliser]") {
  auto run = [](const std::string& strength) {
    Case c;
    c.depth = 0.02;
    c.l0 = 0.002;
    c.start = "lattice";  // unrelaxed: the water moves from the first step
    c.settle_time = 0;
    c.add_tank(0.0, 0.1, 0.04);
    c.stabilisers.clear();
    if (!strength.empty())
      for (const auto& [type, key] : {std::pair{"filtered_viscosity", "coefficient"}, {"artificial_viscosity", "alpha"},
                                      {"bulk_viscosity", "coefficient"}, {"shifting", "coefficient"}}) {
        Params p("stabiliser");
        p.set(key, std::stod(strength));
        c.stabilisers.push_back({type, p});
      }
    Solver s(c);
    for (int k = 0; k < 100; ++k) s.step();
    return std::pair{s.stabiliser_count(), s.particles().position};
  };
  const auto [none_count, none] = run("");
  const auto [zero_count, zero] = run("0");
  const auto [some_count, some] = run("0.01");
  CHECK(none_count == 0);
  CHECK(zero_count == 0);
  CHECK(some_count == 4);
  CHECK(zero == none);
  CHECK(some != none);
}
