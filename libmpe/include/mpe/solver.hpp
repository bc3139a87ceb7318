#pragma once
// The MPE time step (method.md §7) on a scene built from a Case.
#include <array>
#include <cmath>
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "mpe/boundary.hpp"
#include "mpe/case.hpp"
#include "mpe/checkpoint.hpp"
#include "mpe/economy.hpp"
#include "mpe/free_surface.hpp"
#include "mpe/kernel.hpp"
#include "mpe/neighbour_search.hpp"
#include "mpe/registry.hpp"
#include "mpe/stabiliser.hpp"

namespace mpe {

struct ParticleCounts {
  std::size_t fluid = 0, wall = 0, dummy = 0, msd = 0, total = 0;
};

// Wall seconds spent in each phase of step() since the last reset, for the
// benchmark (the clock is read a few times a step, nothing per particle).
struct PhaseSeconds {
  double neighbours = 0;        // the skin test and list rebuilds
  double bodies = 0;            // moving the bodies (step 0)
  double viscosity = 0;         // predictor: viscosity, gravity, stabilisers' accelerations (1-2)
  double density_surface = 0;   // number density, EOS, surface test, wall pressure (3)
  double pressure_gradient = 0; // corrector, and shifting stabilisers (4-5)
  double total() const { return neighbours + bodies + viscosity + density_surface + pressure_gradient; }
};

// Called every few dozen steps of the relaxation before t = 0 with the
// seconds relaxed so far and the relaxation's length (s); returning false
// stops it (the constructor throws Stopped).
using RelaxationPoll = std::function<bool(double relaxed, double duration)>;

class Solver {
 public:
  // Builds the scene and the plug-ins and relaxes the scene (see settle());
  // throws CaseError on bad input, before anything runs.
  explicit Solver(const Case& c, const RelaxationPoll& poll = {});
  // The scene of `c` in the state a checkpoint holds, to continue its run:
  // no relaxation, no calibration. Throws CaseError if the checkpoint was
  // written from another scene or numerics (fingerprint()); the case's end
  // time, output, gauges and checkpoint intervals may differ.
  Solver(const Case& c, const Checkpoint& from);
  ~Solver();

  // The state now, for write_checkpoint (its case_file and overrides empty).
  Checkpoint checkpoint() const;
  // Of everything the run's numbers depend on besides time: the fill
  // (kinds, bodies, volumes), the physics, the numerics (Case::numerics_key),
  // dt, the bodies' shapes and motions (those given as objects by their
  // position only).
  std::uint64_t fingerprint() const { return fingerprint_; }

  // One predictor-corrector step of size dt(). Throws RunError if the state
  // becomes non-finite.
  void step();

