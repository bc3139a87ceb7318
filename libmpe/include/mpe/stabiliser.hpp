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
  // True if add_acceleration reads the fluid velocity gradient: the solver
  // then computes it in its own viscosity pass (Configuration::velocity_gradient).
  virtual bool uses_velocity_gradient() const { return false; }
  // After the corrector (step 5): displace fluid particles (m) to keep the
  // distribution regular. free_surface flags are those of the corrector.
  virtual void shift(const Configuration&, std::span<const Vec2> /*velocity*/,
                     std::span<const std::uint8_t> /*free_surface*/, double /*dt*/,
                     std::span<Vec2> /*displacement*/) const {}
  virtual bool shifts() const { return false; }
  // After the corrector (step 5), at r^{k+1}: a change dv (m/s) of the
  // velocity of fluid particles; the solver adds dv to v^{k+1} and dt dv to
  // r^{k+1}, as if the corrector had applied it.
  virtual void correct_velocity(const Configuration&, std::span<const Vec2> /*velocity*/, double /*dt*/,
                                std::span<Vec2> /*dv*/) const {}
  virtual bool corrects_velocity() const { return false; }
  // Step 3: the number density that enters the EOS. A stabiliser that evolves
  // it (continuity plus diffusion) updates n in place: on entry n holds the
  // value of the previous step, the configuration is r* with velocity v*.
  // Otherwise the EOS uses the summation n* of method.md §1.
  virtual bool evolves_number_density() const { return false; }
  // Step 3, after the EOS and the surface test, at r* with velocity v*: add
  // to the pressure of fluid particles (Pa) a viscous pressure that the
  // corrector's gradient then applies.
  virtual void add_pressure(const Configuration&, std::span<const Vec2> /*v_star*/,
                            std::span<double> /*pressure*/) const {}
  virtual void evolve_number_density(const Configuration&, std::span<const Vec2> /*v_star*/,
                                     double /*dt*/, std::span<double> /*n*/) const {}
};

}  // namespace mpe
