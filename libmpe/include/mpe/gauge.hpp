#pragma once
// Wave gauges (method.md §9): elevation at x_g from the highest surface fluid
// particle on each side within 2 l0, interpolated linearly. A gauge that
// cannot read says so (no value), never invents one.
#include <optional>
#include <string>
#include <vector>

#include "mpe/case.hpp"
#include "mpe/particles.hpp"

namespace mpe {

class WaveGauge {
 public:
  WaveGauge(std::string name, double x, double l0) : name_(std::move(name)), x_(x), l0_(l0) {}
  // Surface height y (m) at x_g, or nothing.
  std::optional<double> level(const Particles& p) const;
  // Sets the height y (of particle centres) at which eta = 0.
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
  double x_, l0_, reference_ = 0;
};

// The case's gauges, reporting eta from the still-water level h: a surface
// particle stands for the water up to half a spacing above its centre (as
// the bed's top row lies half a spacing below y = 0), so eta = y + l0/2 - h
// with y the interpolated height of the surface particles' centres. The
// start is filled and relaxed so that y = h - l0/2 at rest.
std::vector<WaveGauge> make_gauges(const Case& c);

// Event times on a grid k * interval (s): due once time has reached the next
// multiple; several multiples crossed in one step give one event. An
// interval <= 0 is never due.
struct Cadence {
  double interval;
  long next = 1;
  bool due(double t);
};

}  // namespace mpe
