// Pair repulsion (dynamic stabilisation, after Tsuruta, Khayyer & Gotoh
// 2013): after the corrector, a fluid pair closer than threshold l0 gets the
// velocity change that would undo its overlap within one step,
//   dv_i = sum_j f_j (threshold l0 - |r_ij|) / dt  r_ij / |r_ij|,
// f_j = 1/2 for a fluid partner (equal masses: momentum is conserved) and 1
// for a wall, dummy or bed particle (immovable). Pairs farther apart than
// the threshold, which on the rest lattice is every pair, are left alone.
// partners = "solid" leaves fluid pairs out: only a wall, dummy or bed
// particle pushes (a boundary that holds a lone particle, which carries no
// pressure and so meets none in an extrapolated wall).
// response = "inelastic" removes instead the part of the pair's relative
// velocity that closes it, an inelastic collision (the collision model of
// MPS codes with restitution 0):
//   dv_i = -sum_j f_j min(v_ij . e_ij, 0) e_ij,   e_ij = r_ij / |r_ij|.
// It takes energy out and puts none in: the push leaves the pair with the
// velocity that parted it, energy a wave running up a wall then carries.
#include <algorithm>
#include <cmath>

#include "mpe/registry.hpp"
#include "mpe/stabiliser.hpp"

namespace mpe {
namespace {

class PairRepulsion final : public Stabiliser {
 public:
  PairRepulsion(double threshold, bool fluid_pairs, bool inelastic)
      : threshold_(threshold), fluid_pairs_(fluid_pairs), inelastic_(inelastic) {}

  bool corrects_velocity() const override { return true; }
  void correct_velocity(const Configuration& conf, std::span<const Vec2> v, double dt,
                        std::span<Vec2> dv) const override {
    const long n = static_cast<long>(conf.position.size());
    const double d = threshold_ * conf.lattice.l0;
    const auto& r = conf.position;
    // A particle whose closest neighbour at r* was more than a quarter l0
    // beyond the threshold has no pair to push (r^{k+1} is r* to dt^2 grad p
    // / rho): most of them, so the pass stays cheap.
    const std::span<const double> closest2 = conf.closest_neighbour2;
    const double skip2 = (d + 0.25 * conf.lattice.l0) * (d + 0.25 * conf.lattice.l0);
#pragma omp parallel for schedule(static)
    for (long i = 0; i < n; ++i) {
      if (conf.kind[i] != Kind::fluid) continue;
      if (!closest2.empty() && closest2[static_cast<std::size_t>(i)] > skip2) continue;
      Vec2 sum = Vec2::Zero();
      for (int j : conf.neighbours.of(i)) {
        const bool fluid = conf.kind[j] == Kind::fluid;
        if (fluid && !fluid_pairs_) continue;
        const Vec2 rij = r[i] - r[j];
        const double r2 = rij.squaredNorm();
        if (r2 >= d * d || r2 == 0) continue;
        const double share = fluid ? 0.5 : 1.0;
        if (inelastic_) {
          sum -= share * std::min((v[i] - v[j]).dot(rij), 0.0) / r2 * rij;
        } else {
          const double dist = std::sqrt(r2);
          sum += share * (d - dist) / (dist * dt) * rij;
        }
      }
      dv[i] = sum;
    }
  }

 private:
  double threshold_;
  bool fluid_pairs_;
  bool inelastic_;
};

}  // namespace
}  // namespace mpe

MPE_PLUGIN(Stabiliser, pair_repulsion, "pairs closer than a fraction of l0 pushed apart (dynamic stabilisation), or their closing velocity removed",
           {{"threshold", "0.8", "distance in l0 below which a pair is pushed apart (0.1..1)"},
            {"partners", "\"all\"", "\"all\" (fluid and solid partners) or \"solid\" (walls, dummies and beds only)"},
            {"response", "\"push\"", "\"push\" (the overlap undone in a step) or \"inelastic\" (the closing velocity removed)"}},
           [](const mpe::Params& p, const mpe::PluginContext&) {
             return std::make_unique<mpe::PairRepulsion>(p.number("threshold", 0.8, 0.1, 1.0),
                                                         p.text("partners", "all", {"all", "solid"}) == "all",
                                                         p.text("response", "push", {"push", "inelastic"}) == "inelastic");
           })
