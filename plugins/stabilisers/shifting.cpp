// Particle shifting (Xu et al. 2009; Lind et al. 2012 Fickian form), after the
// corrector: dr_i = -D grad C_i with grad C_i = (d / n0) sum_j (r_ji / r^2) w,
// D = coefficient l0^2 (per step), capped at max_shift l0. Near the free surface
// (n_i < surface_ratio n0, or flagged) only the component along the surface
// is kept, so the surface does not diffuse outward. With stretch > 1 it acts
// only where the arrangement is stretched (the ratio of the eigenvalues of
// D_i = sum_j w r_ji r_ji^T / r^2 above stretch, full at 2 stretch - 1): a
// stretched arrangement is where the corrected gradient makes energy
// (docs/validation_findings.md, the dam break's energy budget), and water at
// rest, on the lattice, is left alone.
#include <algorithm>
#include <cmath>

#include "mpe/error.hpp"
#include "mpe/params.hpp"
#include "mpe/registry.hpp"
#include "mpe/stabiliser.hpp"

namespace mpe {
namespace {

class Shifting final : public Stabiliser {
 public:
  Shifting(double coefficient, double max_shift, double surface_ratio, double stretch)
      : coefficient_(coefficient), max_shift_(max_shift), surface_ratio_(surface_ratio), stretch_(stretch) {}
  bool inert() const override { return coefficient_ == 0 || max_shift_ == 0; }

  bool shifts() const override { return true; }
  void shift(const Configuration& conf, std::span<const Vec2>, std::span<const std::uint8_t> surface,
             double, std::span<Vec2> dr) const override {
    const long n = static_cast<long>(conf.position.size());
    const double re = conf.kernel.re(), l0 = conf.lattice.l0;
    const double D = coefficient_ * l0 * l0, cap = max_shift_ * l0;
    const auto& r = conf.position;
#pragma omp parallel for schedule(static)
    for (long i = 0; i < n; ++i) {
      if (conf.kind[i] != Kind::fluid) continue;
      Vec2 grad = Vec2::Zero();
      double nd = 0, dxx = 0, dxy = 0, dyy = 0;
      for (int j : conf.neighbours.of(i)) {
        const Vec2 rji = r[j] - r[i];
        const double d2 = rji.squaredNorm();
        if (d2 >= re * re) continue;
        const double w = conf.kernel.w2(d2);
        grad += w / d2 * rji;
        nd += w;
        dxx += w / d2 * rji.x() * rji.x(), dxy += w / d2 * rji.x() * rji.y(), dyy += w / d2 * rji.y() * rji.y();
      }
      grad *= 2.0 / conf.lattice.n0;
      double strength = 1.0;
      if (stretch_ > 1.0) {
        // The ratio of D's eigenvalues: about 1 on the lattice.
        const double half_tr = 0.5 * (dxx + dyy);
        const double root = std::sqrt(std::max(0.0, 0.25 * (dxx - dyy) * (dxx - dyy) + dxy * dxy));
        const double lo = half_tr - root, ratio = lo > 0 ? (half_tr + root) / lo : 1e30;
        strength = std::clamp((ratio - stretch_) / (stretch_ - 1.0), 0.0, 1.0);
      }
      Vec2 s = -D * strength * grad;
      if (surface[i] || nd < surface_ratio_ * conf.lattice.n0) {
        const double g = grad.norm();
        if (g > 0) {
          const Vec2 normal = grad / g;  // points into the fluid
          s -= s.dot(normal) * normal;
        }
      }
      const double len = s.norm();
      if (len > cap) s *= cap / len;
      dr[i] = s;
    }
  }

 private:
  double coefficient_, max_shift_, surface_ratio_, stretch_;
};

}  // namespace
}  // namespace mpe

MPE_PLUGIN(Stabiliser, shifting, "particle shifting against concentration gradients",
           {{"coefficient", "0.01", "D / l0^2 per step (0..1)"},
            {"max_shift", "0.05", "cap on a step's shift, in l0 (0..0.5)"},
            {"surface_ratio", "0.99", "n/n0 below which only tangential shifts are kept"},
            {"stretch", "0", "ratio of D's eigenvalues where shifting starts, full at 2 stretch - 1 (0: everywhere)"}},
           [](const mpe::Params& p, const mpe::PluginContext&) {
             const double stretch = p.number("stretch", 0.0, 0.0, 10.0);
             if (stretch > 0 && stretch <= 1)  // 1 is the lattice's own ratio: "everywhere" is 0
               throw mpe::CaseError("'" + p.qualified("stretch") + "' = " + mpe::to_string(stretch) +
                                    " is out of range: 0 (off) or (1, 10]");
             return std::make_unique<mpe::Shifting>(p.number("coefficient", 0.01, 0.0, 1.0),
                                                    p.number("max_shift", 0.05, 0.0, 0.5),
                                                    p.number("surface_ratio", 0.99, 0.5, 1.2), stretch);
           })
