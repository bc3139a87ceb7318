// Still water must stay still: the acceptance of method.md §11 in the
// 0.5 m x 0.04 m tank at l0 = 0.002 m, with the default start and
// stabiliser, held to the accuracy issue's targets.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <string>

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
