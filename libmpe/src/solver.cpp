#include "mpe/solver.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "mpe/bed_shape.hpp"
#include "mpe/operators.hpp"
#include "mpe/seabed_motion.hpp"

namespace mpe {

namespace {

constexpr int kDim = 2;

std::string fmt(double x) { return to_string(Params::Value(x)); }

}  // namespace

Solver::~Solver() = default;

Solver::Solver(const Case& c) : case_(c) {
  if (!(c.l0 > 0)) throw CaseError("'scene.l0' must be > 0");
  if (!(c.depth > 0)) throw CaseError("'scene.depth' must be > 0");
  if (c.fluid.empty()) throw CaseError("the scene has no fluid region ('scene.fluid' or 'scene.tank')");
  if (c.re_over_l0 < 2.0 || c.re_over_l0 > 5.0)
    throw CaseError("'scene.re_over_l0' = " + fmt(c.re_over_l0) + " is out of range [2, 5]");
  if (c.momentum_density != "local" && c.momentum_density != "reference")
    throw CaseError("'physics.momentum_density' = \"" + c.momentum_density +
                    "\" is not one of: local, reference");
  if (c.sound_speed_factor < 5)
    throw CaseError("'physics.sound_speed_factor' = " + fmt(c.sound_speed_factor) +
                    " is out of range [5, 100] (method.md §3 needs k_c >= 5)");
  if (c.start != "hydrostatic" && c.start != "lattice")
    throw CaseError("'scene.start' = \"" + c.start + "\" is not one of: hydrostatic, lattice");
  if (!(c.settle_time >= 0)) throw CaseError("'scene.settle_time' must be >= 0");
  if (!(c.skin_over_l0 >= 0 && c.skin_over_l0 <= 2))
    throw CaseError("'neighbours.skin' = " + fmt(c.skin_over_l0) + " is out of range [0, 2] (in l0)");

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
    if (!(c.courant > 0 && c.courant < 1))
      throw CaseError("'time.courant' = " + fmt(c.courant) + " is out of range (0, 1)");
    dt_ = std::min(c.courant * c.l0 / context_.sound_speed, 0.9 * dt_limit_);
  }
  context_.dt = dt_;

  kernel_ = Registry<Kernel>::instance().create(c.kernel.type, c.kernel.params, context_);
  search_ = Registry<NeighbourSearch>::instance().create(c.neighbours.type, c.neighbours.params, context_);
  boundary_ = Registry<Boundary>::instance().create(c.boundary.type, c.boundary.params, context_);
  detector_ = Registry<FreeSurfaceDetector>::instance().create(c.free_surface.type,
                                                                c.free_surface.params, context_);
  for (const auto& s : c.stabilisers)
    stabilisers_.push_back(Registry<Stabiliser>::instance().create(s.type, s.params, context_));
  lattice_ = lattice_constants(*kernel_, c.l0);
  kernel_->tabulate();
  radius_ = context_.re + c.skin_over_l0 * c.l0;

  build_scene();

  const std::size_t n = particles_.size();
  body_X_.assign(motions_.size(), 0.0);
  body_u_.assign(motions_.size(), 0.0);
  r_star_.assign(n, Vec2::Zero());
  v_star_.assign(n, Vec2::Zero());
  accel_.assign(n, Vec2::Zero());
  shift_.assign(n, Vec2::Zero());
  built_at_.assign(n, Vec2::Zero());
  n_star_.assign(n, 0.0);

  for (const auto& s : stabilisers_)
    if (s->evolves_number_density()) {
      if (evolver_) throw CaseError("only one stabiliser may evolve the number density");
      evolver_ = s.get();
    }
  if (c.start == "hydrostatic") precompress();
  r_star_ = particles_.position;  // fixed walls keep these for good
  if (evolver_) {
    // The evolved number density starts from the state the start describes:
    // hydrostatic compression (pressure set by precompress) or none.
    for (std::size_t i = 0; i < particles_.size(); ++i)
      if (particles_.kind[i] == Kind::fluid)
        particles_.number_density[i] =
            lattice_.n0 / case_.rho *
            density_from_pressure(particles_.pressure[i], case_.rho, context_.sound_speed, case_.gamma);
  }
  if (c.settle_time > 0) settle(c.settle_time);
  // The state at t = 0: number density, pressure and surface flags of the start.
  r_star_ = particles_.position;
  update_neighbours(particles_.position);
  pressure_at_predicted(false);
}

