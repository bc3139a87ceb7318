// Wall particles with EOS pressure (method.md §8): the wall layers take the
// pressure of the equation of state from their own number density, exactly
// like fluid; no-slip comes through the Laplacian with the wall velocity.
#include <cmath>

#include "mpe/boundary.hpp"
#include "mpe/registry.hpp"
#include "wall_layers.hpp"

namespace mpe {
namespace {

class WallParticles final : public Boundary {
 public:
  explicit WallParticles(WallLayers l) : layers_(l) {}
  int pressure_layers() const override { return layers_.pressure; }
  int dummy_layers() const override { return layers_.dummy; }
  void wall_pressure(const Configuration&, const Vec2&, double, std::span<double>) const override {}

 private:
  WallLayers layers_;
};

}  // namespace
}  // namespace mpe

MPE_PLUGIN(Boundary, wall_particles, "wall layers with EOS pressure plus dummy layers",
           MPE_WALL_LAYER_DOCS,
           [](const mpe::Params& p, const mpe::PluginContext& c) {
             return std::make_unique<mpe::WallParticles>(mpe::WallLayers::from(p, c));
           })
