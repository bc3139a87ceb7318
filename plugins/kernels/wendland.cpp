// Wendland C2 kernel w = (1 - r/r_e)^4 (1 + 4 r/r_e), smooth at r = 0. Its
// lattice sums depend less on how the particles are arranged at a given
// density than the third-order kernel's (on a lattice squeezed to a 1.5:1
// aspect at equal area, +0.26 % against +0.84 % at r_e = 3.1 l0), so its
// number density reads a deformed lattice closer to its density.
#include "mpe/kernel.hpp"
#include "mpe/registry.hpp"

namespace mpe {
namespace {

class Wendland final : public Kernel {
 public:
  explicit Wendland(double re) : Kernel(re), inv_re_(1.0 / re) {}
  double w(double r) const override {
    if (r >= re()) return 0.0;
    const double q = r * inv_re_, s = 1.0 - q;
    return s * s * s * s * (1.0 + 4.0 * q);
  }

 private:
  double inv_re_;
};

}  // namespace
}  // namespace mpe

MPE_PLUGIN(Kernel, wendland, "w = (1 - r/r_e)^4 (1 + 4 r/r_e), Wendland C2", {},
           [](const mpe::Params&, const mpe::PluginContext& c) {
             return std::make_unique<mpe::Wendland>(c.re);
           })
