// Bulk viscosity: an acceleration zeta grad(div v), added in the predictor,
// with zeta = coefficient c r_e (m^2/s). It damps what compresses the water
// (the acoustic noise of the weakly compressible scheme) and leaves alone
// what does not: gravity waves are incompressible to O(u / c) and shear or
// rotation has no divergence, so neither is damped, unlike the pairwise
// artificial viscosity, which acts on every approaching pair and so on the
// strain of the waves. div v and its gradient are the corrected particle
// gradients (exact for linear fields): div v from fluid and solid neighbours
// with their velocities, its gradient from the fluid's.
#include "mpe/registry.hpp"
#include "mpe/stabiliser.hpp"

namespace mpe {
namespace {

// Inverse of a particle's correction matrix sum w (r r^T) / r^2 (unnormalised),
// or zero where it is singular (a particle with too few neighbours).
inline Mat2 inverse_or_zero(const Mat2& D, int count, double n0) {
  const double det = D(0, 0) * D(1, 1) - D(0, 1) * D(1, 0);
  const double scale = 2.0 / n0;
  if (count < 4 || scale * scale * det < 0.01) return Mat2::Zero();
  Mat2 inv;
  inv << D(1, 1), -D(0, 1), -D(1, 0), D(0, 0);
  return inv / det;
}

class BulkViscosity final : public Stabiliser {
 public:
  BulkViscosity(double zeta, double rho) : zeta_(zeta), rho_(rho) {}

  void add_pressure(const Configuration& conf, std::span<const Vec2> v,
                    std::span<double> pressure) const override {
    const long n = static_cast<long>(conf.position.size());
    const double re2 = conf.kernel.re() * conf.kernel.re(), n0 = conf.lattice.n0;
    const auto& r = conf.position;
#pragma omp parallel for schedule(static)
    for (long i = 0; i < n; ++i) {
      if (conf.kind[i] != Kind::fluid || pressure[i] == 0.0) continue;  // surface: p = 0 stays
      Mat2 G = Mat2::Zero(), D = Mat2::Zero();
      int count = 0;
      for (int j : conf.neighbours.of(i)) {
        const Vec2 rji = r[j] - r[i];
        const double d2 = rji.squaredNorm();
        if (d2 >= re2) continue;
        const double w = conf.kernel.w2(d2) / d2;
        G += w * (v[j] - v[i]) * rji.transpose();
        D += w * rji * rji.transpose();
        ++count;
      }
      pressure[i] -= rho_ * zeta_ * (G * inverse_or_zero(D, count, n0)).trace();
    }
  }

 private:
  double zeta_, rho_;
};

}  // namespace
}  // namespace mpe

MPE_PLUGIN(Stabiliser, bulk_viscosity, "bulk viscosity zeta grad(div v): damps compression, not waves",
           {{"coefficient", "0.05", "zeta / (c r_e) (0..1)"}},
           [](const mpe::Params& p, const mpe::PluginContext& c) {
             return std::make_unique<mpe::BulkViscosity>(
                 p.number("coefficient", 0.05, 0.0, 1.0) * c.sound_speed * c.re, c.rho);
           })
