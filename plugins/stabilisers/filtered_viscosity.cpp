// Filtered viscosity: an artificial shear viscosity, added in the predictor,
// that acts only on the part of the velocity field a linear field cannot
// describe within the kernel:
//   a_i = nu_a (2 d / (lambda n0)) sum_j [v_j - v_i - (G_i + G_j) r_ji / 2] w(r_ji)
// over fluid pairs, G the corrected velocity gradient, nu_a = coefficient c r_e.
// Why. The noise that still water makes in this scheme is incompressible and
// rotational (particle-scale eddies: measured, the velocity divergence is
// 1/30 of the vorticity), so damping compression does nothing to it, and the
// pairwise artificial viscosity, which acts on every approaching pair, damps
// the strain of the waves as much as the noise. Removing the linear part of
// v_ji (the mean gradient of the pair) cancels the second-order term of the
// Taylor series in the bulk: what is left is fourth order, a hyperviscosity
// whose rate for a mode of wavenumber k is about (k l0)^2 / 4 of a plain
// viscosity's of the same nu_a: the particle scale is damped about as much,
// a wave 40 l0 long some 150 times less. It also leaves a
// linear field alone where the support is one-sided (surface, slip walls).
// Pair terms are antisymmetric: momentum is conserved.
// form = "plain" drops the reconstruction (a Laplacian viscosity on fluid
// pairs, every scale), for comparison. interior = beta > 0 leaves out every
// particle with n_i < beta n0 and its pairs: where the support is one-sided
// the gradient does not remove a quadratic field's part, and what is left
// there raised study 2's crests (docs/validation_findings.md).
#include <vector>

#include "mpe/operators.hpp"
#include "mpe/pack.hpp"
#include "mpe/registry.hpp"
#include "mpe/stabiliser.hpp"

namespace mpe {
namespace {

class FilteredViscosity final : public Stabiliser {
 public:
  FilteredViscosity(double nu, bool reconstruct, bool noslip, double interior)
      : nu_(nu), reconstruct_(reconstruct), noslip_(noslip), interior_(interior) {}

  bool inert() const override { return nu_ == 0; }
  bool uses_velocity_gradient() const override { return reconstruct_; }

