// mpe_still_water: the still-water acceptance (method.md §11) for each
// stabilisation choice, as a table. Prints the figures the README quotes:
//   mpe_still_water [cases/still_water.toml] [--only N]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "mpe/case_file.hpp"
#include "mpe/diagnostics.hpp"
#include "mpe/error.hpp"
#include "mpe/solver.hpp"

namespace {

struct Variant {
  const char* label;
  std::vector<std::string> overrides;
};

const std::vector<Variant> variants{
    {"default: artificial viscosity 0.1, extrapolated walls, local density", {}},
    {"as default, reference density in the corrector", {"physics.momentum_density=reference"}},
    {"artificial viscosity 1e-3 (paper), EOS walls",
     {"stabiliser=[{type=\"artificial_viscosity\",alpha=0.001}]", "boundary.type=wall_particles"}},
    {"artificial viscosity 0.02, extrapolated walls",
     {"stabiliser=[{type=\"artificial_viscosity\",alpha=0.02}]"}},
    {"artificial viscosity 0.05, extrapolated walls",
     {"stabiliser=[{type=\"artificial_viscosity\",alpha=0.05}]"}},
    {"artificial viscosity 0.1, EOS walls", {"boundary.type=wall_particles"}},
    {"artificial viscosity 0.02 + shifting",
     {"stabiliser=[{type=\"artificial_viscosity\",alpha=0.02},{type=\"shifting\"}]"}},
    {"artificial viscosity 0.02 + density diffusion",
     {"stabiliser=[{type=\"artificial_viscosity\",alpha=0.02},{type=\"density_diffusion\"}]"}},
    {"density diffusion alone", {"stabiliser=[{type=\"density_diffusion\"}]"}},
    {"shifting alone", {"stabiliser=[{type=\"shifting\"}]"}},
    {"as default, lattice start (no pre-compression)", {"scene.start=lattice"}},
    {"as default, lattice start and 0.5 s damped settling", {"scene.start=lattice", "scene.settle_time=0.5"}},
};

}  // namespace

int main(int argc, char** argv) {
  std::string file = "cases/still_water.toml";
  int only = -1;
  for (int a = 1; a < argc; ++a) {
    std::string arg = argv[a];
    if (arg == "--only" && a + 1 < argc)
      only = std::atoi(argv[++a]);
    else
      file = arg;
  }
  std::printf("| stabilisation | vrms / sqrt(gh) | vmax / sqrt(gh) | max level drift / l0 | bed pressure / rho g h |\n");
  std::printf("|---|---|---|---|---|\n");
  for (int v = 0; v < static_cast<int>(variants.size()); ++v) {
    if (only >= 0 && v != only) continue;
    const Variant& var = variants[v];
    try {
      const mpe::Case c = mpe::load_case(file, var.overrides);
      mpe::Solver s(c);
      const double sgh = std::sqrt(c.g * c.depth), l0 = c.l0;
      const double x0 = c.fluid[0].x0 + 0.2 * (c.fluid[0].x1 - c.fluid[0].x0);
      const double x1 = c.fluid[0].x1 - 0.2 * (c.fluid[0].x1 - c.fluid[0].x0);
      // Settled level: the mean over the second half; drift: the largest departure from it.
      std::vector<double> levels;
      try {
        while (s.time() < c.t_end - 1e-9) {
          s.step();
          if (s.time() > 0.25 * c.t_end && s.steps() % 500 == 0)
            levels.push_back(mpe::surface_level(s.particles(), x0, x1));
        }
      } catch (const mpe::RunError&) {
        std::printf("| %s | unstable: blew up at t = %.3f s | | | |\n", var.label, s.time());
        std::fflush(stdout);
        continue;
      }
      double settled = 0, drift = 0;
      for (double y : levels) settled += y / levels.size();
      for (double y : levels) drift = std::max(drift, std::abs(y - settled));
      const auto m = mpe::fluid_motion(s.particles());
      std::printf("| %s | %.4f | %.4f | %.3f | %.4f |\n", var.label, m.vrms / sgh, m.vmax / sgh,
                  drift / l0, mpe::bed_pressure(s.particles(), l0, x0, x1) / (c.rho * c.g * c.depth));
      std::fflush(stdout);
    } catch (const mpe::CaseError& e) {
      std::fprintf(stderr, "mpe_still_water: error: %s\n", e.what());
      return 2;
    }
  }
  return 0;
}
