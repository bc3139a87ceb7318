// Third-order kernel w = (1 - r/r_e)^3 (method.md §1), the default.
#include "mpe/kernel.hpp"
#include "mpe/registry.hpp"

namespace mpe {
namespace {

class ThirdOrder final : public Kernel {
 public:
  explicit ThirdOrder(double re) : Kernel(re), inv_re_(1.0 / re) {}
  double w(double r) const override {
    if (r >= re()) return 0.0;
    const double q = 1.0 - r * inv_re_;
    return q * q * q;
  }

 private:
  double inv_re_;
};

}  // namespace
}  // namespace mpe

MPE_PLUGIN(Kernel, third_order, "w = (1 - r/r_e)^3", {},
           [](const mpe::Params&, const mpe::PluginContext& c) {
             return std::make_unique<mpe::ThirdOrder>(c.re);
           })
