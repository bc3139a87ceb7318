#pragma once
#include <vector>

// Horizontal motion of a seabed deformation body: X(t), u(t) = X'(t), a(t) = X''(t).
// The body starts at rest at X = 0; t <= 0 means before the motion starts.
namespace mpe {

class SeabedMotion {
 public:
  static constexpr const char* concept_name = "seabed motion";
  virtual ~SeabedMotion() = default;
  virtual double displacement(double t) const = 0;  // m
  virtual double velocity(double t) const = 0;      // m/s
  virtual double acceleration(double t) const = 0;  // m/s^2 (0 where it is a Dirac impulse)
  // Peak |u| over the motion (m/s); sets the characteristic speed (method.md §3).
  virtual double peak_speed() const = 0;
  // Times t > 0 (s) where u(t) jumps or has a kink; the motion is smooth between
  // them. Quadratures over the motion (the linear theory) put panel edges here.
  virtual std::vector<double> breaks() const { return {}; }
};

}  // namespace mpe
