// Wall particles whose pressure is extrapolated from the fluid neighbours
// (method.md §8): p_w = sum_j (p_j + rho g . (r_w - r_j)) w / sum_j w, which
// removes the few-percent deficit of the EOS wall pressure on a bed.
#include <algorithm>
#include <cmath>

#include "mpe/boundary.hpp"
#include "mpe/registry.hpp"
#include "wall_layers.hpp"

namespace mpe {
namespace {

class Extrapolated final : public Boundary {
 public:
  explicit Extrapolated(WallLayers l) : layers_(l) {}
  int pressure_layers() const override { return layers_.pressure; }
  int dummy_layers() const override { return layers_.dummy; }
  bool reads_wall_number_density() const override { return false; }

  void wall_pressure(const Configuration& c, const Vec2& gravity, double rho,
                     std::span<double> pressure) const override {
    const long n = static_cast<long>(c.position.size());
    const double re2 = c.kernel.re() * c.kernel.re();
#pragma omp parallel for schedule(static)
    for (long i = 0; i < n; ++i) {
      const Kind k = c.kind[i];
      if (k != Kind::wall && k != Kind::msd) continue;
      double sum = 0, weight = 0;
      for (int j : c.neighbours.of(i)) {
        if (c.kind[j] != Kind::fluid) continue;
        const Vec2 rij = c.position[i] - c.position[j];
        const double d2 = rij.squaredNorm();
        if (d2 >= re2) continue;
        const double w = c.kernel.w2(d2);
        sum += (pressure[j] + rho * gravity.dot(rij)) * w;
        weight += w;
      }
      pressure[i] = weight > 0 ? std::max(0.0, sum / weight) : 0.0;
    }
  }

 private:
  WallLayers layers_;
};

}  // namespace
}  // namespace mpe

MPE_PLUGIN(Boundary, extrapolated, "wall layers with pressure extrapolated from the fluid",
           MPE_WALL_LAYER_DOCS,
           [](const mpe::Params& p, const mpe::PluginContext& c) {
             return std::make_unique<mpe::Extrapolated>(mpe::WallLayers::from(p, c));
           })
