// Stability where methods fail. A dam break onto a wall, coarse enough for
// CI: a column 0.1 m wide and 0.2 m high released in a tank 0.4 m long
// (Martin & Moyce's, Koshizuka & Oka's MPS test); the front strikes the far
// wall at about 0.2 s. The default is run through the impact beside the
// same scene with one part of the method switched off at a time: the
// stabilisers, the minimum-pressure gradient (the plain p_j - p_i) and the
// correction matrix. What each does is printed; the default must be the
// stable one.
#include <catch2/catch.hpp>

#include <omp.h>

#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>

#include "mpe/error.hpp"
#include "mpe/monitor.hpp"
#include "mpe/solver.hpp"

using namespace mpe;

namespace {

Case dam_break() {
  Case c;
  c.name = "dam_break";
  c.depth = 0.2;  // the column's height: sets c and the fill's pressure
  c.l0 = 0.005;
  // The front runs at about 2 sqrt(g h): c = 10 sqrt(g h) keeps its Mach
  // number near 0.2.
  c.sound_speed_factor = 10;
  c.settle_time = 0;  // no wall holds the column's right side: no relaxation
  c.fluid.push_back({0.0, 0.1, 0.0, 0.2});
  c.walls.push_back({-0.04, 0.44, -0.04, 0.0});  // bed
  c.walls.push_back({-0.04, 0.0, -0.04, 0.6});   // behind the column
  c.walls.push_back({0.4, 0.44, -0.04, 0.6});    // the wall the front strikes
  c.t_end = 0.3;
  return c;
}

struct Outcome {
  double time = 0;                // s reached
  std::optional<std::string> failure;
  double max_compression = 0;     // worst n / n0 - 1 over the run
  double min_pair_distance = 1;   // closest pair over the run (l0)
  double max_speed = 0;           // m/s
};

Outcome run(const Case& c) {
  Outcome o;
  Solver s(c);
  Monitor m(s, c.monitor);
  try {
    while (s.time() < c.t_end) {
      s.step();
      const Health& h = m.check(s);
      o.time = s.time();
      o.max_compression = std::max(o.max_compression, h.max_compression);
      o.min_pair_distance = std::min(o.min_pair_distance, h.min_pair_distance);
      o.max_speed = std::max(o.max_speed, h.max_speed);
      if ((o.failure = m.failure(s))) break;
    }
  } catch (const RunError& e) {
    o.failure = e.what();
  }
  return o;
}

}  // namespace

TEST_CASE("a dam break: the default holds through the impact, each part switched off fails",
          "[stability]") {
  omp_set_num_threads(1);
  const Case base = dam_break();
  const Outcome def = run(base);
  std::printf("dam break, default: to %.3f s, worst n/n0 - 1 %.3f, closest pair %.3f l0, vmax %.2f m/s%s\n",
              def.time, def.max_compression, def.min_pair_distance, def.max_speed,
              def.failure ? (", " + *def.failure).c_str() : "");
  INFO("default: " << def.failure.value_or("survived"));
  REQUIRE_FALSE(def.failure);
  // Measured, the worst of every step: 0.151 at the impact, closest pair
  // 0.082 l0 (the monitor stops a run at 0.3 and 0.02 l0).
  CHECK(def.max_compression < 0.2);
  CHECK(def.min_pair_distance > 0.05);

  Case no_stabiliser = base, plain_gradient = base, no_correction = base;
  no_stabiliser.stabilisers.clear();
  plain_gradient.min_pressure_weight = 0;
  no_correction.correction_matrix = false;
  for (const auto& [name, c] : {std::pair{"no stabiliser", no_stabiliser},
                                std::pair{"plain p_j - p_i", plain_gradient},
                                std::pair{"no correction matrix", no_correction}}) {
    const Outcome o = run(c);
    std::printf("dam break, %s: to %.3f s, worst n/n0 - 1 %.3f, closest pair %.3f l0, vmax %.2f m/s%s\n", name,
                o.time, o.max_compression, o.min_pair_distance, o.max_speed,
                o.failure ? (", " + *o.failure).c_str() : "");
    INFO(name << ": " << o.failure.value_or("survived"));
    // Measured: each fails at 0.19-0.23 s, compressed past the monitor's
    // 0.3 (the plain gradient at the left wall as the column slides down
    // it, the others where the front strikes the far wall).
    CHECK(o.failure);
    CHECK(o.time < def.time);
    CHECK(o.max_compression > def.max_compression);
  }
}
