#pragma once
// Wave gauges (method.md §9): the surface height at x_g, where the water's
// volume, smoothed by a kernel of a few spacings, falls to half (as a gauge
// of DualSPHysics reads its mass), found above the highest surface fluid
// particle on each side within 2 l0 and below any droplet or sheet too thin
// to fill the kernel to half (a splash reads as the water under it). A gauge
// that cannot read says so (no value), never invents one.
//
// The top particles' centres alone, plus the rest state's half spacing l0/2,
// read the crest of a solitary wave of 0.5 h 3 % low at l0 = h/20 (its rows
// are stretched to 1.8 l0 apart), and every elevation by about a fraction
// l0 / 2D of itself.
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "mpe/case.hpp"
#include "mpe/particles.hpp"

namespace mpe {

class WaveGauge {
 public:
  // offset: what this rule reads above the surface of water at rest (m), for
  // the case's numerics (Solver::gauge_offset()); it is subtracted. top: the
  // paper's rule instead, the top centres joined by a line, + l0/2 (no offset).
  WaveGauge(std::string name, double x, double l0, double offset = 0, bool top = false)
      : name_(std::move(name)), x_(x), l0_(l0), offset_(top ? 0 : offset), top_(top) {}
  // Height y (m) of the water's surface at x_g, or nothing. Not for two
  // threads at once on one gauge (it keeps a scratch list).
  std::optional<double> level(const Particles& p) const;
  // The same rule at each x (NaN: no reading), from one sort of the fluid
  // by x: a profile of thousands of points at the cost of a few gauges.
  static std::vector<double> levels(const Particles& p, std::span<const double> xs, double l0, double offset);
  // Sets the surface height y at which eta = 0.
  void set_reference(double y) { reference_ = y; }
  double reference() const { return reference_; }
  // eta = level - reference (m), or nothing.
  std::optional<double> elevation(const Particles& p) const {
    auto y = level(p);
    if (!y) return std::nullopt;
    return *y - reference_;
  }
  const std::string& name() const { return name_; }
  double x() const { return x_; }

 private:
  std::string name_;
  template <class Visit>  // Visit(f) calls f(i) for (at least) every particle within 2.6 l0 of x_g in x
  std::optional<double> level_of(const Particles& p, Visit each) const;
  double x_, l0_, offset_, reference_ = 0;
  bool top_;
  mutable std::vector<std::pair<Vec2, double>> near_;  // scratch: (position, volume) near x_g
};

// The case's gauges, reporting eta from the still-water level h, each by
// its spec's rule; offset as for WaveGauge.
std::vector<WaveGauge> make_gauges(const Case& c, double offset = 0);

// Event times on a grid k * interval (s): due once time has reached the next
// multiple; several multiples crossed in one step give one event. An
// interval <= 0 is never due.
struct Cadence {
  double interval;
  long next = 1;
  bool due(double t);
};

}  // namespace mpe