  void add_acceleration(const Configuration& conf, std::span<const Vec2> v,
                        std::span<Vec2> accel) const override {
    const long n = static_cast<long>(conf.position.size());
    const double re2 = conf.kernel.re() * conf.kernel.re(), n0 = conf.lattice.n0;
    // Raw pointers and scalar sums, as in pressure_gradient (operators.hpp).
    const Vec2* const r = conf.position.data();
    const Vec2* const vp = v.data();
    const Kind* const kind = conf.kind.data();
    const double* const nd = conf.number_density.data();
    const bool interior = interior_ > 0;  // off by default: the pair loop then never reads nd
    const double n_min = interior_ * conf.lattice.n0;
    const Mat2* const grad = reconstruct_ ? fluid_velocity_gradients(conf, v, grad_).data() : nullptr;
    Vec2* const out = accel.data();
    const double k = nu_ * 2.0 * 2 / (conf.lattice.lambda * n0);
    const Kernel::Table table = conf.kernel.table();
#pragma omp parallel for schedule(dynamic, kPairChunk)
    for (long i = 0; i < n; ++i) {
      if (kind[i] != Kind::fluid) continue;
      if (interior && nd[i] < n_min) continue;
      const double xi = r[i].x(), yi = r[i].y(), ui = vp[i].x(), wi = vp[i].y();
      double sx = 0, sy = 0;
      const std::span<const int> list = conf.neighbours.of(i);
      const int* const nb = list.data();
      const int m = static_cast<int>(list.size());
      int q = 0;
      if (table.w && !interior) {  // four at a time (pack.hpp), 0/1 factors for the pair tests
        using pack::d4;
        d4 sx4{}, sy4{};
        const d4 re2_below = pack::splat(table.r2_below);
        const auto is_fluid = [kind](int j) { return kind[j] == Kind::fluid; };
        for (; q + 4 <= m; q += 4) {
          const int j0 = nb[q], j1 = nb[q + 1], j2 = nb[q + 2], j3 = nb[q + 3];
          d4 x, y, du, dw;
          pack::load2(r[j0].data(), r[j1].data(), r[j2].data(), r[j3].data(), x, y);
          pack::load2(vp[j0].data(), vp[j1].data(), vp[j2].data(), vp[j3].data(), du, dw);
          x -= xi, y -= yi, du -= ui, dw -= wi;
          const d4 d2 = x * x + y * y;
          const d4 fluid = pack::where(is_fluid, j0, j1, j2, j3);
          const d4 on = (d2 < re2 ? pack::splat(1.0) : d4{}) * (noslip_ ? pack::splat(1.0) : fluid);
          if (reconstruct_) {  // minus (G_i + G_j) r_ji / 2, fluid pairs
            const Mat2& g = grad[i];
            d4 g00, g10, g01, g11;  // G_j's, column-major
            pack::load2(grad[j0].data(), grad[j1].data(), grad[j2].data(), grad[j3].data(), g00, g10);
            pack::load2(grad[j0].data() + 2, grad[j1].data() + 2, grad[j2].data() + 2, grad[j3].data() + 2, g01,
                        g11);
            const d4 half = 0.5 * fluid;
            du -= half * ((g(0, 0) + g00) * x + (g(0, 1) + g01) * y);
            dw -= half * ((g(1, 0) + g10) * x + (g(1, 1) + g11) * y);
          }
          const d4 w = on * pack::weight(table, pack::min(d2, re2_below));
          sx4 += du * w, sy4 += dw * w;
        }
        sx += pack::sum(sx4), sy += pack::sum(sy4);
      }
      for (; q < m; ++q) {
        const int j = nb[q];
        const bool fluid = kind[j] == Kind::fluid;
        if (!fluid && !noslip_) continue;
        if (interior && fluid && nd[j] < n_min) continue;
        const double x = r[j].x() - xi, y = r[j].y() - yi, d2 = x * x + y * y;
        if (!(d2 < re2)) continue;
        double du = vp[j].x() - ui, dw = vp[j].y() - wi;
        if (fluid && reconstruct_) {  // minus (G_i + G_j) r_ji / 2
          const Mat2& a = grad[i];
          const Mat2& b = grad[j];
          du -= 0.5 * ((a(0, 0) + b(0, 0)) * x + (a(0, 1) + b(0, 1)) * y);
          dw -= 0.5 * ((a(1, 0) + b(1, 0)) * x + (a(1, 1) + b(1, 1)) * y);
        }
        const double w = table.w ? table(d2) : conf.kernel.w2(d2);
        sx += du * w, sy += dw * w;
      }
      out[i] += k * Vec2(sx, sy);
    }
  }

 private:
  double nu_;
  bool reconstruct_;
  bool noslip_;
  double interior_;
  mutable std::vector<Mat2> grad_;  // scratch, when the configuration has none
};

}  // namespace
}  // namespace mpe

MPE_PLUGIN(Stabiliser, filtered_viscosity,
           "artificial shear viscosity on the non-linear part of v: damps particle-scale eddies, not waves",
           {{"coefficient", "0.05", "nu_a / (c r_e) (0..0.2)"},
            {"form", "\"hyper\"", "\"hyper\" (the linear part removed: particle scale only) or \"plain\" (every scale)"},
            {"walls", "\"slip\"", "\"slip\" (fluid pairs) or \"noslip\" (solid particles with their velocity)"},
            {"interior", "0", "beta: act only where n_i >= beta n0, pairs of such particles (0..1; 0: everywhere)"}},
           [](const mpe::Params& p, const mpe::PluginContext& c) {
             return std::make_unique<mpe::FilteredViscosity>(
                 p.number("coefficient", 0.05, 0.0, 0.2) * c.sound_speed * c.re,
                 p.text("form", "hyper", {"hyper", "plain"}) == "hyper",
                 p.text("walls", "slip", {"slip", "noslip"}) == "noslip",
                 p.number("interior", 0.0, 0.0, 1.0));
           })
