#include "mpe/gauge.hpp"

#include <cmath>
#include <limits>

namespace mpe {

std::optional<double> WaveGauge::level(const Particles& p) const {
  // method.md §9: the highest free-surface fluid particle on each side of x_g
  // within 2 l0, joined by a straight line. One pass, no allocation, so it can
  // be sampled every step.
  const double window = 2.0 * l0_;
  constexpr double none = -std::numeric_limits<double>::infinity();
  double left_y = none, left_x = 0, right_y = none, right_x = 0;
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (p.kind[i] != Kind::fluid || p.free_surface[i] != 1) continue;
    const Vec2& r = p.position[i];
    const double dx = r.x() - x_;
    if (!(std::abs(dx) <= window)) continue;  // also drops NaN positions
    if (dx <= 0) {
      if (r.y() > left_y) left_y = r.y(), left_x = r.x();
    } else if (r.y() > right_y) {
      right_y = r.y(), right_x = r.x();
    }
  }
  // A one-sided reading would be an extrapolation across a possibly broken
  // surface: report nothing rather than invent a value.
  if (left_y == none || right_y == none) return std::nullopt;
  const double span = right_x - left_x;  // > 0: left_x <= x_g < right_x
  const double s = (x_ - left_x) / span;
  return left_y + s * (right_y - left_y);
}

std::vector<WaveGauge> make_gauges(const Case& c) {
  std::vector<WaveGauge> gauges;
  for (const GaugeSpec& g : c.gauges) {
    gauges.emplace_back(g.name, g.x, c.l0);
    gauges.back().set_reference(c.depth - 0.5 * c.l0);
  }
  return gauges;
}

bool Cadence::due(double t) {
  if (interval <= 0 || t < next * interval - 1e-12) return false;
  next = static_cast<long>(std::floor((t + 1e-12) / interval)) + 1;
  return true;
}

}  // namespace mpe
