// mpe_still_water: still water (method.md §11, the accuracy issue's rest
// state) for each choice of start and stabilisation, as a table: the worst
// vrms, vmax and |eta| from h over the run. Prints the figures the README quotes:
//   mpe_still_water [cases/still_water.toml] [--only N] [--set KEY=VALUE ...]
// (--set is applied after each variant's own overrides, e.g. a body at rest
// in another case file, or one more change to every variant).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "mpe/case_file.hpp"
#include "mpe/diagnostics.hpp"
#include "mpe/error.hpp"
#include "mpe/gauge.hpp"
#include "mpe/solver.hpp"

namespace {

struct Variant {
  const char* label;
  std::vector<std::string> overrides;
};

const std::string av(double alpha) {
  return "{type=\"artificial_viscosity\",alpha=" + std::to_string(alpha) + "}";
}

const std::vector<Variant> variants{
    {"default: staggered fill, relaxation, minimum-pressure weight 0.5, filtered viscosity 0.05 + "
     "artificial viscosity 0.02 on fluid pairs + wall stop",
     {}},
    {"as default, square lattice", {"scene.lattice=square"}},
    {"as default, no relaxation", {"scene.settle_time=0"}},
    {"as default, uncompressed start (lattice) and relaxation", {"scene.start=lattice"}},
    {"as default, reference density in the corrector", {"physics.momentum_density=reference"}},
    {"as default, EOS walls", {"boundary.type=wall_particles"}},
    {"artificial viscosity 1e-3 (paper)", {"stabiliser=[" + av(0.001) + "]"}},
    {"artificial viscosity 0.02", {"stabiliser=[" + av(0.02) + "]"}},
    {"artificial viscosity 0.05", {"stabiliser=[" + av(0.05) + "]"}},
    {"artificial viscosity 0.1 (the former default)", {"stabiliser=[" + av(0.1) + "]"}},
    {"artificial viscosity 0.1 on the non-linear part (reconstruction)",
     {"stabiliser=[{type=\"artificial_viscosity\",alpha=0.1,reconstruction=\"linear\"}]"}},
    {"filtered viscosity 0.05 alone", {"stabiliser=[{type=\"filtered_viscosity\",coefficient=0.05}]"}},
    {"bulk viscosity 0.05 + artificial viscosity 0.02",
     {"stabiliser=[{type=\"bulk_viscosity\",coefficient=0.05}," + av(0.02) + "]"}},
    {"artificial viscosity 0.02 + shifting", {"stabiliser=[" + av(0.02) + ",{type=\"shifting\"}]"}},
    {"artificial viscosity 0.02 + density diffusion", {"stabiliser=[" + av(0.02) + ",{type=\"density_diffusion\"}]"}},
    {"artificial viscosity 0.02 + pair repulsion 0.8", {"stabiliser=[" + av(0.02) + ",{type=\"pair_repulsion\"}]"}},
    {"filtered viscosity 0.02 + artificial viscosity 0.02",
     {"stabiliser=[{type=\"filtered_viscosity\",coefficient=0.02}," + av(0.02) + "]"}},
    {"filtered viscosity 0.03 + artificial viscosity 0.02",
     {"stabiliser=[{type=\"filtered_viscosity\",coefficient=0.03}," + av(0.02) + "]"}},
    {"as default, minimum-pressure weight 1 (the paper's)", {"physics.min_pressure_weight=1"}},
    {"as default, minimum-pressure weight 0.3", {"physics.min_pressure_weight=0.3"}},
    {"as default, minimum-pressure weight 0.2", {"physics.min_pressure_weight=0.2"}},
    {"as default, minimum-pressure weight 0.1", {"physics.min_pressure_weight=0.1"}},
    // the default until the soliton's decay was traced to its bed friction
    {"as default, artificial viscosity with the walls at rest (walls = \"fixed\")",
     {"stabiliser=[{type=\"filtered_viscosity\"},{type=\"artificial_viscosity\",alpha=0.02,walls=\"fixed\"}]"}},
    // the time step (default c dt / l0 = 0.3)
    {"as default, Courant 0.5", {"time.courant=0.5"}},
    {"as default, Courant 0.6", {"time.courant=0.6"}},
    {"as default, Wendland C2 kernel", {"kernel.type=wendland"}},
    {"as default, hexagonal lattice", {"scene.lattice=hexagonal"}},
    {"as default, Wendland C2 kernel + pair repulsion 0.5",
     {"kernel.type=wendland",
      "stabiliser=[{type=\"filtered_viscosity\"},{type=\"artificial_viscosity\",alpha=0.02,walls=\"slip\"},"
      "{type=\"pair_repulsion\",threshold=0.5}]"}},
};

}  // namespace

int main(int argc, char** argv) {
  std::string file = "cases/still_water.toml";
  int only = -1;
  std::vector<std::string> extra;
  for (int a = 1; a < argc; ++a) {
    std::string arg = argv[a];
    if (arg == "--only" && a + 1 < argc)
      only = std::atoi(argv[++a]);
    else if (arg == "--set" && a + 1 < argc)
      extra.push_back(argv[++a]);
    else
      file = arg;
  }
  std::printf("| variant | vrms / sqrt(gh) | vmax / sqrt(gh) | max |eta| / l0 | bed pressure / rho g h |\n");
  std::printf("|---|---|---|---|---|\n");
  for (int v = 0; v < static_cast<int>(variants.size()); ++v) {
    if (only >= 0 && v != only) continue;
    const Variant& var = variants[v];
    try {
      std::vector<std::string> overrides = var.overrides;
      overrides.insert(overrides.end(), extra.begin(), extra.end());
      const mpe::Case c = mpe::load_case(file, overrides);
      mpe::Solver s(c);
      const auto gauges = mpe::make_gauges(c, s.gauge_offset());
      const double sgh = std::sqrt(c.g * c.depth), l0 = c.l0;
      const double x0 = c.fluid[0].x0 + 0.2 * (c.fluid[0].x1 - c.fluid[0].x0);
      const double x1 = c.fluid[0].x1 - 0.2 * (c.fluid[0].x1 - c.fluid[0].x0);
      // The worst of each over the run, sampled every 0.05 s; eta from h at the case's gauges.
      double vrms = 0, vmax = 0, eta = 0;
      auto sample = [&] {
        const auto m = mpe::fluid_motion(s.particles());
        vrms = std::max(vrms, m.vrms), vmax = std::max(vmax, m.vmax);
        for (const auto& g : gauges) {
          const auto e = g.elevation(s.particles());
          eta = std::max(eta, e ? std::abs(*e) : INFINITY);
        }
      };
      mpe::Cadence every{0.05};
      sample();
      try {
        while (s.time() < c.t_end - 1e-9) {
          s.step();
          if (every.due(s.time())) sample();
        }
      } catch (const mpe::RunError&) {
        std::printf("| %s | unstable: blew up at t = %.3f s | | | |\n", var.label, s.time());
        std::fflush(stdout);
        continue;
      }
      std::printf("| %s | %.4f | %.4f | %.3f | %.4f |\n", var.label, vrms / sgh, vmax / sgh, eta / l0,
                  mpe::bed_pressure(s.particles(), l0, x0, x1) / (c.rho * c.g * c.depth));
      std::fflush(stdout);
    } catch (const mpe::CaseError& e) {
      std::fprintf(stderr, "mpe_still_water: error: %s\n", e.what());
      return 2;
    }
  }
  return 0;
}
