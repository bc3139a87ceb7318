#include "mpe/case.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "mpe/error.hpp"
#include "mpe/monitor.hpp"

namespace mpe {

void Case::add_tank(double x0, double length, double wall_height) {
  // The wall thickness and the water rectangle depend on l0 and depth, so they
  // must be known first; a silent zero would build an empty or degenerate tank.
  auto fail = [](const std::string& what, double value) {
    std::ostringstream s;
    s.precision(12);
    s << "add_tank: " << what << " (got " << value << ")";
    throw CaseError(s.str());
  };
  if (!(l0 > 0) || !std::isfinite(l0)) fail("set l0 > 0 before adding a tank", l0);
  if (!(depth > 0) || !std::isfinite(depth)) fail("set depth > 0 before adding a tank", depth);
  if (!std::isfinite(x0)) fail("x0 must be finite", x0);
  if (!(length > 0) || !std::isfinite(length)) fail("length must be > 0", length);
  if (!(wall_height > depth) || !std::isfinite(wall_height))
    fail("wall_height must exceed the depth " + std::to_string(depth), wall_height);

  // 8 l0 is more than any boundary needs (2 wall + 3 dummy layers at r_e = 4 l0);
  // the scene builder keeps only the layers within reach of the fluid.
  const double T = 8.0 * l0;
  const double x1 = x0 + length;
  walls.push_back({x0 - T, x1 + T, -T, 0.0});          // bed, under both side walls
  walls.push_back({x0 - T, x0, -T, wall_height});      // left wall
  walls.push_back({x1, x1 + T, -T, wall_height});      // right wall
  fluid.push_back({x0, x1, 0.0, depth});
}

namespace {
std::string num(double x) {
  std::ostringstream s;
  s.precision(12);
  s << x;
  return s.str();
}
// lo <= x <= hi, the ends open where asked; NaN never passes.
void in_range(const std::string& key, double x, double lo, double hi, bool open_lo = false, bool open_hi = false) {
  const bool ok = (open_lo ? x > lo : x >= lo) && (open_hi ? x < hi : x <= hi);
  if (!ok)
    throw CaseError("'" + key + "' = " + num(x) + " is out of range " + (open_lo ? "(" : "[") + num(lo) + ", " +
                    num(hi) + (open_hi ? ")" : "]"));
}
void one_of(const std::string& key, const std::string& v, const std::vector<std::string>& names) {
  std::string list;
  for (const std::string& n : names) {
    if (v == n) return;
    list += (list.empty() ? "" : ", ") + n;
  }
  throw CaseError("'" + key + "' = \"" + v + "\" is not one of: " + list);
}
}  // namespace

void Case::validate() const {
  constexpr double big = 1e4;  // the case file's bound on lengths and times (m, s)
  if (name.empty()) throw CaseError("'name' must not be empty");
  in_range("physics.rho", rho, 1, 1e5);
  in_range("physics.nu", nu, 0, 1);
  in_range("physics.g", g, 0, 100);
  in_range("physics.gamma", gamma, 1, 20);
  in_range("physics.sound_speed_factor", sound_speed_factor, 5, 100);  // method.md §3 needs k_c >= 5
  in_range("physics.min_pressure_weight", min_pressure_weight, 0, 1);
  one_of("physics.momentum_density", momentum_density, {"local", "reference"});
  in_range("scene.depth", depth, 0, big, true);
  in_range("scene.l0", l0, 0, depth / 4, true);  // four particles over the depth at least
  in_range("scene.re_over_l0", re_over_l0, 2, 5);
  one_of("scene.lattice", lattice, {"staggered", "square", "hexagonal"});
  one_of("scene.start", start, {"hydrostatic", "lattice"});
  if (settle_time >= 0) in_range("scene.settle_time", settle_time, 0, 100);  // < 0: auto
  else if (!std::isfinite(settle_time)) throw CaseError("'scene.settle_time' must be a number (< 0: auto)");
  if (settle_damping > 0) in_range("scene.settle_damping", settle_damping, 0, 100, true);
  else if (!(settle_damping < 0)) throw CaseError("'scene.settle_damping' must be > 0 s (< 0: auto)");
  in_range("scene.settle_courant", settle_courant, 0, 1, false, true);  // 0: the run's step
  if (fluid.empty()) throw CaseError("the scene has no fluid region ('scene.fluid' or 'scene.tank')");
  auto rect = [&](const std::string& key, const Rect& r) {
    for (double v : {r.x0, r.x1, r.y0, r.y1})
      if (!std::isfinite(v)) throw CaseError("'" + key + "' has a non-finite corner");
    if (!(r.x1 > r.x0 && r.y1 > r.y0))
      throw CaseError("'" + key + "' = x [" + num(r.x0) + ", " + num(r.x1) + "], y [" + num(r.y0) + ", " +
                      num(r.y1) + "] must have x1 > x0 and y1 > y0");
  };
  for (std::size_t i = 0; i < fluid.size(); ++i) rect("scene.fluid." + std::to_string(i), fluid[i]);
  for (std::size_t i = 0; i < walls.size(); ++i) rect("scene.wall." + std::to_string(i), walls[i]);
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    in_range("body." + std::to_string(b) + ".x_center", bodies[b].x_center, -big, big);
    one_of("body." + std::to_string(b) + ".mode", bodies[b].mode, {"rigid", "deforming"});
  }
  if (!keep.empty()) {
    if (keep.size() != 2) throw CaseError("'scene.keep' must be [x0, x1] (m), got " + std::to_string(keep.size()) + " numbers");
    in_range("scene.keep.0", keep[0], -big, big);
    in_range("scene.keep.1", keep[1], keep[0], big, true);
  }
  in_range("neighbours.skin", skin_over_l0, 0, 2);
  in_range("time.end", t_end, 0, big, true);
  in_range("time.dt", dt, 0, 1e-3, false, true);  // method.md §7: dt < 1e-3 s
  if (dt == 0) in_range("time.courant", courant, 0, 1, true, true);
  one_of("time.scheme", scheme, {"predictor_corrector", "symplectic"});
  in_range("time.output_interval", output_interval, 0, big);
  in_range("time.gauge_interval", gauge_interval, 0, big);
  in_range("time.checkpoint_interval", checkpoint_interval, 0, big);
  in_range("time.checkpoint_wall_interval", checkpoint_wall_interval, 0, 1e6);
  mpe::validate(monitor);
  for (std::size_t i = 0; i < gauges.size(); ++i) {
    const std::string key = "gauge." + std::to_string(i);
    if (gauges[i].name.empty()) throw CaseError("'" + key + ".name' must not be empty");
    for (std::size_t k = 0; k < i; ++k)
      if (gauges[k].name == gauges[i].name)  // names head the columns of gauges.csv
        throw CaseError("'" + key + ".name' = \"" + gauges[i].name + "\" is used twice");
    in_range(key + ".x", gauges[i].x, -big, big);
    one_of(key + ".rule", gauges[i].rule, gauge_rules);
  }
}

std::string Case::numerics_key() const {
  std::string key = lattice + "|" + momentum_density + "|" + start + "|" + scheme;
  auto plugin = [&](const PluginSpec& s) {
    key += "|" + s.type;
    for (const auto& [k, v] : s.params.values()) key += "|" + k + "=" + to_string(v);
  };
  // Not the neighbour search: every search lists the same pairs, sorted
  // (tests/test_kernel.cpp), so the numbers do not depend on it.
  if (!correction_matrix) key += "|no_correction_matrix";  // the default's key as it always was
  for (const PluginSpec* s : {&kernel, &boundary, &free_surface}) plugin(*s);
  for (const PluginSpec& s : stabilisers) plugin(s);
  for (double v : {re_over_l0, min_pressure_weight, gamma, courant, skin_over_l0}) {
    char text[32];
    std::snprintf(text, sizeof text, "|%.17g", v);
    key += text;
  }
  return key;
}

}  // namespace mpe