// ---------------------------------------------------------------------------
// Scene: fluid on the square lattice, walls as lattice layers, bodies fitted.

void Solver::build_scene() {
  const double l0 = case_.l0;
  const int pressure_layers = boundary_->pressure_layers();
  const int layers = pressure_layers + boundary_->dummy_layers();
  // Lattice nodes at ((i + 1/2) l0, (j + 1/2) l0); a rectangle holds the nodes
  // whose centre lies strictly inside it, from node lo(x0) to node hi(x1).
  auto lo = [l0](double v) { return static_cast<long>(std::floor(v / l0 - 0.5)) + 1; };
  auto hi = [l0](double v) { return static_cast<long>(std::ceil(v / l0 - 0.5)) - 1; };
  long i0 = LONG_MAX, i1 = LONG_MIN, j0 = LONG_MAX, j1 = LONG_MIN;
  auto extend = [&](const Rect& r) {
    i0 = std::min(i0, lo(r.x0));
    i1 = std::max(i1, hi(r.x1));
    j0 = std::min(j0, lo(r.y0));
    j1 = std::max(j1, hi(r.y1));
  };
  for (const auto& r : case_.fluid) extend(r);
  for (const auto& r : case_.walls) extend(r);
  const long nx = i1 - i0 + 1, ny = j1 - j0 + 1;
  if (nx * ny > 400'000'000L) throw CaseError("the scene is too large for the lattice (over 4e8 nodes)");
  auto covers = [l0](const Rect& r, long i, long j) {
    const double x = (i + 0.5) * l0, y = (j + 0.5) * l0;
    return x > r.x0 && x < r.x1 && y > r.y0 && y < r.y1;
  };
  std::vector<std::uint8_t> solid(nx * ny, 0);
  for (const auto& r : case_.walls)
    for (long i = std::max(i0, lo(r.x0)); i <= std::min(i1, hi(r.x1)); ++i)
      for (long j = std::max(j0, lo(r.y0)); j <= std::min(j1, hi(r.y1)); ++j)
        if (covers(r, i, j)) solid[(i - i0) * ny + (j - j0)] = 1;

  // Chebyshev distance of each solid node to open space inside the scene's box
  // (8-neighbour breadth-first search): 1..P pressure layers, then dummies.
  std::vector<int> depth(nx * ny, 0);
  std::vector<long> front, next;
  for (long k = 0; k < nx * ny; ++k)
    if (!solid[k]) front.push_back(k);
  for (int d = 1; d <= layers && !front.empty(); ++d) {
    next.clear();
    for (long k : front) {
      const long i = k / ny, j = k % ny;
      for (long di = -1; di <= 1; ++di)
        for (long dj = -1; dj <= 1; ++dj) {
          const long a = i + di, b = j + dj;
          if (a < 0 || b < 0 || a >= nx || b >= ny) continue;
          const long q = a * ny + b;
          if (solid[q] && depth[q] == 0) {
            depth[q] = d;
            next.push_back(q);
          }
        }
    }
    std::swap(front, next);
  }

  // Bodies: body-fitted layers (rigid), or the bed's own particles over the
  // body's path (deforming), displaced to the body's initial shape.
  std::vector<Vec2> body_points, body_rest;
  std::vector<Kind> body_kinds;
  std::vector<int> body_index;
  std::vector<std::uint8_t> taken(nx * ny, 0);  // solid nodes a deforming bed took over
  double water_x0 = INFINITY, water_x1 = -INFINITY;
  for (const auto& r : case_.fluid) water_x0 = std::min(water_x0, r.x0), water_x1 = std::max(water_x1, r.x1);
  deforming_.assign(shapes_.size(), 0);
  for (std::size_t b = 0; b < shapes_.size(); ++b) {
    if (case_.bodies[b].mode != "deforming") continue;
    const std::string ctx = "body." + std::to_string(b);
    const BedShape& f = *shapes_[b];
    const double xc = case_.bodies[b].x_center, w = f.extent();
    // The bed's particles move with u f'(s) vertically: a steep flank would
    // make them jump, and a vertical one is no deformation at all.
    double slope = 0;
    for (int k = 0; k < 4000; ++k) {
      const double s = -w + 2 * w * k / 4000.0, ds = w / 4000.0;
      slope = std::max(slope, std::abs(f.surface(s + ds) - f.surface(s)) / ds);
    }
    if (!(slope <= 1.0))
      throw CaseError("'" + ctx + ".mode' = \"deforming\" needs a bed shape with slopes up to 1; '" +
                      case_.bodies[b].shape.type + "' reaches " + fmt(slope) + ": use mode = \"rigid\"");
    double x_min = 0, x_max = 0;  // travel over the run
    for (int k = 0; k <= 2000; ++k) {
      const double X = motions_[b]->displacement(case_.t_end * k / 2000.0);
      x_min = std::min(x_min, X), x_max = std::max(x_max, X);
    }
    deforming_[b] = 1;
    const std::size_t first = body_points.size();
    for (long i = 0; i < nx; ++i)
      for (long j = 0; j < ny; ++j) {
        const int d = depth[i * ny + j];
        const Vec2 p((i + i0 + 0.5) * l0, (j + j0 + 0.5) * l0);
        if (d == 0 || taken[i * ny + j] || p.y() > 0 || p.x() <= water_x0 || p.x() >= water_x1 ||
            p.x() < xc + x_min - w || p.x() > xc + x_max + w)
          continue;
        taken[i * ny + j] = 1;
        body_rest.push_back(p);
        body_points.push_back(p + Vec2(0.0, f.surface(p.x() - xc)));
        body_kinds.push_back(d <= pressure_layers ? Kind::msd : Kind::dummy);
        body_index.push_back(static_cast<int>(b));
      }
    if (body_points.size() == first)
      throw CaseError(ctx + " (deforming) has no bed particles under its path: is it outside the water?");
  }
  for (std::size_t b = 0; b < shapes_.size(); ++b) {
    if (deforming_[b]) continue;
    const double xc = case_.bodies[b].x_center;
    const std::size_t first = body_points.size();
    for (int k = 0; k < layers; ++k) {
      for (const Vec2& q : shapes_[b]->layer(k, l0)) {
        const Vec2 p(q.x() + xc, q.y());
        if (p.y() < 0.25 * l0) continue;  // the bed's own layers are below
        bool clash = false;
        for (std::size_t m = first; m < body_points.size() && !clash; ++m)
          clash = (body_points[m] - p).squaredNorm() < 0.36 * l0 * l0;
        if (clash) continue;
        body_points.push_back(p);
        body_rest.push_back(p);
        body_kinds.push_back(k < pressure_layers ? Kind::msd : Kind::dummy);
        body_index.push_back(static_cast<int>(b));
      }
    }
    if (body_points.size() == first)
      throw CaseError("body." + std::to_string(b) + " has no particles at l0 = " + fmt(l0) +
                      ": it is too thin for a rigid body (a Gaussian needs amplitude > 3/4 l0); make l0 "
                      "smaller, or carry a smooth shape on the bed with mode = \"deforming\"");
  }
  Vec2 lo_corner(INFINITY, INFINITY), hi_corner(-INFINITY, -INFINITY);
  for (const Vec2& q : body_points) {
    lo_corner = lo_corner.cwiseMin(q - Vec2(l0, l0));
    hi_corner = hi_corner.cwiseMax(q + Vec2(l0, l0));
  }
  auto near_body = [&](const Vec2& p) {
    for (std::size_t b = 0; b < shapes_.size(); ++b) {
      const double s = p.x() - case_.bodies[b].x_center;
      if (deforming_[b] ? p.y() < shapes_[b]->surface(s) : shapes_[b]->inside(s, p.y())) return true;
    }
    if ((p.array() < lo_corner.array()).any() || (p.array() > hi_corner.array()).any()) return false;
    for (const Vec2& q : body_points)
      if ((q - p).squaredNorm() < 0.5625 * l0 * l0) return true;  // closer than 0.75 l0
    return false;
  };

  // Fluid first (contiguous), then walls, then bodies.
  std::vector<std::uint8_t> is_fluid(nx * ny, 0);
  for (const auto& r : case_.fluid)
    for (long i = std::max(i0, lo(r.x0)); i <= std::min(i1, hi(r.x1)); ++i)
      for (long j = std::max(j0, lo(r.y0)); j <= std::min(j1, hi(r.y1)); ++j)
        if (covers(r, i, j) && !solid[(i - i0) * ny + (j - j0)]) is_fluid[(i - i0) * ny + (j - j0)] = 1;
  // Over a deforming bed raised by f, a column drops whole rows from the
  // bottom and the rest moves by the remainder, so that it starts on the bed.
  // The rows to drop are rounded with the error carried from column to
  // column: the water missing or in excess then alternates at the column
  // scale, where settling evens it out in a few steps, and adds up to less
  // than one particle over the bump (rounding each column alone would leave
  // a mound or a dip as wide as the bump).
  auto bed_rise = [&](double x) {
    double f = 0;
    for (std::size_t b = 0; b < shapes_.size(); ++b)
      if (deforming_[b]) f += shapes_[b]->surface(x - case_.bodies[b].x_center);
    return f;
  };
  double carry = 0;  // m of water height still to remove
  for (long i = 0; i < nx; ++i) {
    const double x = (i + i0 + 0.5) * l0, f = bed_rise(x);
    const long drop = std::max(0L, std::lround((f + carry) / l0));
    carry = f > 0 ? f + carry - drop * l0 : 0.0;
    long row = 0;  // fluid rows of this column from the bottom
    for (long j = 0; j < ny; ++j)
      if (is_fluid[i * ny + j]) {
        if (row++ < drop) continue;
        const Vec2 p(x, (j + j0 + 0.5) * l0 + f - drop * l0);
        if (!near_body(p)) particles_.add(p, Kind::fluid);
      }
  }
  for (long i = 0; i < nx; ++i)
    for (long j = 0; j < ny; ++j) {
      const int d = depth[i * ny + j];
      if (d == 0 || taken[i * ny + j]) continue;
      particles_.add(Vec2((i + i0 + 0.5) * l0, (j + j0 + 0.5) * l0),
                     d <= pressure_layers ? Kind::wall : Kind::dummy);
    }
  body_origin_.assign(particles_.size(), Vec2::Zero());
  for (std::size_t m = 0; m < body_points.size(); ++m) {
    particles_.add(body_points[m], body_kinds[m], body_index[m]);
    body_origin_.push_back(body_rest[m]);
  }
  if (particles_.count(Kind::fluid) == 0) throw CaseError("the fluid regions hold no particle at this l0");
}