  double time() const { return time_; }
  long steps() const { return steps_; }
  double dt() const { return dt_; }
  const Particles& particles() const { return particles_; }
  const Case& settings() const { return case_; }
  const Lattice& lattice() const { return lattice_; }
  const PluginContext& context() const { return context_; }
  const Kernel& kernel() const { return *kernel_; }
  // The stabilisers that act: one of zero strength is left out (Stabiliser::inert).
  std::size_t stabiliser_count() const { return stabilisers_.size(); }
  ParticleCounts counts() const;
  // Scene economy: what was modelled of the case's scene (settings() is the
  // case as built, cut where economy().trimmed), and the whole scene's
  // particle counts (counts() when nothing was cut).
  const Economy& economy() const { return economy_; }
  const ParticleCounts& full_counts() const { return full_counts_; }
  // Freezing (economy.hpp): per particle, whether it is water frozen since
  // the start (its kind now wall or dummy); the freezes made so far; and
  // what the frozen water holds, fixed when it froze (its kinetic energy
  // is gone): volume (m^2 per m), potential and internal energy (J per m).
  std::span<const std::uint8_t> frozen() const { return frozen_; }
  const std::vector<Economy::Freeze>& freezes_made() const { return freezes_made_; }
  double frozen_volume() const { return frozen_totals_[0]; }
  double frozen_potential_energy() const { return frozen_totals_[1]; }
  double frozen_internal_energy() const { return frozen_totals_[2]; }
  // Particle-steps computed since the start (a resumed run: since its
  // start), not counting the particles a freeze left dormant.
  double particle_steps() const { return particle_steps_; }
  long neighbour_builds() const { return builds_; }
  // Refreshes of the movers' lists alone (see update_neighbours).
  long list_refreshes() const { return refreshes_; }
  // Listings of the sliding bodies' pairs in their own frames (see update_neighbours).
  long body_pair_listings() const { return body_listings_; }
  const NeighbourList& neighbours() const { return neighbours_; }
  // Rebuilds every list now, as when the skin is used up (the benchmark
  // times it; the lists are exact either way, so the numbers do not change).
  void rebuild_neighbours() {
    lists_stale_ = true;
    update_neighbours(particles_.position);
  }
  const PhaseSeconds& phase_seconds() const { return phases_; }
  void reset_phase_seconds() { phases_ = PhaseSeconds{}; }
  // Per particle, the squared distance to its closest neighbour (m^2) at the
  // last step's r* (r_e^2 if none within r_e, and for dummies), from the
  // number density's pass: the stability monitor's pair check.
  std::span<const double> closest_neighbour2() const { return closest2_; }
  // Largest fluid speed at the end of the last step (m/s).
  double max_fluid_speed() const;
  // The time-step limits of method.md §7 for this case (s): the smallest of
  // l0 / c, 0.25 l0 / v_c and 1e-3.
  double dt_limit() const { return dt_limit_; }
  // Seconds of relaxation before t = 0 and its damping time (s):
  // scene.settle_time and scene.settle_damping resolved.
  double settle_time() const { return settle_time_; }
  double settle_damping() const { return settle_damping_; }
  // Whether the relaxed state was read from the cache (scene.settle_cache).
  bool relaxed_from_cache() const { return relaxed_from_cache_; }
  // What the fill added to each column's top so that the relaxed surface is
  // at the fluid regions' top (m); 0 for the lattice start.
  double surface_offset() const { return surface_offset_; }
  // What the gauges' rule (gauge.hpp) reads above the relaxed surface at rest
  // (m), measured on the same tank; 0 without a relaxation.
  double gauge_offset() const { return gauge_offset_; }
  // Scripted initial conditions: puts the fluid particles (in their order in
  // particles()) at r with velocities v (m, m/s); the neighbour lists are
  // rebuilt at the next step. Throws CaseError unless r and v hold one
  // finite entry per fluid particle.
  void place_fluid(std::span<const Vec2> r, std::span<const Vec2> v);

 private:
  Solver(const Case& c, bool calibrating, const RelaxationPoll& poll, const Checkpoint* from = nullptr);
  std::uint64_t compute_fingerprint() const;
  static std::pair<double, double> surface_calibration(const Solver& s);  // {surface_offset, gauge_offset}
  void check_scene() const;  // physical nonsense the schema cannot see (scene.cpp)
  void build_scene();
  struct Cell {
    double y, volume, pressure;  // centre (m), m^2, Pa
    int row;                             // from the top of the column
  };
  void fill_column(double y_base, double y_lo, double y_hi, double min_volume, std::vector<Cell>& cells) const;
  double row_compression(double ratio) const;
  void settle(double duration, double tau, const RelaxationPoll& poll = {}, double courant = 0);
  void relax(const RelaxationPoll& poll);  // settle(), or its cached result (relaxation_cache.cpp)
  std::filesystem::path relaxation_file() const;
  bool load_relaxed(const std::filesystem::path& file);
  void save_relaxed(const std::filesystem::path& file);
  void update_neighbours(std::span<const Vec2> positions);
  bool refresh_lists(std::span<const Vec2> positions);
  void set_up_body_frames();
  void size_scratch();
  double body_displacement(std::span<const Vec2> positions, int b) const;
  bool list_body_pairs(std::span<const Vec2> positions);
  bool relist_rigid();
  std::span<const int> cut_to_support(std::span<const Vec2> r, long i);
  void move_bodies(double t_new);
  void freeze(const Economy::Freeze& f);             // freezing.cpp
  void move_frozen_edges(const Economy::Freeze& f);  // freezing.cpp
  void restore_frozen(const Checkpoint& from);       // freezing.cpp
  void predictor();
  template <bool Gradient, bool Fused>
  void viscosity_pass();
  void pressure_at_predicted(bool evolve);
  void corrector();

  Case case_;
  PluginContext context_;
  Lattice lattice_;
  std::unique_ptr<Kernel> kernel_;
  std::unique_ptr<NeighbourSearch> search_;
  std::unique_ptr<NeighbourSearch> mover_search_;  // the movers alone, for refreshes
  std::unique_ptr<Boundary> boundary_;
  std::unique_ptr<FreeSurfaceDetector> detector_;
  std::vector<std::unique_ptr<Stabiliser>> stabilisers_;
  std::vector<std::shared_ptr<BedShape>> shapes_;
  std::vector<std::shared_ptr<SeabedMotion>> motions_;

