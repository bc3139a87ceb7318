// The time step of method.md §7 (step() and its passes) and the bodies'
// motion; the scene building is scene.cpp, the neighbour lists
// neighbour_lists.cpp.
#include "mpe/solver.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <tuple>

#include "mpe/bed_shape.hpp"
#include "mpe/operators.hpp"
#include "mpe/pack.hpp"
#include "mpe/seabed_motion.hpp"

namespace mpe {

namespace {

constexpr int kDim = 2;

// The viscosity pass's sums over a particle's pairs, in four lanes (pack::d4) or one.
template <class T>
struct ViscositySums {
  T sx{}, sy{}, px{}, py{}, gxx{}, gxy{}, gyx{}, gyy{}, dxx{}, dxy{}, dyy{}, count{};
  void add(const ViscositySums<pack::d4>& o) {  // the lanes in a fixed order
    for (auto [mine, theirs] : {std::pair{&sx, &o.sx}, {&sy, &o.sy}, {&px, &o.px}, {&py, &o.py},
                                {&gxx, &o.gxx}, {&gxy, &o.gxy}, {&gyx, &o.gyx}, {&gyy, &o.gyy},
                                {&dxx, &o.dxx}, {&dxy, &o.dxy}, {&dyy, &o.dyy}, {&count, &o.count}})
      *mine += pack::sum(*theirs);
  }
};

std::string fmt(double x) { return to_string(Params::Value(x)); }

}  // namespace

Solver::~Solver() = default;

Solver::Solver(const Case& c, const RelaxationPoll& poll) : Solver(c, false, poll) {}

Solver::Solver(const Case& c, const Checkpoint& from) : Solver(c, false, {}, &from) {}

Solver::Solver(const Case& c, bool calibrating, const RelaxationPoll& poll, const Checkpoint* from) : case_(c) {
  c.validate();
  symplectic_ = c.scheme == "symplectic";

  context_.l0 = c.l0;
  context_.re = c.re_over_l0 * c.l0;
  context_.depth = c.depth;
  context_.rho = c.rho;
  context_.g = c.g;
  context_.nu = c.nu;
  context_.gamma = c.gamma;
  context_.base_dir = c.base_dir;

  // Bodies first: their peak speed sets the speed of sound.
  for (std::size_t b = 0; b < c.bodies.size(); ++b) {
    const BodySpec& spec = c.bodies[b];
    shapes_.push_back(spec.shape_object ? spec.shape_object
                                        : std::shared_ptr<BedShape>(Registry<BedShape>::instance().create(
                                              spec.shape.type, spec.shape.params, context_)));
    motions_.push_back(spec.motion_object
                           ? spec.motion_object
                           : std::shared_ptr<SeabedMotion>(Registry<SeabedMotion>::instance().create(
                                 spec.motion.type, spec.motion.params, context_)));
  }
  // Scene economy (economy.hpp): the water the gauges need by t_end. A
  // resumed run is built as its checkpoint was, and refused if its new end
  // time or gauges need more.
  economy_ = plan_economy(c, shapes_, motions_);
  if (from) {
    const bool whole = !(from->modelled_x0 > economy_.full_x0 || from->modelled_x1 < economy_.full_x1);
    if (!whole && (economy_.x0 < from->modelled_x0 - 1e-9 || economy_.x1 > from->modelled_x1 + 1e-9))
      throw CaseError("the checkpoint's run modelled the water over x in [" + fmt(from->modelled_x0) + ", " +
                      fmt(from->modelled_x1) + "] m (scene.trim: what its gauges needed by its time.end); "
                      "these gauges and time.end = " + fmt(c.t_end) + " s need [" + fmt(economy_.x0) + ", " +
                      fmt(economy_.x1) + "] m: run the case again from the start (or with scene.trim = false)");
    economy_.trimmed = !whole;
    economy_.x0 = from->modelled_x0, economy_.x1 = from->modelled_x1;
    economy_.note = whole ? "resumed as its checkpoint was built: the whole scene"
                          : "resumed as its checkpoint was built: modelled x in [" + fmt(economy_.x0) + ", " +
                                fmt(economy_.x1) + "] m of [" + fmt(economy_.full_x0) + ", " +
                                fmt(economy_.full_x1) + "] m";
  }
  check_scene();
  double v_c = std::sqrt(c.g * c.depth);
  for (const auto& m : motions_) v_c = std::max(v_c, m->peak_speed());
  context_.sound_speed = c.sound_speed_factor * v_c;

  dt_limit_ = std::min({c.l0 / context_.sound_speed, 0.25 * c.l0 / v_c, 1e-3});
  if (c.dt > 0) {
    if (c.dt >= dt_limit_)
      throw CaseError("'time.dt' = " + fmt(c.dt) + " s breaks the time-step limit: dt must be < " +
                      fmt(dt_limit_) + " s (c dt / l0 < 1 with c = " + fmt(context_.sound_speed) +
                      " m/s, v_c dt / l0 < 0.25 with v_c = " + fmt(v_c) + " m/s, dt < 1e-3 s)");
    dt_ = c.dt;
  } else {
    dt_ = std::min(c.courant * c.l0 / context_.sound_speed, 0.9 * dt_limit_);
  }
  context_.dt = dt_;

  kernel_ = Registry<Kernel>::instance().create(c.kernel.type, c.kernel.params, context_);
  search_ = Registry<NeighbourSearch>::instance().create(c.neighbours.type, c.neighbours.params, context_);
  boundary_ = Registry<Boundary>::instance().create(c.boundary.type, c.boundary.params, context_);
  detector_ = Registry<FreeSurfaceDetector>::instance().create(c.free_surface.type,
                                                                c.free_surface.params, context_);
  for (const auto& s : c.stabilisers) {
    auto made = Registry<Stabiliser>::instance().create(s.type, s.params, context_);
    if (!made->inert()) stabilisers_.push_back(std::move(made));
  }
  lattice_ = lattice_constants(*kernel_, c.l0, packing_from_name(c.lattice));
  kernel_->tabulate();
  radius_ = context_.re + c.skin_over_l0 * c.l0;
  // The relaxation's defaults: 20 sqrt(h / g) damped at sqrt(h / g),
  // critical for a gravity mode 13 h long. The fill's imbalances at the bed,
  // walls and top rows die in a few acoustic periods, but they and the rows'
  // dislocations over a body ring gravity modes too, which the acoustic
  // relaxation (10 h / c damped at 0.3 h / c, the default without a rigid
  // body until 2026-12-21) left to the run (README, "The rest state").
  const double gravity_time = std::sqrt(c.depth / c.g);
  settle_time_ = c.settle_time >= 0 ? c.settle_time : 20 * gravity_time;
  settle_damping_ = c.settle_damping > 0 ? c.settle_damping : gravity_time;
  if (from)  // what the run was built with, not calibrated again
    surface_offset_ = from->surface_offset, gauge_offset_ = from->gauge_offset;
  else if (c.start == "hydrostatic" && settle_time_ > 0 && !calibrating)
    std::tie(surface_offset_, gauge_offset_) = surface_calibration(*this);

  if (economy_.trimmed) {  // the whole scene's particles first, for the report
    build_scene();
    full_counts_ = counts();
    particles_ = Particles{};
    case_ = trim_case(case_, economy_.x0, economy_.x1);
  }
  build_scene();
  if (!economy_.trimmed) full_counts_ = counts();
  fingerprint_ = compute_fingerprint();
  if (from && (from->fingerprint != fingerprint_ || from->position.size() != particles_.size()))
    throw CaseError("the checkpoint was written from another scene or numerics (" +
                    std::to_string(from->position.size()) + " particles against " +
                    std::to_string(particles_.size()) +
                    " here, or another geometry, l0, physics, plug-in, time step or body): resume with "
                    "the case and the --set values it was run with (only the end time, output, gauges "
                    "and checkpoint intervals may change)");

  const std::size_t n = particles_.size();
  fill_kind_ = particles_.kind;
  frozen_.assign(n, 0);
  freezes_made_.reserve(economy_.freezes.size() + (from ? from->freezes.size() / 3 : 0));
  body_X_.assign(motions_.size(), 0.0);
  body_u_.assign(motions_.size(), 0.0);
  r_star_.assign(n, Vec2::Zero());
  r_next_.assign(n, Vec2::Zero());
  v_star_.assign(n, Vec2::Zero());
  accel_.assign(n, Vec2::Zero());
  shift_.assign(n, Vec2::Zero());
  built_at_.assign(n, Vec2::Zero());
  mover_.assign(n, 0);
  moved_.assign(n, 0);
  affected_flag_.assign(n, 0);
  moving_.reserve(n);  // these three never reallocated in the time loop
  affected_.reserve(n);
  edits_.reserve(64 * static_cast<std::size_t>(n) / 10);
  mover_at_.assign(n, Vec2::Zero());
  movers_.reserve(n);  // these two never reallocated in the time loop
  merged_.reserve(n);
  mover_points_.reserve(n);
  mover_search_ = Registry<NeighbourSearch>::instance().create(c.neighbours.type, c.neighbours.params, context_);
  // Indexed once on every particle, so that its storage never has to grow
  // for the movers in the time loop (tests/test_allocation.cpp). Never
  // queried on these points: refresh_lists indexes the movers first.
  mover_search_->index(particles_.position);
  set_up_body_frames();
  n_star_.assign(n, 0.0);
  closest2_.assign(n, 0.0);
  pressure_weights_.assign(n, Vec2::Zero());
  pair_factors_.assign(n, Vec2::Zero());

  for (const auto& s : stabilisers_)
    if (s->uses_velocity_gradient()) velocity_gradient_.assign(n, Mat2::Zero());
  for (const auto& s : stabilisers_)
    if (!fused_ && (pair_viscosity_ = s->pair_viscosity())) fused_ = s.get();
  for (const auto& s : stabilisers_)
    if (s->evolves_number_density()) {
      if (evolver_) throw CaseError("only one stabiliser may evolve the number density");
      evolver_ = s.get();
    }
  r_star_ = r_next_ = particles_.position;  // fixed walls keep these for good
  if (evolver_) {
    // The evolved number density starts from the state the start describes:
    // hydrostatic compression (pressure set by precompress) or none.
    for (std::size_t i = 0; i < particles_.size(); ++i)
      if (particles_.kind[i] == Kind::fluid)
        particles_.number_density[i] =
            lattice_.n0 / case_.rho *
            density_from_pressure(particles_.pressure[i], case_.rho, context_.sound_speed, case_.gamma);
  }
  if (from) {
    particles_.position = from->position, particles_.velocity = from->velocity;
    particles_.pressure = from->pressure, particles_.number_density = from->number_density;
    particles_.free_surface = from->free_surface;
    time_ = from->time, steps_ = from->steps;
    r_star_ = r_next_ = particles_.position;
    restore_frozen(*from);
  } else if (settle_time_ > 0) {
    relax(poll);
  }
  // The state at t = 0: lists built afresh, number density, pressure and
  // surface flags of the start (the same whether relaxed now or read back).
  // A checkpoint's lists are built afresh too, but it keeps the n, p and
  // surface flags its step left: the next step reads them before it makes
  // its own.
  builds_ = refreshes_ = body_listings_ = 0;  // a run's counts start with the run
  particle_steps_ = 0;
  neighbours_.capacity = 0;                     // and its lists' capacity (grown as needed)
  if (!from) r_star_ = r_next_ = particles_.position;  // (a resumed run's: above)
  update_neighbours(particles_.position);
  if (!from) pressure_at_predicted(false);
}

Checkpoint Solver::checkpoint() const {
  Checkpoint c;
  c.fingerprint = fingerprint_;
  c.time = time_, c.steps = steps_;
  c.surface_offset = surface_offset_, c.gauge_offset = gauge_offset_;
  c.modelled_x0 = economy_.x0, c.modelled_x1 = economy_.x1;
  c.position = particles_.position, c.velocity = particles_.velocity;
  c.pressure = particles_.pressure, c.number_density = particles_.number_density;
  c.free_surface = particles_.free_surface;
  c.kind = particles_.kind;
  for (const Economy::Freeze& f : freezes_made_) c.freezes.insert(c.freezes.end(), {f.time, f.x0, f.x1});
  c.frozen_totals.assign(frozen_totals_.begin(), frozen_totals_.end());
  return c;
}

// near_ of particle i: its list cut to r < r_e at r, for the passes of one
// configuration, made by that configuration's first pass. The others then
// neither test the skin's pairs nor mispredict on them.
[[gnu::always_inline]] inline std::span<const int> Solver::cut_to_support(std::span<const Vec2> r, long i) {
  const double re2 = context_.re * context_.re;
  int* dst = near_.index.data() + static_cast<std::size_t>(i) * near_.capacity;
  int m = 0;
  const Vec2* const rp = r.data();
  const double xi = rp[i].x(), yi = rp[i].y();
  const std::span<const int> list = neighbours_.of(i);
  const int* const nb = list.data();
  const int count = static_cast<int>(list.size());
  int k = 0;
  // Branch-free: the skin's pairs are a fifth, at random. The distances four at a time (pack.hpp).
  for (; k + 4 <= count; k += 4) {
    const int j0 = nb[k], j1 = nb[k + 1], j2 = nb[k + 2], j3 = nb[k + 3];
    pack::d4 x, y;
    pack::load2(rp[j0].data(), rp[j1].data(), rp[j2].data(), rp[j3].data(), x, y);
    x -= xi, y -= yi;
    const auto in = x * x + y * y < re2;  // -1 or 0 in each lane
    dst[m] = j0, m -= static_cast<int>(in[0]);
    dst[m] = j1, m -= static_cast<int>(in[1]);
    dst[m] = j2, m -= static_cast<int>(in[2]);
    dst[m] = j3, m -= static_cast<int>(in[3]);
  }
  for (; k < count; ++k) {
    const int j = nb[k];
    const double x = rp[j].x() - xi, y = rp[j].y() - yi;
    dst[m] = j;
    m += x * x + y * y < re2;
  }
  near_.count[i] = m;
  return {dst, static_cast<std::size_t>(m)};
}

void Solver::move_bodies(double t_new) {
  if (motions_.empty()) return;
  const long n = static_cast<long>(particles_.size());
  auto& X = body_X_;
  auto& u = body_u_;
  for (std::size_t b = 0; b < motions_.size(); ++b) {
    const double t_old = t_new - dt_;
    const bool still = damping_;
    const double x_old = still ? 0.0 : motions_[b]->displacement(t_old);
    X[b] = still ? 0.0 : motions_[b]->displacement(t_new);
    u[b] = (X[b] - x_old) / dt_;  // mean velocity over the step, exact for any law
  }
#pragma omp parallel for
  for (long i = 0; i < n; ++i) {
    const int b = particles_.body[i];
    if (b < 0) continue;
    if (deforming_[b]) {
      // The bed's particle stays in its column and rides the moving shape.
      const BedShape& f = *shapes_[b];
      const double s = body_origin_[i].x() - case_.bodies[b].x_center;
      const double y_new = f.surface(s - X[b]), y_old = f.surface(s - (X[b] - u[b] * dt_));
      r_next_[i] = body_origin_[i] + Vec2(0.0, y_new);
      v_star_[i] = Vec2(0.0, (y_new - y_old) / dt_);
    } else {
      r_next_[i] = body_origin_[i] + Vec2(X[b], 0.0);
      v_star_[i] = Vec2(u[b], 0.0);
    }
    particles_.velocity[i] = v_star_[i];
  }
}

// ---------------------------------------------------------------------------
// The time step, method.md §7.

void Solver::place_fluid(std::span<const Vec2> r, std::span<const Vec2> v) {
  const std::size_t fluid = counts().fluid;
  if (r.size() != fluid || v.size() != fluid)
    throw CaseError("place_fluid: positions and velocities need one row per fluid particle (" +
                    std::to_string(fluid) + "), got " + std::to_string(r.size()) + " and " +
                    std::to_string(v.size()));
  for (std::size_t k = 0; k < fluid; ++k)
    if (!r[k].allFinite() || !v[k].allFinite())
      throw CaseError("place_fluid: row " + std::to_string(k) + " is not finite");
  std::size_t k = 0;
  for (std::size_t i = 0; i < particles_.size(); ++i)
    if (particles_.kind[i] == Kind::fluid) {
      particles_.position[i] = r[k];
      particles_.velocity[i] = v[k];
      ++k;
    }
  lists_stale_ = true;  // the skin test assumes small moves
}

void Solver::step() {
  using clock = std::chrono::steady_clock;
  auto t = clock::now();
  auto lap = [&t](double& phase) {
    const auto now = clock::now();
    phase += std::chrono::duration<double>(now - t).count();
    t = now;
  };
  // Scene economy: the water the gauges no longer see freezes (not in the
  // relaxation before t = 0).
  while (!damping_ && next_freeze_ < economy_.freezes.size() && economy_.freezes[next_freeze_].time <= time_)
    freeze(economy_.freezes[next_freeze_++]);
  const double t_new = time_ + dt_;
  move_bodies(t_new);  // wall velocity over the step, body positions at t^{k+1} (r_next_)
  lap(phases_.bodies);
  update_neighbours(particles_.position);
  lap(phases_.neighbours);
  predictor();                  // 1-2: v*, r* (r^k in the symplectic scheme)
  lap(phases_.viscosity);
  update_neighbours(r_star_);   // lists valid at r* (rebuilt if the skin is used up)
  lap(phases_.neighbours);
  pressure_at_predicted(true);  // 3: n*, EOS, surface test, wall pressure
  lap(phases_.density_surface);
  corrector();                  // 4-5: v^{k+1}, r^{k+1}
  lap(phases_.pressure_gradient);
  time_ = t_new;
  ++steps_;
  particle_steps_ += static_cast<double>(particles_.size() - dormant_);
}

// 1. v* = v^k + dt [nu lap v + g + a_stab] at r^k;  2. r* = r^k + dt v*, the
// bodies at t^{k+1}. The symplectic scheme takes the pressure where the
// step starts instead: r* = r^k for every particle, walls and bodies at t^k.
void Solver::predictor() {
  const long n = static_cast<long>(particles_.size());
  const auto& r = particles_.position;
  const auto& v = particles_.velocity;
  const bool gradient = !velocity_gradient_.empty();
  if (gradient && pair_viscosity_) viscosity_pass<true, true>();
  else if (gradient) viscosity_pass<true, false>();
  else if (pair_viscosity_) viscosity_pass<false, true>();
  else viscosity_pass<false, false>();
  Configuration conf{r, particles_.kind, particles_.number_density, near_, *kernel_, lattice_};
  if (gradient) conf.velocity_gradient = velocity_gradient_;
  for (const auto& s : stabilisers_)
    if (s.get() != fused_) s->add_acceleration(conf, v, accel_);
#pragma omp parallel for schedule(static)
  for (long i = 0; i < n; ++i) {
    if (particles_.kind[i] != Kind::fluid) {  // walls: velocity set by move_bodies
      r_star_[i] = symplectic_ ? r[i] : r_next_[i];
      continue;
    }
    v_star_[i] = v[i] + dt_ * accel_[i];
    r_star_[i] = symplectic_ ? r[i] : r[i] + dt_ * v_star_[i];
  }
}

// The predictor's pass over the pairs at r^k: accel_ = nu lap v + g, and on
// the same pairs the fluid velocity gradient (when a stabiliser reads it)
// and the pair viscosity of the stabiliser fused_. Makes near_ at r^k for
// fluid particles, the only ones the stabilisers' passes visit.
template <bool Gradient, bool Fused>
void Solver::viscosity_pass() {
  const long n = static_cast<long>(particles_.size());
  // Raw pointers and scalar sums: see pressure_gradient (operators.hpp).
  const Vec2* const r = particles_.position.data();
  const Vec2* const v = particles_.velocity.data();
  const Kind* const kind = particles_.kind.data();
  Vec2* const accel = accel_.data();
  Mat2* const velocity_gradient = velocity_gradient_.data();
  const double gy = -case_.g;
  const double nu_lap = case_.nu * 2.0 * kDim / (lattice_.lambda * lattice_.n0);
  const Kernel::Table w2 = kernel_->table();  // the lists below are cut to the support
  const PairViscosity pv = Fused ? *pair_viscosity_ : PairViscosity{};
  const double pv_scale = pv.coefficient / lattice_.n0;
  // The pair tests of a neighbour as 0/1 factors side by side (fluid; a
  // partner of the pair viscosity), so that four neighbours' are one paired
  // load (pack::load2). Kinds change when water freezes: filled every pass.
  Vec2* const factor = pair_factors_.data();
#pragma omp parallel for schedule(static)
  for (long i = 0; i < n; ++i)
    factor[i] = Vec2(kind[i] == Kind::fluid ? 1.0 : 0.0, pv.with[static_cast<int>(kind[i])] ? 1.0 : 0.0);
#pragma omp parallel for schedule(dynamic, kPairChunk)
  for (long i = 0; i < n; ++i) {
    if (kind[i] != Kind::fluid) {
      near_.count[i] = 0;
      accel[i].setZero();
      if (Gradient) velocity_gradient[i].setZero();
      continue;
    }
    const double xi = r[i].x(), yi = r[i].y(), ui = v[i].x(), wi = v[i].y();
    // One pair's terms, for four pairs (pack::d4) or one (double) at a time.
    auto add = [&](auto& s, auto x, auto y, auto du, auto dw, auto w, auto fluid, auto with) {
      using T = decltype(x);
      const T d2 = x * x + y * y;
      s.sx += du * w, s.sy += dw * w;
      T w_r2 = w / d2, w_q = T{};  // w / r^2 for the gradient, w / (r^2 (r^2 + eps)) for the pairs
      if constexpr (Gradient && Fused) {  // one division for both
        w_q = w / (d2 * (d2 + pv.eps)), w_r2 = (d2 + pv.eps) * w_q;
      } else if constexpr (Fused) {
        w_q = w / (d2 * (d2 + pv.eps));
      }
      if constexpr (Gradient) {  // for the stabilisers, over fluid pairs
        const T ex = fluid * w_r2 * x, ey = fluid * w_r2 * y;
        s.gxx += du * ex, s.gxy += du * ey, s.gyx += dw * ex, s.gyy += dw * ey;
        s.dxx += ex * x, s.dxy += ex * y, s.dyy += ey * y;
        s.count += fluid;
      }
      if constexpr (Fused) {
        const T vr = du * x + dw * y;
        const T f = with * (pv.all_pairs ? vr : pack::min(vr, T{})) * w_q;
        s.px += f * x, s.py += f * y;
      }
    };
    const std::span<const int> list = cut_to_support(particles_.position, i);
    const int* const nb = list.data();
    const int m = static_cast<int>(list.size());
    ViscositySums<pack::d4> s4;
    ViscositySums<double> s;
    int k = 0;
    for (; k + 4 <= m; k += 4) {
      const int a = nb[k], b = nb[k + 1], c = nb[k + 2], d = nb[k + 3];
      pack::d4 x, y, du, dw, fluid, with;
      pack::load2(r[a].data(), r[b].data(), r[c].data(), r[d].data(), x, y);
      pack::load2(v[a].data(), v[b].data(), v[c].data(), v[d].data(), du, dw);
      pack::load2(factor[a].data(), factor[b].data(), factor[c].data(), factor[d].data(), fluid, with);
      x -= xi, y -= yi, du -= ui, dw -= wi;
      add(s4, x, y, du, dw, pack::weight(w2, x * x + y * y), fluid, with);
    }
    for (; k < m; ++k) {
      const int j = nb[k];
      const double x = r[j].x() - xi, y = r[j].y() - yi;
      add(s, x, y, v[j].x() - ui, v[j].y() - wi, w2(x * x + y * y), factor[j].x(), factor[j].y());
    }
    s.add(s4);
    accel[i] = Vec2(nu_lap * s.sx + pv_scale * s.px, nu_lap * s.sy + gy + pv_scale * s.py);
    if constexpr (Gradient)
      velocity_gradient[i] = VelocityGradientSum{s.gxx, s.gxy, s.gyx, s.gyy, s.dxx,
                                                 s.dxy, s.dyy, static_cast<int>(s.count)}
                                 .gradient(lattice_.n0);
  }
}

// 3. n* at r*, p from the EOS, then the surface test sets p = 0.
void Solver::pressure_at_predicted(bool evolve) {
  const long n = static_cast<long>(particles_.size());
  const double c = context_.sound_speed;
  const Kernel& kernel = *kernel_;
  auto& p = particles_.pressure;
  auto& n_eos = particles_.number_density;
  const auto& volume = particles_.volume;
  const double inv_l0_2 = 1.0 / (case_.l0 * case_.l0);
  const Vec2* const rs = r_star_.data();
  const Kernel::Table w2 = kernel.table();
  const double re2 = context_.re * context_.re;
#pragma omp parallel for schedule(dynamic, kPairChunk)
  for (long i = 0; i < n; ++i) {
    // Each neighbour counts with its volume in l0^2 (1 on the lattice).
    // Dummies carry no pressure and take no part in the surface test: no list, n = 0.
    double sum = 0, d2_min = re2;  // and the closest neighbour, for the stability monitor
    if (particles_.kind[i] == Kind::dummy) near_.count[i] = 0;
    else {
      const double xi = rs[i].x(), yi = rs[i].y();
      const std::span<const int> list = cut_to_support(r_star_, i);
      const int* const nb = list.data();
      const int m = static_cast<int>(list.size());
      pack::d4 sum4{}, d2_min4 = pack::splat(re2);
      int k = 0;
      for (; k + 4 <= m; k += 4) {  // four at a time (pack.hpp)
        const int a = nb[k], b = nb[k + 1], c = nb[k + 2], d = nb[k + 3];
        pack::d4 x, y;
        pack::load2(rs[a].data(), rs[b].data(), rs[c].data(), rs[d].data(), x, y);
        x -= xi, y -= yi;
        const pack::d4 d2 = x * x + y * y;
        sum4 += pack::d4{volume[a], volume[b], volume[c], volume[d]} * pack::weight(w2, d2);
        d2_min4 = pack::min(d2_min4, d2);
      }
      for (; k < m; ++k) {
        const int j = nb[k];
        const double x = rs[j].x() - xi, y = rs[j].y() - yi, d2 = x * x + y * y;
        sum += volume[j] * w2(d2);
        d2_min = std::min(d2_min, d2);
      }
      sum += pack::sum(sum4);
      d2_min = std::min({d2_min, d2_min4[0], d2_min4[1], d2_min4[2], d2_min4[3]});
    }
    closest2_[i] = d2_min;
    n_star_[i] = sum * inv_l0_2;
    if (!evolver_ || particles_.kind[i] != Kind::fluid) n_eos[i] = n_star_[i];
  }
  const Configuration conf{r_star_, particles_.kind, n_star_, near_, kernel, lattice_};
  if (evolver_ && evolve) evolver_->evolve_number_density(conf, v_star_, dt_, n_eos);
#pragma omp parallel for schedule(static)
  for (long i = 0; i < n; ++i)
    p[i] = carries_pressure(particles_.kind[i]) ? tait_pressure(n_eos[i], lattice_.n0, case_.rho, c, case_.gamma)
                                                : 0.0;
  detector_->detect(conf, particles_.free_surface);
#pragma omp parallel for schedule(static)
  for (long i = 0; i < n; ++i)
    if (particles_.free_surface[i]) {
      p[i] = 0.0;
      // An evolved n must agree with p = 0, or a particle that leaves the
      // surface brings back whatever compression it drifted to there.
      if (evolver_ && particles_.kind[i] == Kind::fluid) n_eos[i] = std::min(n_eos[i], lattice_.n0);
    }
  for (const auto& s : stabilisers_) s->add_pressure(conf, v_star_, p);
  boundary_->wall_pressure(conf, Vec2(0.0, -case_.g), case_.rho, p);
}

// 4. v^{k+1} = v* - dt/rho <grad p> at r* (minimum pressure, correction matrix);
// 5. r^{k+1} = r^k + dt v^{k+1}.
void Solver::corrector() {
  const long n = static_cast<long>(particles_.size());
  const Kernel& kernel = *kernel_;
  const auto& p = particles_.pressure;
  auto& r = particles_.position;
  auto& v = particles_.velocity;
  const Configuration at_star{r_star_, particles_.kind, n_star_, near_, kernel, lattice_, particles_.volume};
  const bool local_density = case_.momentum_density == "local";
  const double c = context_.sound_speed;
  const double max_jump2 = case_.l0 * case_.l0;
  pressure_weights(at_star, p, pressure_weights_);
  int bad = 0;
#pragma omp parallel for schedule(dynamic, kPairChunk) reduction(+ : bad)
  for (long i = 0; i < n; ++i) {
    if (particles_.kind[i] != Kind::fluid) continue;
    const Vec2 grad =
        pressure_gradient(at_star, pressure_weights_, i, case_.min_pressure_weight, case_.correction_matrix).gradient;
    const double rho_i = local_density ? density_from_pressure(p[i], case_.rho, c, case_.gamma) : case_.rho;
    v[i] = v_star_[i] - dt_ / rho_i * grad;
    r[i] = r[i] + dt_ * v[i];
    // Non-finite, or a jump of over l0 in one step (4x the Courant limit v dt / l0 < 0.25):
    // the scheme has broken down.
    const double jump2 = dt_ * dt_ * v[i].squaredNorm();
    if (!(jump2 < max_jump2) || !std::isfinite(r[i].x()) || !std::isfinite(r[i].y())) ++bad;
  }
  if (bad) {
    long first = 0;  // the first of them, named in the message
    while (first < n && !(particles_.kind[first] == Kind::fluid &&
                          !(dt_ * dt_ * v[first].squaredNorm() < max_jump2 && r[first].allFinite())))
      ++first;
    throw RunError("the run became unstable at t = " + fmt(time_ + dt_) + " s (step " +
                   std::to_string(steps_ + 1) + "): fluid particle " + std::to_string(first) + " at (" +
                   fmt(r[first].x()) + ", " + fmt(r[first].y()) + ") m moved " +
                   fmt(dt_ * v[first].norm() / case_.l0) + " l0 in a step (" + std::to_string(bad) +
                   " fluid particles moved more than l0 in a step or became non-finite)");
  }
  // Bodies and walls take their positions at t^{k+1}.
#pragma omp parallel for schedule(static)
  for (long i = 0; i < n; ++i)
    if (particles_.kind[i] != Kind::fluid) r[i] = r_next_[i];

  Configuration conf{r, particles_.kind, particles_.number_density, neighbours_, kernel, lattice_};
  if (!symplectic_) conf.closest_neighbour2 = closest2_;  // r* is r^{k+1} to dt^2 grad p / rho
  for (const auto& s : stabilisers_) {
    if (!s->shifts() && !s->corrects_velocity()) continue;
    std::fill(shift_.begin(), shift_.end(), Vec2::Zero());
    if (s->shifts()) {
      s->shift(conf, v, particles_.free_surface, dt_, shift_);
#pragma omp parallel for schedule(static)
      for (long i = 0; i < n; ++i)
        if (particles_.kind[i] == Kind::fluid) r[i] += shift_[i];
    } else {
      s->correct_velocity(conf, v, dt_, shift_);
#pragma omp parallel for schedule(static)
      for (long i = 0; i < n; ++i)
        if (particles_.kind[i] == Kind::fluid) v[i] += shift_[i], r[i] += dt_ * shift_[i];
    }
    conf.closest_neighbour2 = {};  // the particles have moved since r*
  }
}

ParticleCounts Solver::counts() const {
  ParticleCounts c;
  c.fluid = particles_.count(Kind::fluid);
  c.wall = particles_.count(Kind::wall);
  c.dummy = particles_.count(Kind::dummy);
  c.msd = particles_.count(Kind::msd);
  c.total = particles_.size();
  return c;
}

double Solver::max_fluid_speed() const {
  double m = 0;
  for (std::size_t i = 0; i < particles_.size(); ++i)
    if (particles_.kind[i] == Kind::fluid) m = std::max(m, particles_.velocity[i].squaredNorm());
  return std::sqrt(m);
}

}  // namespace mpe
