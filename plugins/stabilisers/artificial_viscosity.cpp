// Artificial viscosity (method.md §5, reconstructed), added in the predictor:
//   a_i = (alpha c r_e / n0) sum_j [(v_ji . r_ji) / (r^2 + 0.01 r_e^2)] (r_ji / r^2) w(r)
// over approaching pairs (v_ji . r_ji < 0, Monaghan's switch) or all pairs.
// Solid particles in the sum make it a shear viscosity of order alpha c r_e / 8
// at their surface. On a moving bed that drags a boundary layer sqrt(nu_AV t)
// thick (4 cm in 1 s at alpha = 0.1, h = 0.2 m) and makes the waves several
// times too large. At walls at rest it damps the noise next to them, but a
// long wave's velocity at the bed is its depth-mean velocity: there it is a
// bed friction (the Lee soliton at Fr = 1.01 lost 3 % of its height in 1.2 s
// against +0.5 % on fluid pairs). walls = "fixed" (this plug-in's default):
// wall and dummy particles take part at rest, seabed-motion particles do not;
// "slip": fluid pairs only (the default pair of case.hpp); "noslip": every
// solid particle with its velocity.
#include "mpe/operators.hpp"
#include "mpe/registry.hpp"
#include "mpe/stabiliser.hpp"

namespace mpe {
namespace {

class ArtificialViscosity final : public Stabiliser {
 public:
  enum class Walls { fixed, slip, noslip };
  ArtificialViscosity(double alpha, bool all_pairs, Walls walls, bool reconstruct, const PluginContext& c)
      : reconstruct_(reconstruct) {
    pairs_.coefficient = alpha * c.sound_speed * c.re;
    pairs_.eps = 0.01 * c.re * c.re;
    pairs_.all_pairs = all_pairs;
    pairs_.with[static_cast<int>(Kind::fluid)] = true;
    pairs_.with[static_cast<int>(Kind::wall)] = walls != Walls::slip;
    pairs_.with[static_cast<int>(Kind::dummy)] = walls != Walls::slip;
    pairs_.with[static_cast<int>(Kind::msd)] = walls == Walls::noslip;
  }

  bool inert() const override { return pairs_.coefficient == 0; }
  bool uses_velocity_gradient() const override { return reconstruct_; }
  // Without the reconstruction it reads only r and v: the solver's viscosity pass adds it.
  std::optional<PairViscosity> pair_viscosity() const override {
    if (reconstruct_) return std::nullopt;
    return pairs_;
  }

  void add_acceleration(const Configuration& conf, std::span<const Vec2> v,
                        std::span<Vec2> accel) const override {
    const long n = static_cast<long>(conf.position.size());
    const double re2 = conf.kernel.re() * conf.kernel.re();
    const double k = pairs_.coefficient / conf.lattice.n0;
    const auto& r = conf.position;
    const std::span<const Mat2> grad = reconstruct_ ? fluid_velocity_gradients(conf, v, grad_) : std::span<const Mat2>();
#pragma omp parallel for schedule(static)
    for (long i = 0; i < n; ++i) {
      if (conf.kind[i] != Kind::fluid) continue;
      Vec2 sum = Vec2::Zero();
      for (int j : conf.neighbours.of(i)) {
        if (!pairs_.with[static_cast<int>(conf.kind[j])]) continue;
        const Vec2 rji = r[j] - r[i];
        const double d2 = rji.squaredNorm();
        if (d2 >= re2) continue;
        Vec2 vji = v[j] - v[i];
        if (reconstruct_) vji -= (conf.kind[j] == Kind::fluid ? 0.5 * (grad[i] + grad[j]) : grad[i]) * rji;
        sum += pairs_.factor(vji.dot(rji), conf.kernel.w2(d2) / (d2 * (d2 + pairs_.eps))) * rji;
      }
      accel[i] += k * sum;
    }
  }

 private:
  PairViscosity pairs_;
  bool reconstruct_;
  mutable std::vector<Mat2> grad_;  // scratch, when the configuration has none
};

}  // namespace
}  // namespace mpe

MPE_PLUGIN(Stabiliser, artificial_viscosity, "pairwise artificial viscosity in the predictor",
           {{"alpha", "0.1", "prefactor (0..1); calibrated on still water, see README"},
            {"pairs", "\"approaching\"", "\"approaching\" (Monaghan's switch) or \"all\""},
            {"walls", "\"fixed\"",
             "\"fixed\" (walls at rest take part, moving beds not), \"slip\" (fluid pairs only) or "
             "\"noslip\" (every solid particle)"},
            {"reconstruction", "\"none\"",
             "\"linear\": act on v_ji minus its linear part from the velocity gradient (noise, not waves)"}},
           [](const mpe::Params& p, const mpe::PluginContext& c) {
             using AV = mpe::ArtificialViscosity;
             const std::string walls = p.text("walls", "fixed", {"fixed", "slip", "noslip"});
             return std::make_unique<AV>(
                 p.number("alpha", 0.1, 0.0, 1.0),
                 p.text("pairs", "approaching", {"approaching", "all"}) == "all",
                 walls == "fixed" ? AV::Walls::fixed : walls == "slip" ? AV::Walls::slip : AV::Walls::noslip,
                 p.text("reconstruction", "none", {"none", "linear"}) == "linear", c);
           })