// Compress each water column to the hydrostatic state of the EOS (method.md §3):
// row pressures follow from the weight of the rows above, row spacings from
// n / n0 = (1 + gamma p / (rho c^2))^(1/gamma).
void Solver::precompress() {
  const double l0 = case_.l0, c = context_.sound_speed;
  std::map<long, std::vector<std::size_t>> columns;
  for (std::size_t i = 0; i < particles_.size(); ++i)
    if (particles_.kind[i] == Kind::fluid)
      columns[std::lround(particles_.position[i].x() / l0 - 0.5)].push_back(i);
  for (auto& [col, ids] : columns) {
    std::sort(ids.begin(), ids.end(),
              [&](std::size_t a, std::size_t b) { return particles_.position[a].y() < particles_.position[b].y(); });
    // Split into contiguous runs (no gap over 1.5 l0); compress each run.
    std::size_t start = 0;
    while (start < ids.size()) {
      std::size_t end = start + 1;
      while (end < ids.size() &&
             particles_.position[ids[end]].y() - particles_.position[ids[end - 1]].y() < 1.5 * l0)
        ++end;
      double y = particles_.position[ids[start]].y() - 0.5 * l0;  // cell bottom
      for (std::size_t k = start; k < end; ++k) {
        // Rows above, not counting this one: the surface row carries p = 0
        // in the method (§6), and the column's equilibrium starts from there.
        const double above = static_cast<double>(end - 1 - k);
        const double p = case_.rho * case_.g * above * l0;
        const double ratio = std::pow(1.0 + case_.gamma * p / (case_.rho * c * c), 1.0 / case_.gamma);
        const double cell = l0 / ratio;
        particles_.position[ids[k]].y() = y + 0.5 * cell;
        particles_.pressure[ids[k]] = p;
        y += cell;
      }
      start = end;
    }
  }
}

