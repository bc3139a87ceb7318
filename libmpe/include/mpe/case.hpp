#pragma once
// A case: the scene (fluid regions, fixed walls, seabed-motion bodies), the
// physics, the numerics (plug-ins by registry name), time and output.
// The TOML case file (case_file.hpp) and the C++ API fill the same struct.
#include <memory>
#include <string>
#include <vector>

#include "mpe/bed_shape.hpp"
#include "mpe/monitor.hpp"
#include "mpe/params.hpp"
#include "mpe/seabed_motion.hpp"

namespace mpe {

// A plug-in chosen by registry name, with its parameters.
struct PluginSpec {
  std::string type;
  Params params;
};

// Axis-aligned rectangle [x0, x1] x [y0, y1] (m).
struct Rect {
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;
};

struct BodySpec {
  double x_center = 0;  // initial position of the body centre (m)
  PluginSpec shape;     // from the bed-shape registry
  PluginSpec motion;    // from the seabed-motion registry
  // "rigid": a solid body sliding on the bed (Lee et al.'s bump), body-fitted
  // layers. "deforming": the bed itself deforms, y_bed = f(x - x_c - X(t))
  // (the seabed deformation of Hammack-type theory, Michele et al.): the
  // bed's own particles over the body's path move vertically with it, so a
  // smooth shape of any amplitude, even below l0, is carried without steps.
  std::string mode = "rigid";
  // Set directly from C++ or Python, these take the place of the specs.
  std::shared_ptr<BedShape> shape_object;
  std::shared_ptr<SeabedMotion> motion_object;
};

struct GaugeSpec {
  std::string name;
  double x = 0;                  // m
  std::string rule = "volume";  // one of gauge_rules (gauge.hpp)
};
inline const std::vector<std::string> gauge_rules{"volume", "top"};

struct Case {
  std::string name = "case";
  std::string base_dir = ".";  // relative data files (e.g. a tabulated motion) are read from here

  // physics
  double rho = 1000.0;             // kg/m^3
  double nu = 1.0e-6;              // m^2/s
  double g = 9.81;                 // m/s^2
  double gamma = 7.0;              // Tait exponent
  double sound_speed_factor = 5;   // c = k_c v_c, k_c >= 5 (method.md §3)
  // Density in the corrector's dt/rho grad p: "local" is the particle's own,
  // rho (1 + gamma p / (rho c^2))^(1/gamma) from its EOS pressure, which keeps
  // the column's weight on the bed; "reference" is rho itself.
  std::string momentum_density = "local";
  // Weight lambda of the minimum pressure in the pressure gradient (method.md
  // §4): p_hat_i = p_i - lambda (p_i - min_j p_j). 1 is the paper's form, 0
  // the plain p_j - p_i (unstable). The p_hat term pushes particles apart
  // where their spacing is uneven, with a strength of lambda (p_i - min p_j),
  // about lambda rho g r_e at rest: where a bed or a fill leaves the spacing
  // uneven, water at rest leans on its pressure to balance it, and moves
  // while it does (README, "The rest state").
  double min_pressure_weight = 0.5;
  // The correction matrix D_i^-1 in the pressure gradient (method.md §4):
  // false drops it, the plain MPS gradient, for comparison (stability tests).
  bool correction_matrix = true;

  // scene
  double depth = 0;                // still-water depth h (m)
  double l0 = 0;                   // particle spacing (m)
  double re_over_l0 = 3.1;         // r_e / l0
  std::vector<Rect> fluid;         // water at rest, filled with the lattice
  std::vector<Rect> walls;         // solid; only the layers the boundary needs are kept
  std::vector<BodySpec> bodies;

