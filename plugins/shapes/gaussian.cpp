// Gaussian hump y = A exp(-beta s^2) (Michele et al. 2022), truncated where
// it falls below l0/2: the rest is closer to the bed than a particle spacing.
#include <cmath>

#include "mpe/bed_shape.hpp"
#include "mpe/registry.hpp"

namespace mpe {
namespace {

class Gaussian final : public BedShape {
 public:
  Gaussian(double A, double beta, double l0) : A_(A), beta_(beta) {
    if (A_ <= 0.5 * l0)
      throw CaseError("gaussian amplitude " + std::to_string(A_) + " m is below l0/2 = " +
                      std::to_string(0.5 * l0) + " m: nothing to resolve");
    half_width_ = std::sqrt(std::log(2 * A_ / l0) / beta_);
  }
  double height(double s) const override {
    return std::abs(s) <= half_width_ ? A_ * std::exp(-beta_ * s * s) : 0.0;
  }
  double half_width() const override { return half_width_; }

 private:
  double A_, beta_, half_width_ = 0;
};

}  // namespace
}  // namespace mpe

MPE_PLUGIN(BedShape, gaussian, "y = A exp(-beta (x - x_c)^2), truncated at y = l0/2",
           {{"amplitude", "required", "A (m), > 0"}, {"beta", "required", "beta (m^-2), > 0"}},
           [](const mpe::Params& p, const mpe::PluginContext& c) {
             return std::make_unique<mpe::Gaussian>(p.number("amplitude", 1e-9, 1e4),
                                                    p.number("beta", 1e-9, 1e9), c.l0);
           })
