#include "mpe/gauge.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mpe {

namespace {

// Wendland's C2 kernel in 2D, normalised (its integral is 1), support 2 hk.
double wendland(double r2, double hk) {
  const double q = std::sqrt(r2) / hk;
  if (q >= 2) return 0;
  const double a = 1 - 0.5 * q;
  return 7 / (4 * M_PI * hk * hk) * a * a * a * a * (1 + 2 * q);
}

}  // namespace

std::optional<double> WaveGauge::level(const Particles& p) const {
  return level_of(p, [n = p.size()](auto&& f) {
    for (std::size_t i = 0; i < n; ++i) f(i);
  });
}

std::vector<double> WaveGauge::levels(const Particles& p, std::span<const double> xs, double l0, double offset) {
  // One sort of the fluid by x; each reading then visits its slice only.
  std::vector<std::pair<double, std::size_t>> by_x;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.kind[i] == Kind::fluid) by_x.push_back({p.position[i].x(), i});
  std::sort(by_x.begin(), by_x.end());
  std::vector<double> y(xs.size(), std::numeric_limits<double>::quiet_NaN());
  const double reach = 2.6 * l0;  // the kernel's support, beyond the 2 l0 window
  WaveGauge g("", 0, l0, offset);  // one gauge moved along: its scratch list is reused
  for (std::size_t k = 0; k < xs.size(); ++k) {
    const auto lo = std::lower_bound(by_x.begin(), by_x.end(), std::pair{xs[k] - reach, std::size_t{0}});
    const auto hi = std::upper_bound(lo, by_x.end(), std::pair{xs[k] + reach, p.size()});
    g.x_ = xs[k];
    const auto v = g.level_of(p, [lo, hi](auto&& f) {
      for (auto it = lo; it != hi; ++it) f(it->second);
    });
    if (v) y[k] = *v;
  }
  return y;
}

template <class Visit>
std::optional<double> WaveGauge::level_of(const Particles& p, Visit each) const {
  // method.md §9: the highest free-surface fluid particle on each side of x_g
  // within 2 l0, joined by a straight line, says where the surface is and
  // whether there is one.
  const double window = 2.0 * l0_;
  constexpr double none = -std::numeric_limits<double>::infinity();
  double left_y = none, left_x = 0, right_y = none, right_x = 0;
  each([&](std::size_t i) {
    if (p.kind[i] != Kind::fluid || p.free_surface[i] != 1) return;
    const Vec2& r = p.position[i];
    const double dx = r.x() - x_;
    if (!(std::abs(dx) <= window)) return;  // also drops NaN positions
    if (dx <= 0) {
      if (r.y() > left_y) left_y = r.y(), left_x = r.x();
    } else if (r.y() > right_y) {
      right_y = r.y(), right_x = r.x();
    }
  });
  // A one-sided reading would be an extrapolation across a possibly broken
  // surface: report nothing rather than invent a value.
  if (left_y == none || right_y == none) return std::nullopt;
  const double top = left_y + (x_ - left_x) / (right_x - left_x) * (right_y - left_y);
  if (top_) return top + 0.5 * l0_;

  // Where the water's volume, smoothed over a few spacings, falls to half:
  // sum_j V_j W(x_g, y) = 1/2. A surface particle stands for the water up to
  // half its height above its centre: l0/2 at rest, more where a crest
  // squeezes the rows along and stretches them apart (at a solitary wave of
  // 0.5 h, 0.6 l0 along and 1.8 l0 across: the water stands 0.9 l0 above
  // the top centres). Particles keep their volume, not their spacing.
  const double hk = 1.3 * l0_, reach = 2 * hk;  // levels() relies on reach = 2.6 l0
  // The whole column under the window, by height: a splash or a jet above
  // the water must not hide the surface below it.
  near_.clear();
  each([&](std::size_t i) {
    if (p.kind[i] != Kind::fluid || p.volume[i] <= 0) return;
    const Vec2& r = p.position[i];
    if (std::abs(r.x() - x_) < reach) near_.push_back({r, p.volume[i]});
  });
  if (near_.empty()) return top + 0.5 * l0_;  // surface particles without volumes
  std::sort(near_.begin(), near_.end(), [](const auto& a, const auto& b) { return a.first.y() < b.first.y(); });
  auto fill = [&](double y) {
    auto j = std::lower_bound(near_.begin(), near_.end(), y - reach,
                              [](const auto& a, double v) { return a.first.y() < v; });
    double sum = 0;
    for (; j != near_.end() && j->first.y() < y + reach; ++j)
      sum += j->second * wendland((j->first - Vec2(x_, y)).squaredNorm(), hk);
    return sum;
  };
  // Down from above the highest surface particle, the first height at which
  // the fill reaches 1/2. A droplet or a spray never fills to half, so the
  // descent passes it to the water underneath (a row l0 apart fills to 0.57).
  const double step = 0.25 * l0_;
  double hi = top + 3 * l0_;
  while (fill(hi) >= 0.5 && hi < top + 12 * l0_) hi += l0_;  // a steep face beside the gauge
  double lo = hi - step;
  const double bottom = near_.front().first.y() - reach;
  while (fill(lo) < 0.5) {
    hi = lo, lo -= step;
    // No water thicker than the kernel (a jet, a film on a dry bed): the
    // top centres, plus the rest state's half spacing.
    if (lo < bottom) return top + 0.5 * l0_;
  }
  for (int it = 0; it < 30; ++it) {
    const double mid = 0.5 * (lo + hi);
    (fill(mid) >= 0.5 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi) - offset_;
}

std::vector<WaveGauge> make_gauges(const Case& c, double offset) {
  std::vector<WaveGauge> gauges;
  for (const GaugeSpec& g : c.gauges) {
    gauges.emplace_back(g.name, g.x, c.l0, offset, g.rule == "top");
    gauges.back().set_reference(c.depth);
  }
  return gauges;
}

bool Cadence::due(double t) {
  if (interval <= 0 || t < next * interval - 1e-12) return false;
  next = static_cast<long>(std::floor((t + 1e-12) / interval)) + 1;
  return true;
}

}  // namespace mpe