  Particles particles_;
  std::vector<Vec2> body_origin_;   // initial position of each body particle (index = particle)
  std::vector<std::uint8_t> deforming_;  // per body: the bed deforms (1) or the body slides (0)
  // scratch, sized once
  std::vector<Vec2> r_star_, v_star_, accel_, built_at_, shift_;
  std::vector<Vec2> r_next_;  // walls and bodies at t^{k+1} (move_bodies)
  bool symplectic_ = false;   // time.scheme
  std::vector<double> n_star_;
  std::vector<double> closest2_;  // see closest_neighbour2()
  std::vector<Vec2> pressure_weights_;  // the corrector's (p, V / l0^2): pressure_weights (operators.hpp)
  std::vector<Vec2> pair_factors_;      // the viscosity pass's (fluid, pair viscosity partner) as 0/1
  std::vector<Mat2> velocity_gradient_;  // at r^k; empty unless a stabiliser uses it
  std::vector<double> body_X_, body_u_;  // displacement and step velocity of each body
  NeighbourList neighbours_;  // r < r_e + skin, valid while the skin lasts
  NeighbourList near_;        // cut to r < r_e at the configuration being computed
  // Movers: particles that used up half their skin since the full build (see update_neighbours).
  std::vector<std::uint8_t> mover_, moved_;   // per particle: a mover; to be re-anchored now
  std::vector<Vec2> mover_at_;                 // a mover's anchor: its position at its last refresh
  std::vector<int> movers_;                    // their indices, ascending
  std::vector<int> merged_;                    // scratch for merging new movers into movers_
  std::vector<Vec2> mover_points_;             // their anchors, indexed by mover_search_
  std::vector<int> moving_, affected_;         // a refresh's re-anchored particles; the others it edits
  std::vector<std::uint8_t> affected_flag_;
  std::vector<std::uint64_t> edits_;  // particle << 32 | the re-anchored one it now lists, sorted
  std::vector<std::vector<int>> refresh_scratch_, kept_scratch_;  // per thread
  // Sliding (rigid) bodies: their pairs are listed in each body's own frame
  // (see update_neighbours).
  struct BodyFrame {
    std::vector<int> members;   // its particles, ascending
    std::vector<Vec2> points;   // their positions at X = 0, indexed by search
    std::unique_ptr<NeighbourSearch> search;
    Vec2 lo, hi;                // their bounding box at X = 0
  };
  std::vector<BodyFrame> frames_;          // per body; empty for a deforming bed
  std::vector<int> rigid_bodies_;          // the bodies that slide
  std::vector<std::uint8_t> rigid_;        // per particle: on a sliding body
  std::vector<int> rigid_particles_;       // their indices, ascending
  NeighbourList rigid_pairs_;              // per rigid particle (in that order): its rigid neighbours
  std::vector<double> listed_X_;           // per body: displacement when the body pairs were listed
  std::vector<Vec2> listed_at_;            // per other particle: its position then
  std::vector<std::uint8_t> listed_near_;  // ... within r_e + 2 skin of a sliding body's box then
  std::vector<std::uint8_t> holds_rigid_;  // ... its list holds rigid particles
  mutable std::vector<std::pair<double, double>> compression_table_;  // (n / n0, s) of row_compression
  double radius_ = 0;  // list radius r_e + skin
  double dt_ = 0, dt_limit_ = 0, time_ = 0;
  double settle_time_ = 0, settle_damping_ = 0, surface_offset_ = 0, gauge_offset_ = 0;
  long steps_ = 0, builds_ = 0, refreshes_ = 0, body_listings_ = 0;
  std::uint64_t fingerprint_ = 0;
  bool lists_stale_ = false;  // place_fluid moved particles: rebuild at the next step
  PhaseSeconds phases_;
  Economy economy_;
  ParticleCounts full_counts_;
  std::vector<Kind> fill_kind_;               // each particle's kind as the scene was built
  std::vector<std::uint8_t> frozen_;          // see frozen()
  std::vector<Economy::Freeze> freezes_made_;  // reserved for every planned freeze
  std::size_t next_freeze_ = 0;               // economy_.freezes[next_freeze_] is due next
  double frozen_x0_ = -INFINITY, frozen_x1_ = INFINITY;  // the water outside is frozen
  std::array<double, 3> frozen_totals_{};     // volume, potential, internal energy
  std::size_t dormant_ = 0;                   // particles a freeze made dummies
  double particle_steps_ = 0;
  bool damping_ = false;  // settling phase
  bool relaxed_from_cache_ = false;
  const Stabiliser* evolver_ = nullptr;  // the stabiliser that evolves n, if any
  const Stabiliser* fused_ = nullptr;    // the one whose pair viscosity the predictor's pass adds
  std::optional<PairViscosity> pair_viscosity_;
};

}  // namespace mpe