// Damped steps with the bodies held still, then the clock is reset.
void Solver::settle(double duration) {
  const double tau = duration / 10;
  const double keep = std::exp(-dt_ / tau);
  damping_ = true;
  while (time_ < duration) {
    step();
    for (std::size_t i = 0; i < particles_.size(); ++i)
      if (particles_.kind[i] == Kind::fluid) particles_.velocity[i] *= keep;
  }
  damping_ = false;
  for (std::size_t i = 0; i < particles_.size(); ++i)
    if (particles_.kind[i] == Kind::fluid) particles_.velocity[i].setZero();
  time_ = 0;
  steps_ = 0;
}

// ---------------------------------------------------------------------------
// Neighbour lists: valid while every particle has moved less than skin/2.

void Solver::update_neighbours(std::span<const Vec2> positions) {
  const double half_skin = 0.5 * (radius_ - context_.re);
  bool rebuild = builds_ == 0 || half_skin <= 0;
  if (!rebuild) {
    double worst = 0;
    const long n = static_cast<long>(positions.size());
#pragma omp parallel for reduction(max : worst)
    for (long i = 0; i < n; ++i) worst = std::max(worst, (positions[i] - built_at_[i]).squaredNorm());
    rebuild = std::sqrt(worst) >= half_skin;
  }
  if (!rebuild) return;
  search_->build(positions, radius_, neighbours_);
  std::copy(positions.begin(), positions.end(), built_at_.begin());
  ++builds_;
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
      r_star_[i] = body_origin_[i] + Vec2(0.0, y_new);
      v_star_[i] = Vec2(0.0, (y_new - y_old) / dt_);
    } else {
      r_star_[i] = body_origin_[i] + Vec2(X[b], 0.0);
      v_star_[i] = Vec2(u[b], 0.0);
    }
    particles_.velocity[i] = v_star_[i];
  }
}

