// Filtered viscosity: an artificial shear viscosity nu_a lap(v), added in the
// predictor, that acts only on the part of the velocity field a linear field
// cannot describe within the kernel:
//   a_i = nu_a (2 d / (lambda n0)) sum_j [v_j - v_i - (G_i + G_j) r_ji / 2] w(r_ji)
// over fluid pairs, G the corrected velocity gradient, nu_a = coefficient c r_e.
// Why this form. The noise that still water makes in this scheme is
// incompressible and rotational (particle-scale eddies: measured, the
// divergence is 1/30 of the vorticity), so damping compression does nothing
// to it. Gravity waves are irrotational and incompressible, so lap(v) = 0 in
// them: a linear viscosity leaves them alone where the pairwise artificial
// viscosity, which acts on approaching pairs only, damps their strain. The
// plain particle Laplacian of a linear field is not zero where the support
// is one-sided (at the surface and at walls, left out here as slip), and
// removing the linear part makes it so. The pair terms are antisymmetric, so
// momentum is conserved.
#include <vector>

#include "mpe/registry.hpp"
#include "mpe/stabiliser.hpp"

namespace mpe {
namespace {

class FilteredViscosity final : public Stabiliser {
 public:
  FilteredViscosity(double nu, int form, bool noslip) : nu_(nu), form_(form), noslip_(noslip) {}

  void add_acceleration(const Configuration& conf, std::span<const Vec2> v,
                        std::span<Vec2> accel) const override {
    const long n = static_cast<long>(conf.position.size());
    const double re2 = conf.kernel.re() * conf.kernel.re(), n0 = conf.lattice.n0;
    const auto& r = conf.position;
    grad_.resize(n);
#pragma omp parallel for schedule(static)
    for (long i = 0; i < n; ++i) {
      grad_[i].setZero();
      if (conf.kind[i] != Kind::fluid) continue;
      Mat2 G = Mat2::Zero(), D = Mat2::Zero();
      int count = 0;
      for (int j : conf.neighbours.of(i)) {
        if (conf.kind[j] != Kind::fluid) continue;
        const Vec2 rji = r[j] - r[i];
        const double d2 = rji.squaredNorm();
        if (d2 >= re2) continue;
        const double w = conf.kernel.w2(d2) / d2;
        G += w * (v[j] - v[i]) * rji.transpose();
        D += w * rji * rji.transpose();
        ++count;
      }
      const double det = D(0, 0) * D(1, 1) - D(0, 1) * D(1, 0), scale = 2.0 / n0;
      if (count < 4 || scale * scale * det < 0.01) continue;
      Mat2 inv;
      inv << D(1, 1), -D(0, 1), -D(1, 0), D(0, 0);
      grad_[i] = G * inv / det;
    }
    const double k = nu_ * 2.0 * 2 / (conf.lattice.lambda * n0);
#pragma omp parallel for schedule(static)
    for (long i = 0; i < n; ++i) {
      if (conf.kind[i] != Kind::fluid) continue;
      Vec2 sum = Vec2::Zero();
      for (int j : conf.neighbours.of(i)) {
        const bool fluid = conf.kind[j] == Kind::fluid;
        if (!fluid && !noslip_) continue;
        const Vec2 rji = r[j] - r[i];
        const double d2 = rji.squaredNorm();
        if (d2 >= re2) continue;
        Vec2 dv = v[j] - v[i];
        if (fluid && form_ == 1) dv -= grad_[i] * rji;
        if (fluid && form_ == 2) dv -= 0.5 * (grad_[i] + grad_[j]) * rji;
        sum += dv * conf.kernel.w2(d2);
      }
      accel[i] += k * sum;
    }
  }

 private:
  double nu_;
  int form_;  // 0 plain, 1 laplacian, 2 hyper
  bool noslip_;
  mutable std::vector<Mat2> grad_;  // scratch, sized on the first step
};

}  // namespace
}  // namespace mpe

MPE_PLUGIN(Stabiliser, filtered_viscosity,
           "artificial shear viscosity on the non-linear part of v: damps particle-scale eddies, not waves",
           {{"coefficient", "0.02", "nu_a / (c r_e) (0..1)"},
            {"form", "\"laplacian\"", "\"laplacian\" (G_i: lap v at every scale) or \"hyper\" ((G_i + G_j) / 2: particle scale only)"}},
           [](const mpe::Params& p, const mpe::PluginContext& c) {
             return std::make_unique<mpe::FilteredViscosity>(
                 p.number("coefficient", 0.02, 0.0, 1.0) * c.sound_speed * c.re,
                 [&] { const auto f = p.text("form", "laplacian", {"plain", "laplacian", "hyper"});
                       return f == "plain" ? 0 : f == "laplacian" ? 1 : 2; }(),
                 p.text("walls", "slip", {"slip", "noslip"}) == "noslip");
           })
