#include "mpe/bed_shape.hpp"

#include <cmath>

#include "mpe/geometry.hpp"

namespace mpe {

std::vector<Vec2> resample_polyline(const std::vector<Vec2>& line, double spacing) {
  std::vector<Vec2> out;
  if (line.size() < 2) return line;
  std::vector<double> s(line.size(), 0.0);
  for (std::size_t i = 1; i < line.size(); ++i) s[i] = s[i - 1] + (line[i] - line[i - 1]).norm();
  const double length = s.back();
  const int n = std::max(1, static_cast<int>(std::lround(length / spacing)));
  std::size_t seg = 1;
  for (int k = 0; k <= n; ++k) {
    const double target = length * k / n;
    while (seg + 1 < line.size() && s[seg] < target) ++seg;
    const double ds = s[seg] - s[seg - 1];
    const double t = ds > 0 ? (target - s[seg - 1]) / ds : 0.0;
    out.push_back(line[seg - 1] + t * (line[seg] - line[seg - 1]));
  }
  return out;
}

std::vector<Vec2> BedShape::layer(int k, double l0) const {
  // Walk the graph densely, offset each point along the inward normal by (k + 1/2) l0,
  // keep the offset points that stay inside, then resample at spacing l0.
  const double w = half_width();
  const int samples = std::max(200, static_cast<int>(400 * w / l0));
  const double ds = 2 * w / samples;
  std::vector<Vec2> line;
  line.reserve(samples + 1);
  for (int i = 0; i <= samples; ++i) {
    const double s = -w + i * ds;
    const double sl = std::max(-w, s - 0.5 * ds), sr = std::min(w, s + 0.5 * ds);
    const double slope = (height(sr) - height(sl)) / (sr - sl);
    const Vec2 inward = Vec2(slope, -1.0).normalized();
    const Vec2 p = Vec2(s, height(s)) + (k + 0.5) * l0 * inward;
    if (p.y() >= 0.5 * l0 && inside(p.x(), p.y() + 1e-9 * l0)) line.push_back(p);
  }
  return resample_polyline(line, l0);
}

}  // namespace mpe