// ---------------------------------------------------------------------------
// The time step, method.md §7.

void Solver::step() {
  const double t_new = time_ + dt_;
  move_bodies(t_new);  // wall velocity over the step, body positions at t^{k+1}
  update_neighbours(particles_.position);
  predictor();                  // 1-2: v*, r*
  update_neighbours(r_star_);   // lists valid at r* (rebuilt if the skin is used up)
  pressure_at_predicted(true);  // 3: n*, EOS, surface test, wall pressure
  corrector();                  // 4-5: v^{k+1}, r^{k+1}
  time_ = t_new;
  ++steps_;
}

// 1. v* = v^k + dt [nu lap v + g + a_stab] at r^k;  2. r* = r^k + dt v*.
void Solver::predictor() {
  const long n = static_cast<long>(particles_.size());
  const auto& r = particles_.position;
  const auto& v = particles_.velocity;
  const Vec2 gravity(0.0, -case_.g);
  const double lap = 2.0 * kDim / (lattice_.lambda * lattice_.n0);
  const double re2 = context_.re * context_.re;
  const Kernel& kernel = *kernel_;
#pragma omp parallel for schedule(static)
  for (long i = 0; i < n; ++i) {
    if (particles_.kind[i] != Kind::fluid) {
      accel_[i].setZero();
      continue;
    }
    Vec2 sum = Vec2::Zero();
    for (int j : neighbours_.of(i)) {
      const double d2 = (r[j] - r[i]).squaredNorm();
      if (d2 >= re2) continue;
      sum += (v[j] - v[i]) * kernel.w2(d2);
    }
    accel_[i] = case_.nu * lap * sum + gravity;
  }
  const Configuration conf{r, particles_.kind, particles_.number_density, neighbours_, kernel, lattice_};
  for (const auto& s : stabilisers_) s->add_acceleration(conf, v, accel_);
#pragma omp parallel for schedule(static)
  for (long i = 0; i < n; ++i) {
    if (particles_.kind[i] != Kind::fluid) continue;  // walls: set by move_bodies
    v_star_[i] = v[i] + dt_ * accel_[i];
    r_star_[i] = r[i] + dt_ * v_star_[i];
  }
}

