#pragma once
// Stabilisation of the explicit scheme (method.md §5, §11): artificial
// viscosity, particle shifting, and whatever else is worth comparing.
// A case may combine several; each hooks into the step where it acts.
#include <algorithm>
#include <array>
#include <optional>
#include <span>

#include "mpe/free_surface.hpp"

namespace mpe {

// A pairwise viscosity over the pairs at r^k (method.md §5):
//   a_i = (coefficient / n0) sum_j [(v_ji . r_ji) / ((r^2 + eps) r^2)] r_ji w(r)
// over the pairs whose j is of a kind `with` admits, approaching pairs only
// (v_ji . r_ji < 0) unless all_pairs. A stabiliser that is one lets the
// solver add it in its own viscosity pass (Stabiliser::pair_viscosity)
// instead of reading every pair once more.
struct PairViscosity {
  double coefficient = 0;  // m^2/s: alpha c r_e for the artificial viscosity
  double eps = 0;          // m^2
  bool all_pairs = false;
  std::array<bool, 4> with{};  // by Kind
  // The pair's term of the sum, before the coefficient, is factor * r_ji:
  // vr = v_ji . r_ji, w_q = w / (r^2 (r^2 + eps)).
  double factor(double vr, double w_q) const { return (all_pairs ? vr : std::min(vr, 0.0)) * w_q; }  // no branch
};

class Stabiliser {
 public:
  static constexpr const char* concept_name = "stabiliser";
  virtual ~Stabiliser() = default;
  // True when its strength is zero, so that it changes nothing: the solver
  // then leaves it out, and no pass is spent on it.
  virtual bool inert() const { return false; }
  // Predictor (step 1 of method.md §7), at r^k: add an acceleration (m/s^2)
  // to accel[i] for fluid particles. velocity holds v^k (walls: prescribed).
  virtual void add_acceleration(const Configuration&, std::span<const Vec2> /*velocity*/,
                                std::span<Vec2> /*accel*/) const {}
  // True if add_acceleration reads the fluid velocity gradient: the solver
  // then computes it in its own viscosity pass (Configuration::velocity_gradient).
  virtual bool uses_velocity_gradient() const { return false; }
  // A stabiliser whose predictor term is a PairViscosity returns it: the
  // solver then evaluates it in its viscosity pass and does not call
  // add_acceleration.
  virtual std::optional<PairViscosity> pair_viscosity() const { return std::nullopt; }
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
