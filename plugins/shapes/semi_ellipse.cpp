// Semi-elliptical bump y = b sqrt(1 - (2 s / L)^2) (Lee, Yates & Wu 1989).
// Layers are offset ellipses walked in the angle parameter, which stays fine
// where the graph is vertical at the feet.
#include <cmath>
#include <numbers>

#include "mpe/bed_shape.hpp"
#include "mpe/geometry.hpp"
#include "mpe/registry.hpp"

namespace mpe {
namespace {

class SemiEllipse final : public BedShape {
 public:
  SemiEllipse(double length, double height) : a_(0.5 * length), b_(height) {}
  double height(double s) const override {
    const double q = s / a_;
    return std::abs(q) < 1 ? b_ * std::sqrt(1 - q * q) : 0.0;
  }
  double half_width() const override { return a_; }

  std::vector<Vec2> layer(int k, double l0) const override {
    const int samples = 4000;
    std::vector<Vec2> line;
    for (int i = 0; i <= samples; ++i) {
      const double th = std::numbers::pi * (1.0 - static_cast<double>(i) / samples);
      const Vec2 p(a_ * std::cos(th), b_ * std::sin(th));
      const Vec2 inward = -Vec2(b_ * std::cos(th), a_ * std::sin(th)).normalized();
      const Vec2 q = p + (k + 0.5) * l0 * inward;
      if (q.y() >= 0.5 * l0 && inside(q.x(), q.y())) line.push_back(q);  // feet: bed_shape.hpp
    }
    return resample_polyline(line, l0);
  }

 private:
  double a_, b_;
};

}  // namespace
}  // namespace mpe

MPE_PLUGIN(BedShape, semi_ellipse, "y = b sqrt(1 - (2 (x - x_c)/L)^2)",
           {{"length", "required", "chord L (m), > 0"}, {"height", "required", "b (m), > 0"}},
           [](const mpe::Params& p, const mpe::PluginContext&) {
             return std::make_unique<mpe::SemiEllipse>(p.number("length", 1e-9, 1e4),
                                                       p.number("height", 1e-9, 1e4));
           })
