// Rectangular block with vertical edges. Layer k is the outline (left edge,
// top, right edge) inset by (k + 1/2) l0, so the corners stay sharp.
#include <cmath>

#include "mpe/bed_shape.hpp"
#include "mpe/geometry.hpp"
#include "mpe/registry.hpp"

namespace mpe {
namespace {

class Block final : public BedShape {
 public:
  Block(double length, double height) : w_(0.5 * length), h_(height) {}
  double height(double s) const override { return std::abs(s) <= w_ ? h_ : 0.0; }
  double half_width() const override { return w_; }
  bool inside(double s, double y) const override { return std::abs(s) <= w_ && y >= 0 && y <= h_; }

  std::vector<Vec2> layer(int k, double l0) const override {
    const double x = w_ - (k + 0.5) * l0, top = h_ - (k + 0.5) * l0;
    if (x < 0 || top <= 0) return {};
    if (x < 0.5 * l0) {  // a single column left in the middle
      std::vector<Vec2> col;
      for (double y = top; y > 0; y -= l0) col.emplace_back(0.0, y);
      return col;
    }
    // Each piece resampled on its own keeps a particle on every corner.
    std::vector<Vec2> out;
    auto add = [&](const std::vector<Vec2>& seg, bool skip_first) {
      auto pts = resample_polyline(seg, l0);
      out.insert(out.end(), pts.begin() + (skip_first ? 1 : 0), pts.end());
    };
    const double foot = std::min(0.5 * l0, top);  // bed_shape.hpp
    add({Vec2(-x, foot), Vec2(-x, top)}, false);
    add({Vec2(-x, top), Vec2(x, top)}, true);
    add({Vec2(x, top), Vec2(x, foot)}, true);
    return out;
  }

 private:
  double w_, h_;
};

}  // namespace
}  // namespace mpe

MPE_PLUGIN(BedShape, block, "rectangular block with vertical edges",
           {{"length", "required", "width (m), > 0"}, {"height", "required", "height (m), > 0"}},
           [](const mpe::Params& p, const mpe::PluginContext&) {
             return std::make_unique<mpe::Block>(p.number("length", 1e-9, 1e4),
                                                 p.number("height", 1e-9, 1e4));
           })
