// Artificial viscosity (method.md §5, reconstructed), added in the predictor:
//   a_i = (alpha c r_e / n0) sum_j [(v_ji . r_ji) / (r^2 + 0.01 r_e^2)] (r_ji / r^2) w(r)
// over approaching pairs (v_ji . r_ji < 0, Monaghan's switch) or all pairs.
// Wall and dummy particles take part with their prescribed velocity.
#include "mpe/registry.hpp"
#include "mpe/stabiliser.hpp"

namespace mpe {
namespace {

class ArtificialViscosity final : public Stabiliser {
 public:
  ArtificialViscosity(double alpha, bool all_pairs, double c)
      : alpha_(alpha), all_pairs_(all_pairs), c_(c) {}

  void add_acceleration(const Configuration& conf, std::span<const Vec2> v,
                        std::span<Vec2> accel) const override {
    const long n = static_cast<long>(conf.position.size());
    const double re = conf.kernel.re();
    const double eps = 0.01 * re * re;
    const double k = alpha_ * c_ * re / conf.lattice.n0;
    const auto& r = conf.position;
#pragma omp parallel for schedule(static)
    for (long i = 0; i < n; ++i) {
      if (conf.kind[i] != Kind::fluid) continue;
      Vec2 sum = Vec2::Zero();
      for (int j : conf.neighbours.of(i)) {
        const Vec2 rji = r[j] - r[i];
        const double d2 = rji.squaredNorm();
        if (d2 >= re * re) continue;
        const double vr = (v[j] - v[i]).dot(rji);
        if (vr >= 0 && !all_pairs_) continue;
        sum += vr / (d2 + eps) / d2 * conf.kernel.w2(d2) * rji;
      }
      accel[i] += k * sum;
    }
  }

 private:
  double alpha_;
  bool all_pairs_;
  double c_;
};

}  // namespace
}  // namespace mpe

MPE_PLUGIN(Stabiliser, artificial_viscosity, "pairwise artificial viscosity in the predictor",
           {{"alpha", "0.1", "prefactor (0..1); calibrated on still water, see README"},
            {"pairs", "\"approaching\"", "\"approaching\" (Monaghan's switch) or \"all\""}},
           [](const mpe::Params& p, const mpe::PluginContext& c) {
             return std::make_unique<mpe::ArtificialViscosity>(
                 p.number("alpha", 0.1, 0.0, 1.0),
                 p.text("pairs", "approaching", {"approaching", "all"}) == "all", c.sound_speed);
           })
