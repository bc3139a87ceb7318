// Number-density diffusion (delta-MPS; Jandaghian & Shakibaeinia 2020, after
// delta-SPH): the number density of fluid particles is evolved by continuity,
//   dn_i/dt = -n_i <div v>_i + delta r_e c <lap n>_i^H,
// instead of being summed from positions, and that n enters the EOS. Near the
// free surface the summation n falls short of n0 (0.96 n0 one layer down), so
// the EOS clips those layers to p = 0 and they lose all lateral stiffness;
// the evolved n keeps their true compression. The diffusion damps the
// acoustic noise of the explicit scheme. <lap n>^H diffuses the departure
// from the hydrostatic profile (n_j - n_i - n0 g (y_i - y_j) / c^2), so still
// water is a steady state (Fourtakas et al. 2019's correction).
#include <cmath>

#include "mpe/registry.hpp"
#include "mpe/stabiliser.hpp"

namespace mpe {
namespace {

class DensityDiffusion final : public Stabiliser {
 public:
  DensityDiffusion(double delta, bool hydrostatic, double c, double g)
      : delta_(delta), hydrostatic_(hydrostatic), c_(c), g_(g) {}

  bool evolves_number_density() const override { return true; }
  void evolve_number_density(const Configuration& conf, std::span<const Vec2> v, double dt,
                             std::span<double> n) const override {
    const long count = static_cast<long>(conf.position.size());
    const double re = conf.kernel.re(), n0 = conf.lattice.n0;
    const double lap = 2.0 * 2 / (conf.lattice.lambda * n0);
    const double k_diff = delta_ * re * c_ * lap;
    const double k_hydro = hydrostatic_ ? n0 * g_ / (c_ * c_) : 0.0;
    const auto& r = conf.position;
    // Rates first (they read n of the neighbours), then the update.
    rate_.resize(count);
#pragma omp parallel for schedule(static)
    for (long i = 0; i < count; ++i) {
      if (conf.kind[i] != Kind::fluid) continue;
      double div = 0, diff = 0, weight = 0;
      for (int j : conf.neighbours.of(i)) {
        const Vec2 rji = r[j] - r[i];
        const double d2 = rji.squaredNorm();
        if (d2 >= re * re) continue;
        const double w = conf.kernel.w2(d2);
        div += (v[j] - v[i]).dot(rji) / d2 * w;
        weight += w;
        if (conf.kind[j] == Kind::fluid)
          diff += (n[j] - n[i] - k_hydro * (r[i].y() - r[j].y())) * w;
      }
      // Normalising by the actual neighbourhood keeps the divergence right
      // where the support is truncated (surface).
      div *= weight > 0 ? 2.0 / weight : 0.0;
      rate_[i] = -n[i] * div + k_diff * diff;
    }
#pragma omp parallel for schedule(static)
    for (long i = 0; i < count; ++i)
      if (conf.kind[i] == Kind::fluid) n[i] += dt * rate_[i];
  }

 private:
  double delta_;
  bool hydrostatic_;
  double c_, g_;
  mutable std::vector<double> rate_;  // scratch, sized on the first step
};

}  // namespace
}  // namespace mpe

MPE_PLUGIN(Stabiliser, density_diffusion, "number density by continuity with delta diffusion",
           {{"delta", "0.1", "diffusion coefficient delta (0..1)"},
            {"hydrostatic_correction", "true", "diffuse only the departure from hydrostatic n"}},
           [](const mpe::Params& p, const mpe::PluginContext& c) {
             return std::make_unique<mpe::DensityDiffusion>(p.number("delta", 0.1, 0.0, 1.0),
                                                            p.flag("hydrostatic_correction", true),
                                                            c.sound_speed, c.g);
           })
