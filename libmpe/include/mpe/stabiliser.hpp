#pragma once
// Stabilisation of the explicit scheme (method.md §5, §11): artificial
// viscosity, particle shifting, and whatever else is worth comparing.
// A case may combine several; each hooks into the step where it acts.
#include <span>

#include "mpe/free_surface.hpp"

namespace mpe {

class Stabiliser {
 public:
  static constexpr const char* concept_name = "stabiliser";
  virtual ~Stabiliser() = default;
  // Predictor (step 1 of method.md §7), at r^k: add an acceleration (m/s^2)
  // to accel[i] for fluid particles. velocity holds v^k (walls: prescribed).
  virtual void add_acceleration(const Configuration&, std::span<const Vec2> /*velocity*/,
                                std::span<Vec2> /*accel*/) const {}
  // After the corrector (step 5): displace fluid particles (m) to keep the
  // distribution regular. free_surface flags are those of the corrector.
  virtual void shift(const Configuration&, std::span<const Vec2> /*velocity*/,
                     std::span<const std::uint8_t> /*free_surface*/, double /*dt*/,
                     std::span<Vec2> /*displacement*/) const {}
  virtual bool shifts() const { return false; }
};

}  // namespace mpe
