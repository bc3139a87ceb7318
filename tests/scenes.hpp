#pragma once
// Scenes shared by the C++ tests.
#include "mpe/case.hpp"

namespace mpe::test {

// A flat tank 0.04 m deep at l0 = 0.002 m, started from the lattice itself.
inline Case tank(double re_over_l0 = 3.1, const char* lattice = "staggered", double length = 0.1) {
  Case c;
  c.lattice = lattice;
  c.depth = 0.04;
  c.l0 = 0.002;
  c.re_over_l0 = re_over_l0;
  c.start = "lattice";
  c.settle_time = 0;  // the initial lattice itself
  c.add_tank(0.0, length, 0.06);
  return c;
}

// Lee's semi-elliptical bump, started at once at `speed` (m/s).
inline void add_bump(Case& c, double x_center, double speed) {
  BodySpec b;
  b.x_center = x_center;
  b.shape = {"semi_ellipse", Params("body.0.shape").set("length", 0.049).set("height", 0.0065)};
  b.motion = {"instantaneous", Params("body.0.motion").set("speed", speed)};
  c.bodies.push_back(b);
}

}  // namespace mpe::test
