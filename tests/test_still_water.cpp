// Still water must stay still: the acceptance of method.md §11 in the
// 0.5 m x 0.04 m tank at l0 = 0.002 m, with the default stabilisation.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>

#include "mpe/case.hpp"
#include "mpe/diagnostics.hpp"
#include "mpe/solver.hpp"

using namespace mpe;

TEST_CASE("still water stays still for 2 s (default stabiliser)", "[physics][still]") {
  Case c;
  c.depth = 0.04;
  c.l0 = 0.002;
  c.add_tank(0.0, 0.5, 0.08);
  Solver s(c);
  REQUIRE(s.counts().fluid == 5000);
  const double sgh = std::sqrt(c.g * c.depth), l0 = c.l0;
  // Away from the end walls, where the corners disturb the surface.
  auto level = [&] { return surface_level(s.particles(), 0.1, 0.4); };
  auto bed = [&] { return bed_pressure(s.particles(), l0, 0.1, 0.4); };
  std::vector<double> levels;
  while (s.time() < 2.0 - 1e-9) {
    s.step();
    if (s.time() > 0.5 && s.steps() % 500 == 0) levels.push_back(level());
  }
  double settled = 0;
  for (double y : levels) settled += y;
  settled /= levels.size();
  const auto m = fluid_motion(s.particles());
  const double p_bed = bed() / (c.rho * c.g * c.depth);
  std::printf("still water at 2 s: vrms %.5f, vmax %.5f sqrt(gh); level - settled %+.4f l0; "
              "bed pressure %.4f rho g h\n",
              m.vrms / sgh, m.vmax / sgh, (level() - settled) / l0, p_bed);
  CHECK(m.vrms <= 0.01 * sgh);
  CHECK(m.vmax <= 0.05 * sgh);
  // The level does not drift or slosh once settled.
  for (double y : levels) CHECK(std::abs(y - settled) <= 0.1 * l0);
  CHECK(std::abs(level() - settled) <= 0.1 * l0);
  // The first wall layer carries the weight of the column, rho g h.
  CHECK(std::abs(p_bed - 1.0) <= 0.02);
}
