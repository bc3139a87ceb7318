// Instantaneously accelerated MSD: u(t) = U H(t), X = U t; optional stop after
// a travel distance (an instantaneous stop too).
#include <algorithm>
#include <cmath>
#include <limits>

#include "mpe/registry.hpp"
#include "mpe/seabed_motion.hpp"

namespace mpe {
namespace {

class Instantaneous final : public SeabedMotion {
 public:
  Instantaneous(double U, double distance) : U_(U), distance_(distance) {}
  double displacement(double t) const override {
    if (t <= 0) return 0.0;
    const double x = U_ * t;
    return std::abs(x) < distance_ ? x : std::copysign(distance_, U_);
  }
  double velocity(double t) const override {
    return (t > 0 && std::abs(U_ * t) < distance_) ? U_ : 0.0;
  }
  double acceleration(double) const override { return 0.0; }  // Dirac impulses at start and stop
  double peak_speed() const override { return std::abs(U_); }
  std::vector<double> breaks() const override {
    if (!std::isfinite(distance_) || U_ == 0) return {};
    return {distance_ / std::abs(U_)};  // the stop
  }

 private:
  double U_, distance_;
};

}  // namespace
}  // namespace mpe

MPE_PLUGIN(SeabedMotion, instantaneous, "u = U H(t): impulsive start to speed U",
           {{"speed", "required", "U (m/s), -20..20; negative moves to -x"},
            {"distance", "none", "stop after this travel (m), > 0"}},
           [](const mpe::Params& p, const mpe::PluginContext&) {
             const double inf = std::numeric_limits<double>::infinity();
             return std::make_unique<mpe::Instantaneous>(p.number("speed", -20, 20),
                                                         p.number("distance", inf, 1e-9, inf));
           })
