// Gaussian hump y = A exp(-beta s^2) (Michele et al. 2022), truncated where
// it falls below 3/4 l0: its particles sit l0/2 inside the surface, and below
// that they would crowd the bed's own top row (l0/2 under y = 0).
#include <cmath>

#include "mpe/bed_shape.hpp"
#include "mpe/registry.hpp"

namespace mpe {
namespace {

class Gaussian final : public BedShape {
 public:
  // Below 3/4 l0 nothing is left to build particles on (half_width 0): a
  // rigid body refuses that, a deforming bed follows surface() regardless.
  Gaussian(double A, double beta, double l0)
      : A_(A), beta_(beta), half_width_(A > 0.75 * l0 ? std::sqrt(std::log(A / (0.75 * l0)) / beta) : 0.0) {}
  double height(double s) const override {
    return std::abs(s) <= half_width_ ? A_ * std::exp(-beta_ * s * s) : 0.0;
  }
  double half_width() const override { return half_width_; }
  double surface(double s) const override { return A_ * std::exp(-beta_ * s * s); }
  double extent() const override { return std::sqrt(std::log(1e6) / beta_); }

 private:
  double A_, beta_, half_width_;
};

}  // namespace
}  // namespace mpe

MPE_PLUGIN(BedShape, gaussian, "y = A exp(-beta (x - x_c)^2), truncated at y = 3/4 l0",
           {{"amplitude", "required", "A (m), > 0"}, {"beta", "required", "beta (m^-2), > 0"}},
           [](const mpe::Params& p, const mpe::PluginContext& c) {
             return std::make_unique<mpe::Gaussian>(p.number("amplitude", 1e-9, 1e4),
                                                    p.number("beta", 1e-9, 1e9), c.l0);
           })
