// Oscillating MSD: X(t) = X0 [sin(omega t + phi) - sin(phi)], so the body
// starts where it was built (X(0) = 0) and moves with u(0) = X0 omega cos(phi).
#include <cmath>
#include <numbers>

#include "mpe/registry.hpp"
#include "mpe/seabed_motion.hpp"

namespace mpe {
namespace {

class Oscillating final : public SeabedMotion {
 public:
  Oscillating(double X0, double omega, double phi) : X0_(X0), omega_(omega), phi_(phi) {}
  double displacement(double t) const override {
    return t <= 0 ? 0.0 : X0_ * (std::sin(omega_ * t + phi_) - std::sin(phi_));
  }
  double velocity(double t) const override {
    return t <= 0 ? 0.0 : X0_ * omega_ * std::cos(omega_ * t + phi_);
  }
  double acceleration(double t) const override {
    return t <= 0 ? 0.0 : -X0_ * omega_ * omega_ * std::sin(omega_ * t + phi_);
  }
  double peak_speed() const override { return std::abs(X0_ * omega_); }

 private:
  double X0_, omega_, phi_;
};

}  // namespace
}  // namespace mpe

MPE_PLUGIN(SeabedMotion, oscillating, "X = X0 [sin(omega t + phi) - sin(phi)]",
           {{"amplitude", "required", "X0 (m), 0..100"},
            {"period", "required unless omega", "T = 2 pi / omega (s), > 0"},
            {"omega", "required unless period", "angular frequency (rad/s), > 0"},
            {"phase", "0", "phi (rad)"}},
           [](const mpe::Params& p, const mpe::PluginContext&) {
             const double X0 = p.number("amplitude", 0, 100);
             if (p.has("period") == p.has("omega"))
               throw mpe::CaseError("'" + p.context() + "' needs exactly one of 'period' and 'omega'");
             const double omega = p.has("omega") ? p.number("omega", 1e-9, 1e6)
                                                 : 2 * std::numbers::pi / p.number("period", 1e-6, 1e9);
             return std::make_unique<mpe::Oscillating>(X0, omega, p.number("phase", 0.0, -1e3, 1e3));
           })