// 3. n* at r*, p from the EOS, then the surface test sets p = 0.
void Solver::pressure_at_predicted(bool evolve) {
  const long n = static_cast<long>(particles_.size());
  const double re2 = context_.re * context_.re, c = context_.sound_speed;
  const Kernel& kernel = *kernel_;
  auto& p = particles_.pressure;
  auto& n_eos = particles_.number_density;
#pragma omp parallel for schedule(static)
  for (long i = 0; i < n; ++i) {
    double sum = 0;
    for (int j : neighbours_.of(i)) {
      const double d2 = (r_star_[j] - r_star_[i]).squaredNorm();
      if (d2 < re2) sum += kernel.w2(d2);
    }
    n_star_[i] = sum;
    if (!evolver_ || particles_.kind[i] != Kind::fluid) n_eos[i] = sum;
  }
  const Configuration conf{r_star_, particles_.kind, n_star_, neighbours_, kernel, lattice_};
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
  const Configuration at_star{r_star_, particles_.kind, n_star_, neighbours_, kernel, lattice_};
  const bool local_density = case_.momentum_density == "local";
  const double c = context_.sound_speed;
  const double max_jump2 = case_.l0 * case_.l0;
  int bad = 0;
#pragma omp parallel for schedule(static) reduction(+ : bad)
  for (long i = 0; i < n; ++i) {
    if (particles_.kind[i] != Kind::fluid) continue;
    const Vec2 grad = pressure_gradient(at_star, p, i).gradient;
    const double rho_i = local_density ? density_from_pressure(p[i], case_.rho, c, case_.gamma) : case_.rho;
    v[i] = v_star_[i] - dt_ / rho_i * grad;
    r[i] = r[i] + dt_ * v[i];
    // Non-finite, or a jump of over l0 in one step (4x the Courant limit v dt / l0 < 0.25):
    // the scheme has broken down.
    const double jump2 = dt_ * dt_ * v[i].squaredNorm();
    if (!(jump2 < max_jump2) || !std::isfinite(r[i].x()) || !std::isfinite(r[i].y())) ++bad;
  }
  if (bad)
    throw RunError("the run became unstable at t = " + fmt(time_ + dt_) + " s (step " +
                   std::to_string(steps_ + 1) + "): " + std::to_string(bad) +
                   " fluid particles moved more than l0 in a step or became non-finite");
  // Bodies and walls take their positions at t^{k+1}.
#pragma omp parallel for schedule(static)
  for (long i = 0; i < n; ++i)
    if (particles_.kind[i] != Kind::fluid) r[i] = r_star_[i];

  bool any_shift = false;
  for (const auto& s : stabilisers_) any_shift = any_shift || s->shifts();
  if (!any_shift) return;
  const Configuration conf{r, particles_.kind, particles_.number_density, neighbours_, kernel, lattice_};
  for (const auto& s : stabilisers_) {
    if (!s->shifts()) continue;
    std::fill(shift_.begin(), shift_.end(), Vec2::Zero());
    s->shift(conf, v, particles_.free_surface, dt_, shift_);
#pragma omp parallel for schedule(static)
    for (long i = 0; i < n; ++i)
      if (particles_.kind[i] == Kind::fluid) r[i] += shift_[i];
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
