// Two-criterion surface test (method.md §6, reconstructed): a particle is on the
// surface when n_i < beta_n n0 and M_i = sum_j r w(r) < beta_m M0.
// beta_m's default depends on r_e: it sits at 0.941 of the second layer's M/M0
// below a flat lattice surface (0.88 at r_e = 3.1 l0, where that layer has 0.935),
// so only the top layer is flagged at any r_e.
#include <cmath>

#include "mpe/free_surface.hpp"
#include "mpe/registry.hpp"

namespace mpe {
namespace {

// M/M0 of a particle one row below a flat lattice surface (M0 of the same lattice).
double second_layer_ratio(const Kernel& k, const Lattice& lattice) {
  const int m = static_cast<int>(std::ceil(k.re() / lattice.dy)) + 1;
  double full = 0, second = 0;
  for (int i = -m; i <= m; ++i)
    for (int j = -m; j <= m; ++j) {
      const double r = lattice.site(i, j).norm();
      if (r == 0 || r >= k.re()) continue;
      full += r * k.w(r);
      if (j <= 1) second += r * k.w(r);
    }
  return second / full;
}

class TwoCriterion final : public FreeSurfaceDetector {
 public:
  TwoCriterion(double beta_n, double beta_m) : beta_n_(beta_n), beta_m_(beta_m) {}

  void detect(const Configuration& c, std::span<std::uint8_t> flag) const override {
    const double beta_m = beta_m_ > 0 ? beta_m_ : 0.941 * second_layer_ratio(c.kernel, c.lattice);
    const long n = static_cast<long>(c.position.size());
    const double re2 = c.kernel.re() * c.kernel.re();
    const double n_limit = beta_n_ * c.lattice.n0, m_limit = beta_m * c.lattice.m0;
#pragma omp parallel for schedule(static)
    for (long i = 0; i < n; ++i) {
      flag[i] = 0;
      if (c.kind[i] == Kind::dummy || c.number_density[i] >= n_limit) continue;
      double m = 0;
      for (int j : c.neighbours.of(i)) {
        const double d2 = (c.position[j] - c.position[i]).squaredNorm();
        if (d2 < re2) m += std::sqrt(d2) * c.kernel.w2(d2);
      }
      flag[i] = m < m_limit;
    }
  }

 private:
  double beta_n_, beta_m_;
};

}  // namespace
}  // namespace mpe

MPE_PLUGIN(FreeSurfaceDetector, two_criterion, "n < beta_n n0 and sum r w < beta_m M0",
           {{"beta_n", "0.97", "number-density threshold (0.5..1)"},
            {"beta_m", "from r_e", "threshold on M/M0 (0.3..1); default 0.941 x second-layer M/M0"}},
           [](const mpe::Params& p, const mpe::PluginContext&) {
             return std::make_unique<mpe::TwoCriterion>(p.number("beta_n", 0.97, 0.5, 1.0),
                                                        p.number("beta_m", 0.0, 0.3, 1.0));
           })
