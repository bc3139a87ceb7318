// Still water and the stabilisers' passes: a stabiliser of zero strength
// costs nothing. (Still water staying still, the acceptance of method.md
// §11 in the shipped 0.5 m x 0.04 m tank, is test_rest_state.cpp's flat tank.)
#include <catch2/catch.hpp>

#include <string>
#include <utility>

#include "mpe/case.hpp"
#include "mpe/solver.hpp"

using namespace mpe;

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
