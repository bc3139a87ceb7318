// Translating MSD: constant acceleration a from rest to cruise speed U, then
// cruise; with a travel distance, it decelerates at -a to stop exactly there
// (a triangular profile if the distance is too short to reach U).
#include <algorithm>
#include <cmath>
#include <limits>

#include "mpe/registry.hpp"
#include "mpe/seabed_motion.hpp"

namespace mpe {
namespace {

class Translating final : public SeabedMotion {
 public:
  Translating(double U, double a, double distance) : sign_(U < 0 ? -1.0 : 1.0), a_(a) {
    const double speed = std::abs(U);
    // Peak speed, and the times: end of acceleration t1, start of braking t2, stop t3.
    peak_ = std::min(speed, std::sqrt(a * distance));
    t1_ = peak_ / a;
    const double cruise = distance - peak_ * peak_ / a;  // inf when no distance
    t2_ = t1_ + (std::isfinite(cruise) ? cruise / std::max(peak_, 1e-300) : std::numeric_limits<double>::infinity());
    if (peak_ == 0) t2_ = t1_;
    t3_ = t2_ + t1_;
  }
  double velocity(double t) const override {
    if (t <= 0) return 0.0;
    if (t < t1_) return sign_ * a_ * t;
    if (t < t2_) return sign_ * peak_;
    if (t < t3_) return sign_ * (peak_ - a_ * (t - t2_));
    return 0.0;
  }
  double displacement(double t) const override {
    if (t <= 0) return 0.0;
    const double d1 = 0.5 * a_ * t1_ * t1_;
    if (t < t1_) return sign_ * 0.5 * a_ * t * t;
    if (t < t2_) return sign_ * (d1 + peak_ * (t - t1_));
    const double d2 = d1 + peak_ * (t2_ - t1_);
    const double s = std::min(t, t3_) - t2_;
    return sign_ * (d2 + peak_ * s - 0.5 * a_ * s * s);
  }
  double acceleration(double t) const override {
    if (t <= 0 || t >= t3_) return 0.0;
    if (t < t1_) return sign_ * a_;
    if (t < t2_) return 0.0;
    return -sign_ * a_;
  }
  double peak_speed() const override { return peak_; }
  std::vector<double> breaks() const override {
    if (!std::isfinite(t2_)) return {t1_};
    return {t1_, t2_, t3_};
  }

 private:
  double sign_, a_, peak_, t1_, t2_, t3_;
};

}  // namespace
}  // namespace mpe

MPE_PLUGIN(SeabedMotion, translating, "ramp at acceleration a to cruise speed U, optional stop",
           {{"speed", "required", "cruise speed U (m/s), -20..20"},
            {"acceleration", "required", "a (m/s^2), > 0"},
            {"distance", "none", "total travel (m) after which it has braked to rest, > 0"}},
           [](const mpe::Params& p, const mpe::PluginContext&) {
             const double inf = std::numeric_limits<double>::infinity();
             return std::make_unique<mpe::Translating>(p.number("speed", -20, 20),
                                                       p.number("acceleration", 1e-9, 1e9),
                                                       p.number("distance", inf, 1e-9, inf));
           })
