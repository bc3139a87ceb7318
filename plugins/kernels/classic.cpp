// Classic MPS kernel w = r_e/r - 1 (Koshizuka & Oka 1996); singular at r = 0,
// so distances are floored at 1e-3 r_e.
#include <algorithm>

#include "mpe/kernel.hpp"
#include "mpe/registry.hpp"

namespace mpe {
namespace {

class Classic final : public Kernel {
 public:
  explicit Classic(double re) : Kernel(re) {}
  double w(double r) const override {
    if (r >= re()) return 0.0;
    return re() / std::max(r, 1e-3 * re()) - 1.0;
  }
};

}  // namespace
}  // namespace mpe

MPE_PLUGIN(Kernel, classic, "w = r_e/r - 1 (singular at 0)", {},
           [](const mpe::Params&, const mpe::PluginContext& c) {
             return std::make_unique<mpe::Classic>(c.re);
           })
