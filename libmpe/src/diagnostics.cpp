#include "mpe/diagnostics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mpe {

FluidMotion fluid_motion(const Particles& p) {
  double sum = 0, max = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.kind[i] != Kind::fluid) continue;
    const double v2 = p.velocity[i].squaredNorm();
    sum += v2;
    max = std::max(max, v2);
    ++n;
  }
  return {n ? std::sqrt(sum / n) : 0.0, std::sqrt(max)};
}

double surface_level(const Particles& p, double x0, double x1) {
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec2& r = p.position[i];
    if (p.kind[i] == Kind::fluid && p.free_surface[i] && r.x() >= x0 && r.x() <= x1) {
      sum += r.y();
      ++n;
    }
  }
  return n ? sum / n : std::numeric_limits<double>::quiet_NaN();
}

double bed_pressure(const Particles& p, double l0, double x0, double x1) {
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec2& r = p.position[i];
    if (p.kind[i] == Kind::wall && r.y() < 0 && r.y() > -l0 && r.x() >= x0 && r.x() <= x1) {
      sum += p.pressure[i];
      ++n;
    }
  }
  return n ? sum / n : std::numeric_limits<double>::quiet_NaN();
}

std::vector<double> surface_profile(const Particles& p, double x0, double x1, double dx) {
  const std::size_t bins = static_cast<std::size_t>(std::max(1.0, std::ceil((x1 - x0) / dx)));
  std::vector<double> y(bins, std::numeric_limits<double>::quiet_NaN());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec2& r = p.position[i];
    if (p.kind[i] != Kind::fluid || !p.free_surface[i] || r.x() < x0 || r.x() >= x1) continue;
    const std::size_t b = std::min(bins - 1, static_cast<std::size_t>((r.x() - x0) / dx));
    if (!(y[b] >= r.y())) y[b] = r.y();
  }
  return y;
}

}  // namespace mpe
