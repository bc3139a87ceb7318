// Number density only: on the surface when n_i < beta n0 (classic MPS).
// At r_e = 3.1 l0 it flags the top two layers of a flat surface.
#include "mpe/free_surface.hpp"
#include "mpe/registry.hpp"

namespace mpe {
namespace {

class NumberDensity final : public FreeSurfaceDetector {
 public:
  explicit NumberDensity(double beta) : beta_(beta) {}
  void detect(const Configuration& c, std::span<std::uint8_t> flag) const override {
    const long n = static_cast<long>(c.position.size());
    const double limit = beta_ * c.lattice.n0;
#pragma omp parallel for schedule(static)
    for (long i = 0; i < n; ++i) flag[i] = c.kind[i] != Kind::dummy && c.number_density[i] < limit;
  }

 private:
  double beta_;
};

}  // namespace
}  // namespace mpe

MPE_PLUGIN(FreeSurfaceDetector, number_density, "n < beta n0",
           {{"beta", "0.97", "number-density threshold (0.5..1)"}},
           [](const mpe::Params& p, const mpe::PluginContext&) {
             return std::make_unique<mpe::NumberDensity>(p.number("beta", 0.97, 0.5, 1.0));
           })