  // numerics
  PluginSpec kernel{"third_order", Params("kernel")};
  PluginSpec neighbours{"kdtree", Params("neighbours")};
  PluginSpec boundary{"extrapolated", Params("boundary")};
  PluginSpec free_surface{"two_criterion", Params("free_surface")};
  // The default damps particle-scale noise, not the resolved waves: the
  // filtered viscosity, with a weak artificial viscosity for what is violent
  // (README, "Still water, and the stabiliser chosen"), on fluid pairs only:
  // with the walls at rest in its sum it is a bed friction of about
  // alpha c r_e / 8, which took the Lee soliton's height from 0.51 to 0.46 h.
  // And a wall that stops a lone particle: one thrown alone at a wall carries
  // no pressure and meets none in the extrapolated wall, so a fluid particle
  // closer than l0/2 to a solid one loses the velocity that closes the pair
  // (no pair on the rest lattice is that close; a push out fed the seiche).
  std::vector<PluginSpec> stabilisers{
      {"filtered_viscosity", Params("stabiliser.0")},
      {"artificial_viscosity", Params("stabiliser.1").set("alpha", 0.02).set("walls", std::string("slip"))},
      {"pair_repulsion", Params("stabiliser.2")
                             .set("threshold", 0.5)
                             .set("partners", std::string("solid"))
                             .set("response", std::string("inelastic"))}};
  double dt = 0;                   // s; 0 chooses it from the Courant limits
  double courant = 0.3;            // c dt / l0 when dt is chosen
  // Where step 3 of method.md §7 takes the pressure: "predictor_corrector"
  // at r* = r^k + dt v* (method.md), or "symplectic" at r^k with the walls
  // at t^k (a symplectic Euler step, without the first-order damping of the
  // other: docs/validation_findings.md).
  std::string scheme = "predictor_corrector";
  double skin_over_l0 = 0.4;       // neighbour-list skin s / l0 (0: rebuild every step)
  // "staggered": every other row shifted by l0 / 2, the packing this scheme
  // keeps at rest (a square lattice rearranges into it, making noise);
  // "square": the plain lattice of method.md §1.
  std::string lattice = "staggered";
  // "hydrostatic": each water column filled to its top with rows compressed
  // to the EOS's hydrostatic state (the fill); "lattice": uncompressed rows.
  std::string start = "hydrostatic";
  // s of damped relaxation (bodies held still) before t = 0; < 0: 20
  // sqrt(h / g) (Solver's constructor says why).
  double settle_time = -1;
  // Damping time of the relaxation (s); < 0: sqrt(h / g) (critical for a
  // gravity mode 13 h long).
  double settle_damping = -1;
  // c dt / l0 of the relaxation's steps, [0, 1), never a smaller step than
  // the run's; 0: the run's own step. The larger step relaxes in a third fewer
  // steps; the last 3 settle_damping are taken at the run's step, so the
  // state handed to the run is its own step's equilibrium (without that
  // tail, at 0.5, the bed pressure rang 1.0-1.4 % off hydrostatic in the
  // rest state's tests, against 0.4-0.8 %).
  double settle_courant = 0.5;
  // Keep the relaxed state in the cache directory (MPE_CACHE_DIR, else
  // ~/.cache/mpe) and read it back when the same scene, numerics and library
  // relax again (see relaxation_cache.cpp for the key; a field that changes
  // the relaxation must be in it). The same numbers either way.
  bool settle_cache = true;
  // Scene economy (economy.hpp): with gauges (or a kept range), build only
  // the water whose waves can reach them and return from a cut by t_end;
  // false builds every rectangle whole.
  bool trim = true;
  // With trim: freeze the water the gauges can no longer see as the run
  // goes (economy.hpp); false keeps it moving to t_end.
  bool freeze = true;
  // An x-range [x0, x1] (m) measured besides the gauges (frames, profiles):
  // the economy keeps it as it keeps a gauge. Empty: the gauges alone.
  std::vector<double> keep;

  // time and output
  double t_end = 1.0;              // s
  double output_interval = 0.05;   // s between VTK frames (0: none but the first and last)
  double gauge_interval = 0;       // s between gauge samples (0: every step)
  // Checkpoints (checkpoint.hpp), DIR/checkpoint.bin replaced each time:
  // every checkpoint_interval s of flow (0: none) and every
  // checkpoint_wall_interval s of wall time (0: none); a run also writes one
  // at its end and when stopped.
  double checkpoint_interval = 0;
  double checkpoint_wall_interval = 600;
  // The stability monitor's limits: a run stops when one is passed.
  MonitorLimits monitor;
  std::vector<std::string> fields{"velocity", "pressure", "number_density", "kind",
                                  "free_surface"};
  std::vector<GaugeSpec> gauges;

  // The usual tank: a bed y <= 0 from x0 to x0 + length, vertical walls at both
  // ends up to wall_height, and water of the case's depth between them.
  void add_tank(double x0, double length, double wall_height);

  // Every value in the range the case file accepts (README, "Writing a
  // case"), the rectangles well formed: a CaseError naming the key (by its
  // case-file path) otherwise. The Solver calls it, so a case built in C++
  // or Python is held to the case file's rules.
  void validate() const;

  // The plug-ins (with their parameters) and the numerical parameters as one
  // text, numbers to the last bit: what a relaxed state depends on besides
  // the geometry, l0, the fluid's properties and c (the relaxation cache's
  // and the surface calibration's keys start with it).
  std::string numerics_key() const;
};

}  // namespace mpe
