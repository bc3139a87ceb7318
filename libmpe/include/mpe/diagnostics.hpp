#pragma once
// Reductions over the particle state used by the acceptance tests and
// available to users: fluid motion, surface level and profile, bed pressure.
#include <vector>

#include "mpe/particles.hpp"

namespace mpe {

struct FluidMotion {
  double vrms = 0;  // root-mean-square fluid speed (m/s)
  double vmax = 0;  // largest fluid speed (m/s)
};
FluidMotion fluid_motion(const Particles& p);

// Mean height (m) of the free-surface fluid particles with x in [x0, x1];
// NaN when there are none.
double surface_level(const Particles& p, double x0, double x1);

// Mean pressure (Pa) of the first wall layer under the water (wall particles
// with -l0 < y < 0, the layer that represents the bed) with x in [x0, x1].
double bed_pressure(const Particles& p, double l0, double x0, double x1);

// Surface height in bins of width dx from x0 to x1: the highest free-surface
// fluid particle of each bin, NaN for an empty bin.
std::vector<double> surface_profile(const Particles& p, double x0, double x1, double dx);

}  // namespace mpe
