#pragma once
// The stability monitor: after every step, a cheap look at the whole state
// (one pass over the particles) for what precedes a failure: non-finite
// values, fluid that left the domain, a number density far above n0 (a
// collapse of the packing), a pair of particles closing on each other. Its
// figures, with the water's energies and volume, are what diagnostics.csv
// records, so a run is seen to degrade before it fails.
#include <optional>
#include <string>
#include <vector>

#include "mpe/particles.hpp"

namespace mpe {

class Solver;

// Thresholds ([monitor] in a case file); a run stops when one is passed.
struct MonitorLimits {
  double max_compression = 0.3;     // n / n0 - 1 of a fluid particle (0.04 at the bed at k_c = 5)
  double min_pair_distance = 0.02;  // closest pair / l0 (0.13-0.25 at the worst of the Lee runs)
};

// Throws CaseError naming the limit out of its range.
void validate(const MonitorLimits& limits);

struct Health {
  // With check(s, true) only:
  double kinetic_energy = 0;    // J per m of width: sum 1/2 rho V v^2, fluid
  double potential_energy = 0;  // J/m: sum rho V g y, fluid
  double internal_energy = 0;   // J/m: sum rho V e(p), fluid, the EOS's elastic energy (operators.hpp)
  double volume = 0;            // m^2: sum V rho / rho(p), fluid (rho(p) from the EOS)
  double max_compression = 0;   // n / n0 - 1, fluid
  double min_pair_distance = 0; // closest pair at the step's r* / l0
  double max_speed = 0;         // m/s, fluid
  long outside = 0;             // fluid particles outside the domain
  long non_finite = 0;          // fluid particles with a non-finite position or velocity
  long surface = 0;             // free-surface fluid particles (with check(s, true) only)
  // The worst particle of each check (index into Particles), -1 if none.
  long compression_at = -1, pair_at = -1, outside_at = -1, non_finite_at = -1;
};

class Monitor {
 public:
  // The domain is the box of the solid particles at the start, open
  // upwards: fluid outside it has gone through a wall or the bed, or over
  // a wall and down outside it. Spray flung above the walls falls back (a
  // dam break's jet up the far wall throws single particles higher than
  // twice the column, README "Where the method holds"); a blow-up upwards
  // is caught by the step's jump check and the non-finite test.
  Monitor(const Solver& s, MonitorLimits limits);
  // The state after the last step; with `totals`, the energies, volume and
  // surface count too (for a diagnostics row; the checks alone are
  // comparisons, cheap enough for every step).
  const Health& check(const Solver& s, bool totals = false);
  // Why the state of the last check() breaks a limit, naming the step, the
  // time, the particle, its position and the cause; empty if it does not.
  std::optional<std::string> failure(const Solver& s) const;
  // The columns of diagnostics.csv (after t) and a row of them: the totals
  // of the last check(s, true), and the worst compression, closest pair,
  // largest speed and outside count of every check since the last row (a
  // spike between two frames is not missed).
  static const std::vector<std::string>& columns();
  std::vector<std::optional<double>> row();

 private:
  MonitorLimits limits_;
  double x0_, x1_, y0_;
  Health h_;
  Health worst_;  // since the last row()
  bool fresh_ = true;
};

}  // namespace mpe
