#include "mpe/case.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "mpe/error.hpp"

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

std::string Case::numerics_key() const {
  std::string key = lattice + "|" + momentum_density + "|" + start + "|" + scheme;
  auto plugin = [&](const PluginSpec& s) {
    key += "|" + s.type;
    for (const auto& [k, v] : s.params.values()) key += "|" + k + "=" + to_string(v);
  };
  // Not the neighbour search: every search lists the same pairs, sorted
  // (tests/test_kernel.cpp), so the numbers do not depend on it.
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
