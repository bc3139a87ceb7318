#include "mpe/monitor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "mpe/error.hpp"
#include "mpe/operators.hpp"
#include "mpe/solver.hpp"

namespace mpe {

namespace {
std::string number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}
}  // namespace

void validate(const MonitorLimits& m) {
  if (!(m.max_compression > 0 && m.max_compression <= 10))
    throw CaseError("'monitor.max_compression' = " + number(m.max_compression) + " is out of range (0, 10]");
  if (!(m.min_pair_distance >= 0 && m.min_pair_distance < 1))
    throw CaseError("'monitor.min_pair_distance' = " + number(m.min_pair_distance) + " is out of range [0, 1)");
}

Monitor::Monitor(const Solver& s, MonitorLimits limits) : limits_(limits) {
  validate(limits_);
  const Particles& p = s.particles();
  const double inf = std::numeric_limits<double>::infinity();
  x0_ = y0_ = inf, x1_ = -inf;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.kind[i] == Kind::fluid) continue;
    x0_ = std::min(x0_, p.position[i].x()), x1_ = std::max(x1_, p.position[i].x());
    y0_ = std::min(y0_, p.position[i].y());
  }
  if (x0_ > x1_) x0_ = y0_ = -inf, x1_ = inf;  // no walls: no domain to leave
}

const Health& Monitor::check(const Solver& s, bool totals) {
  const Particles& p = s.particles();
  const Case& c = s.settings();
  const double n0 = s.lattice().n0, sound = s.context().sound_speed;
  const auto closest2 = s.closest_neighbour2();
  Health h;
  double worst_compression = -std::numeric_limits<double>::infinity();
  double closest = std::numeric_limits<double>::infinity(), speed2 = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.kind[i] != Kind::fluid) continue;
    const long k = static_cast<long>(i);
    const Vec2& r = p.position[i];
    const Vec2& v = p.velocity[i];
    if (!r.allFinite() || !v.allFinite() || !std::isfinite(p.number_density[i])) {
      if (h.non_finite++ == 0) h.non_finite_at = k;
      continue;
    }
    if (r.x() < x0_ || r.x() > x1_ || r.y() < y0_)  // open upwards (monitor.hpp)
      if (h.outside++ == 0) h.outside_at = k;
    const double compression = p.number_density[i] / n0 - 1.0;
    if (compression > worst_compression) worst_compression = compression, h.compression_at = k;
    if (closest2[i] < closest) closest = closest2[i], h.pair_at = k;
    speed2 = std::max(speed2, v.squaredNorm());
    if (!totals) continue;
    h.surface += p.free_surface[i] != 0;
    const double mass = c.rho * p.volume[i];
    h.kinetic_energy += 0.5 * mass * v.squaredNorm();
    h.potential_energy += mass * c.g * r.y();
    const double density = density_from_pressure(p.pressure[i], c.rho, sound, c.gamma);
    h.internal_energy += mass * tait_internal_energy(density / c.rho, sound, c.gamma);
    h.volume += mass / density;
  }
  if (totals) {  // the water frozen (scene.freeze) is still water, at rest
    h.volume += s.frozen_volume();
    h.potential_energy += s.frozen_potential_energy();
    h.internal_energy += s.frozen_internal_energy();
  }
  h.max_compression = h.compression_at >= 0 ? worst_compression : 0.0;
  h.min_pair_distance = h.pair_at >= 0 ? std::sqrt(closest) / c.l0 : 0.0;
  h.max_speed = std::sqrt(speed2);
  h_ = h;
  if (fresh_) worst_ = h, fresh_ = false;
  worst_.max_compression = std::max(worst_.max_compression, h.max_compression);
  if (h.pair_at >= 0 && (worst_.pair_at < 0 || h.min_pair_distance < worst_.min_pair_distance))
    worst_.min_pair_distance = h.min_pair_distance, worst_.pair_at = h.pair_at;
  worst_.max_speed = std::max(worst_.max_speed, h.max_speed);
  worst_.outside = std::max(worst_.outside, h.outside);
  return h_;
}

std::optional<std::string> Monitor::failure(const Solver& s) const {
  const Particles& p = s.particles();
  auto where = [&](long i, const std::string& cause) {
    const Vec2& r = p.position[static_cast<std::size_t>(i)];
    return "the run became unstable at t = " + number(s.time()) + " s (step " + std::to_string(s.steps()) +
           "): fluid particle " + std::to_string(i) + " at (" + number(r.x()) + ", " + number(r.y()) + ") m " +
           cause;
  };
  if (h_.non_finite > 0)
    return where(h_.non_finite_at, "has a non-finite position, velocity or number density (" +
                                       std::to_string(h_.non_finite) + " fluid particles)");
  if (h_.outside > 0)
    return where(h_.outside_at, "left the domain x in [" + number(x0_) + ", " + number(x1_) + "], y >= " +
                                    number(y0_) + " m (" + std::to_string(h_.outside) +
                                    " fluid particles outside)");
  if (h_.max_compression > limits_.max_compression)
    return where(h_.compression_at, "is compressed to n / n0 - 1 = " + number(h_.max_compression) +
                                        ", above monitor.max_compression = " + number(limits_.max_compression));
  if (h_.pair_at >= 0 && h_.min_pair_distance < limits_.min_pair_distance)
    return where(h_.pair_at, "has a neighbour " + number(h_.min_pair_distance) +
                                 " l0 away, closer than monitor.min_pair_distance = " +
                                 number(limits_.min_pair_distance) + " l0");
  return std::nullopt;
}

const std::vector<std::string>& Monitor::columns() {
  static const std::vector<std::string> names{
      "kinetic_energy", "potential_energy", "internal_energy", "volume", "max_compression",
      "min_pair_distance", "max_speed", "outside", "free_surface"};
  return names;
}

std::vector<std::optional<double>> Monitor::row() {
  const Health& w = fresh_ ? h_ : worst_;
  std::vector<std::optional<double>> r{h_.kinetic_energy, h_.potential_energy, h_.internal_energy,
                                       h_.volume, w.max_compression, w.min_pair_distance, w.max_speed,
                                       static_cast<double>(w.outside), static_cast<double>(h_.surface)};
  fresh_ = true;
  return r;
}

}  // namespace mpe
