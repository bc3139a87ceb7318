// Bulk viscosity: a viscous pressure q = -rho zeta div v added to the EOS
// pressure of fluid particles at step 3 (r*, v*), which the corrector's
// gradient then applies; zeta = coefficient c r_e (m^2/s), div v the
// corrected particle divergence over every neighbour with its velocity.
// It damps what compresses the water (acoustic noise) and leaves alone what
// does not: gravity waves are incompressible to O(u / c), and shear and
// rotation have no divergence. Kept for comparison: the noise still water
// makes in this scheme is incompressible (its divergence is 1/30 of its
// vorticity), so this does not quiet it, and alone it is unstable (as was a
// zeta grad(div v) acceleration in the predictor).
#include "mpe/operators.hpp"
#include "mpe/registry.hpp"
#include "mpe/stabiliser.hpp"

namespace mpe {
namespace {

class BulkViscosity final : public Stabiliser {
 public:
  BulkViscosity(double zeta, double rho) : zeta_(zeta), rho_(rho) {}
  bool inert() const override { return zeta_ == 0; }

  void add_pressure(const Configuration& conf, std::span<const Vec2> v,
                    std::span<double> pressure) const override {
    const long n = static_cast<long>(conf.position.size());
#pragma omp parallel for schedule(static)
    for (long i = 0; i < n; ++i) {
      if (conf.kind[i] != Kind::fluid || pressure[i] == 0.0) continue;  // surface: p = 0 stays
      pressure[i] -= rho_ * zeta_ * velocity_gradient(conf, v, i, false).trace();
    }
  }

 private:
  double zeta_, rho_;
};

}  // namespace
}  // namespace mpe

MPE_PLUGIN(Stabiliser, bulk_viscosity, "bulk viscosity, the viscous pressure -rho zeta div v: damps compression",
           {{"coefficient", "0.05", "zeta / (c r_e) (0..1)"}},
           [](const mpe::Params& p, const mpe::PluginContext& c) {
             return std::make_unique<mpe::BulkViscosity>(
                 p.number("coefficient", 0.05, 0.0, 1.0) * c.sound_speed * c.re, c.rho);
           })
