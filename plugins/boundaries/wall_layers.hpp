#pragma once
// Layer counts shared by the wall-particle boundaries.
#include <cmath>

#include "mpe/params.hpp"
#include "mpe/registry.hpp"

namespace mpe {

struct WallLayers {
  int pressure = 2;
  int dummy = 2;
  // Dummy rows: every row within r_e of the deepest pressure layer, except one
  // at the very edge of the support (a row at 3 l0 for r_e = 3.1 l0 adds 1.5e-5 n0).
  static WallLayers from(const Params& p, const PluginContext& c) {
    WallLayers l;
    l.pressure = static_cast<int>(p.number("pressure_layers", 2, 2, 6));
    const int rows = static_cast<int>(std::ceil(c.re / c.l0 - 0.1)) - 1;
    l.dummy = static_cast<int>(p.number("dummy_layers", rows, 1, 8));
    return l;
  }
};

#define MPE_WALL_LAYER_DOCS                                                                   \
  {{"pressure_layers", "2", "pressure-carrying wall layers (2..6)"},                          \
   {"dummy_layers", "from r_e", "dummy layers behind them (1..8); default: full support"}}

}  // namespace mpe
