// Scene building (Solver's constructor calls these before the first step):
// walls as layers of the lattice, water filled column by column in
// hydrostatic equilibrium, bodies fitted, then the damped relaxation.
// The time step is solver.cpp.
#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <stdexcept>

#include "mpe/bed_shape.hpp"
#include "mpe/error.hpp"
#include "mpe/gauge.hpp"
#include "mpe/operators.hpp"
#include "mpe/seabed_motion.hpp"
#include "mpe/solver.hpp"

namespace mpe {

// ---------------------------------------------------------------------------
// What the schema cannot see: a scene whose numbers are each in range but
// that is physical nonsense together. Refused before anything is built.

namespace {
std::string num(double x) { return to_string(Params::Value(x)); }
}  // namespace

void Solver::check_scene() const {
  const double l0 = case_.l0;
  double x0 = INFINITY, x1 = -INFINITY;  // the water's x-range
  for (const Rect& r : case_.fluid) x0 = std::min(x0, r.x0), x1 = std::max(x1, r.x1);
  const std::string water = "the water's x-range [" + num(x0) + ", " + num(x1) + "] m";
  for (std::size_t b = 0; b < shapes_.size(); ++b) {
    const std::string ctx = "body." + std::to_string(b);
    const BedShape& f = *shapes_[b];
    const SeabedMotion& m = *motions_[b];
    const double xc = case_.bodies[b].x_center;
    const bool deforming = case_.bodies[b].mode == "deforming";
    double tallest = 0;  // of a rigid body
    for (int k = 0; !deforming && k <= 2000; ++k)
      tallest = std::max(tallest, f.surface(f.half_width() * (k / 1000.0 - 1)));
    // A rigid body's outer layer sits l0/2 inside its surface: below a
    // spacing of height it is not a spacing clear of the bed's top row (l0/2
    // under y = 0), and the body is bed roughness, not a shape. (Lee's bump
    // at h/8 is 1.3 l0 tall and still makes its soliton: docs/speed_accuracy.csv.)
    if (!deforming && !(f.half_width() > 0 && tallest >= l0))
      throw CaseError(ctx + " is " + num(tallest / l0) + " l0 tall at l0 = " + num(l0) +
                      " m: too thin for a rigid body, which needs at least one particle spacing over "
                      "its height (l0 <= " + num(tallest) + " m); make l0 smaller, or carry a "
                      "smooth shape on the bed with mode = \"deforming\"");
    // The run's path, sampled so that the body moves at most l0 / 4 between samples.
    const double t_end = std::max(case_.t_end, 0.0);
    const long samples = static_cast<long>(
        std::clamp(std::ceil(m.peak_speed() * t_end / (0.25 * l0)), 2000.0, 2e6));  // in double: no overflow
    for (long k = 0; k <= samples; ++k) {
      const double t = t_end * k / samples, X = m.displacement(t);
      const std::string when = k == 0 ? "at the start" : "at t = " + num(t) + " s (its motion drives it there)";
      if (!std::isfinite(X)) throw CaseError(ctx + ".motion gives a non-finite displacement at t = " + num(t) + " s");
      if (deforming) {
        // Only the bed's particles within the water deform: at the water's
        // ends the deformation would meet a wall that cannot follow it.
        const double at_end = std::max(std::abs(f.surface(x0 - xc - X)), std::abs(f.surface(x1 - xc - X)));
        if (at_end > 0.05 * l0)
          throw CaseError(ctx + " (deforming, x_center = " + num(xc) + " m) reaches the end of the water " +
                          when + ": the bed there is " + num(at_end / l0) +
                          " l0 high, where a wall cannot follow it (at most 0.05 l0); keep its shape inside " +
                          water + " for the whole run");
        continue;
      }
      const double a = xc + X - f.half_width(), c = xc + X + f.half_width();
      if (a < x0 || c > x1)
        throw CaseError(ctx + " spans [" + num(a) + ", " + num(c) + "] m " + when + ", outside " + water +
                        ": move its x_center, or end the run sooner ('time.end')");
      for (std::size_t k_wall = 0; k_wall < case_.walls.size(); ++k_wall) {
        const Rect& r = case_.walls[k_wall];
        if (r.y1 > 0 && r.y0 < tallest && r.x0 < c && r.x1 > a)
          throw CaseError(ctx + " spans [" + num(a) + ", " + num(c) + "] m " + when + " and overlaps the wall [" +
                          num(r.x0) + ", " + num(r.x1) + "] x [" + num(r.y0) + ", " + num(r.y1) +
                          "] m: move its x_center, or end the run sooner ('time.end')");
      }
    }
  }
  for (std::size_t g = 0; g < case_.gauges.size(); ++g) {
    const double x = case_.gauges[g].x;
    const std::string key = "'gauge." + std::to_string(g) + ".x' = " + num(x) + " (gauge '" + case_.gauges[g].name + "')";
    const bool wet = std::any_of(case_.fluid.begin(), case_.fluid.end(), [&](const Rect& r) {
      return x >= r.x0 && x <= r.x1;
    });
    if (!wet) throw CaseError(key + " is outside the water (fluid x-range [" + num(x0) + ", " + num(x1) + "])");
    for (std::size_t b = 0; b < shapes_.size(); ++b)
      if (case_.bodies[b].mode != "deforming" && shapes_[b]->height(x - case_.bodies[b].x_center) >= case_.depth)
        throw CaseError(key + " stands on body." + std::to_string(b) +
                        ", which is taller than the water there at the start: there is no surface to read");
  }
}

// ---------------------------------------------------------------------------
// Scene: walls as layers of the lattice (staggered or square), water filled
// column by column to its surface, bodies fitted.

void Solver::build_scene() {
  const double l0 = case_.l0, dx = lattice_.dx, dy = lattice_.dy;
  const int pressure_layers = boundary_->pressure_layers();
  // The boundary counts its layers in l0; rows closer than l0 (hexagonal)
  // need as many more as fill r_e, and shifted rows reach half a spacing
  // less far out: one more keeps every wall particle's support full.
  const int layers = pressure_layers + boundary_->dummy_layers() + (lattice_.shifted() ? 1 : 0) +
                     static_cast<int>(std::ceil(context_.re / dy - 0.1) - std::ceil(context_.re / l0 - 0.1));
  // Lattice nodes at ((i + 1/2) dx, (j + 1/2) dy); a rectangle holds the nodes
  // whose centre lies strictly inside it, from node lo(x0) to node hi(x1).
  // On a shifted packing the particles of odd rows are then placed dx/2
  // to the right of their node, walls and water alike.
  auto lo = [](double v, double d) { return static_cast<long>(std::floor(v / d - 0.5)) + 1; };
  auto hi = [](double v, double d) { return static_cast<long>(std::ceil(v / d - 0.5)) - 1; };
  // The node count first, in floating point: at a tiny l0 the indices below
  // would overflow a long.
  double ex0 = INFINITY, ex1 = -INFINITY, ey0 = INFINITY, ey1 = -INFINITY;
  for (const auto* rects : {&case_.fluid, &case_.walls})
    for (const Rect& r : *rects)
      ex0 = std::min(ex0, r.x0), ex1 = std::max(ex1, r.x1), ey0 = std::min(ey0, r.y0), ey1 = std::max(ey1, r.y1);
  if (!((ex1 - ex0) / dx * ((ey1 - ey0) / dy) <= 4e8))
    throw CaseError("the scene is too large for the lattice: over 4e8 nodes at 'scene.l0' = " +
                    to_string(Params::Value(l0)) + " m");
  long i0 = LONG_MAX, i1 = LONG_MIN, j0 = LONG_MAX, j1 = LONG_MIN;
  auto extend = [&](const Rect& r) {
    i0 = std::min(i0, lo(r.x0, dx));
    i1 = std::max(i1, hi(r.x1, dx));
    j0 = std::min(j0, lo(r.y0, dy));
    j1 = std::max(j1, hi(r.y1, dy));
  };
  for (const auto& r : case_.fluid) extend(r);
  for (const auto& r : case_.walls) extend(r);
  const long nx = i1 - i0 + 1, ny = j1 - j0 + 1;
  auto covers = [dx, dy](const Rect& r, long i, long j) {
    const double x = (i + 0.5) * dx, y = (j + 0.5) * dy;
    return x > r.x0 && x < r.x1 && y > r.y0 && y < r.y1;
  };
  std::vector<std::uint8_t> solid(nx * ny, 0);
  for (const auto& r : case_.walls)
    for (long i = std::max(i0, lo(r.x0, dx)); i <= std::min(i1, hi(r.x1, dx)); ++i)
      for (long j = std::max(j0, lo(r.y0, dy)); j <= std::min(j1, hi(r.y1, dy)); ++j)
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

  // Under a boundary that never reads a wall particle's own number density,
  // the bed is only as deep as the fluid's support reaches: a particle on the
  // bed sees rows down to r_e below it, on a deforming bed of slope s down to
  // r_e sqrt(1 + s^2) (the rows of the columns beside it stand up to s per
  // unit of x higher). Deeper rows are not built.
  double bed = INFINITY;
  for (const auto& r : case_.fluid) bed = std::min(bed, r.y0);
  const bool thin_bed = !boundary_->reads_wall_number_density();
  auto out_of_reach = [&](const Vec2& node, double slope) {
    return thin_bed && bed - node.y() >= context_.re * std::sqrt(1 + slope * slope);
  };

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
                      case_.bodies[b].shape.type + "' reaches " + to_string(Params::Value(slope)) +
                      ": use mode = \"rigid\"");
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
        const Vec2 p = lattice_.site(i + i0, j + j0) + Vec2(0.5 * dx, 0.5 * dy);
        if (d == 0 || taken[i * ny + j] || p.y() > 0 || p.x() <= water_x0 || p.x() >= water_x1 ||
            p.x() < xc + x_min - w || p.x() > xc + x_max + w || out_of_reach(p, slope))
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
    if (body_points.size() == first)  // check_scene refuses bodies this thin
      throw CaseError("body." + std::to_string(b) + " has no particles at l0 = " + to_string(Params::Value(l0)));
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
    for (long i = std::max(i0, lo(r.x0, dx)); i <= std::min(i1, hi(r.x1, dx)); ++i)
      for (long j = std::max(j0, lo(r.y0, dy)); j <= std::min(j1, hi(r.y1, dy)); ++j)
        if (covers(r, i, j) && !solid[(i - i0) * ny + (j - j0)]) is_fluid[(i - i0) * ny + (j - j0)] = 1;
  // Where the water of a run that starts on the bed begins: on a deforming
  // bed's surface, or on top of a rigid body.
  auto floor_at = [&](double x, double y_lo) {
    if (std::abs(y_lo) > 1e-9 * l0) return y_lo;
    double y = y_lo;
    for (std::size_t b = 0; b < shapes_.size(); ++b) {
      const double s = x - case_.bodies[b].x_center;
      y = deforming_[b] ? y + shapes_[b]->surface(s) : std::max(y, shapes_[b]->height(s));
    }
    return y;
  };
  // Each column's runs of fluid nodes, refilled from their floor to their top
  // with whole rows that fit exactly (fill_column): the free surface starts
  // at the top of the fluid regions, y = h in a tank, over bodies too.
  // Every column over a bed lower than 4 % of h keeps the bare bed's rows
  // (volumes down to 0.95 l0^2): no dislocation at all. Over a taller body
  // the row count must change somewhere, and it does where the body is
  // lowest (at 3 % of h: over the steeper flank higher up, the dislocation
  // is noisier).
  double highest = 0;
  for (long i = 0; i < nx; ++i) highest = std::max(highest, floor_at((i + i0 + 0.5) * dx, 0.0));
  const double min_volume = highest < 0.04 * case_.depth ? 0.95 : 0.97;
  std::vector<Cell> cells;
  for (long i = 0; i < nx; ++i) {
    const double x = (i + i0 + 0.5) * dx;
    for (long j = 0; j < ny; ++j) {
      if (!is_fluid[i * ny + j]) continue;
      long top = j;
      while (top + 1 < ny && is_fluid[i * ny + top + 1]) ++top;
      // The run's top: its fluid region's top where water ends there (so the
      // surface is at y = h whether or not h is a whole number of rows), or
      // the top node's edge under a wall.
      double y_top = (top + j0 + 1) * dy;
      if (!(top + 1 < ny && solid[i * ny + top + 1]))
        for (const auto& r : case_.fluid)
          if (covers(r, i + i0, top + j0) && std::abs(r.y1 - y_top) < dy) y_top = r.y1;
      fill_column((j + j0) * dy, floor_at(x, (j + j0) * dy), y_top + surface_offset_, min_volume, cells);
      for (const Cell& cell : cells) {
        // Rows counted from the top, as they line up across columns. (Where
        // the fit puts more rows than nodes, the lowest row then sits above
        // the wall's top row rather than in its hollows: so at l0 = h/40 in
        // the shipped tank. Shifting it into the hollows made still water
        // there four times as noisy: docs/validation_findings.md.)
        const bool odd = lattice_.shifted() && ((top + j0 - cell.row) & 1);
        const Vec2 p(x + (odd ? 0.5 * dx : 0.0), cell.y);
        if (near_body(p)) continue;
        particles_.add(p, Kind::fluid, -1, cell.volume);
        particles_.pressure.back() = cell.pressure;
      }
      j = top;
    }
  }
  for (long i = 0; i < nx; ++i)
    for (long j = 0; j < ny; ++j) {
      const int d = depth[i * ny + j];
      const Vec2 p = lattice_.site(i + i0, j + j0) + Vec2(0.5 * dx, 0.5 * dy);
      if (d == 0 || taken[i * ny + j] || out_of_reach(p, 0.0)) continue;
      particles_.add(p, d <= pressure_layers ? Kind::wall : Kind::dummy, -1, l0 * l0);
    }
  body_origin_.assign(particles_.size(), Vec2::Zero());
  for (std::size_t m = 0; m < body_points.size(); ++m) {
    particles_.add(body_points[m], body_kinds[m], body_index[m], l0 * l0);
    body_origin_.push_back(body_rest[m]);
  }
  if (particles_.count(Kind::fluid) == 0) throw CaseError("the fluid regions hold no particle at this l0");

  // Store the particles column by column (dx-wide columns, then y),
  // water, walls and bodies together: a particle's neighbours then lie
  // within a few hundred places of it in every array, and each thread's
  // share of a loop holds its share of the water.
  const std::size_t n = particles_.size();
  std::vector<std::pair<std::pair<long, double>, std::size_t>> key(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2& r = particles_.position[k];
    key[k] = {{static_cast<long>(std::floor(r.x() / dx - 0.25)), r.y()}, k};  // a shifted row sits dx/2 right
  }
  std::sort(key.begin(), key.end());
  auto permute = [&](auto& a) {
    auto b = a;
    for (std::size_t k = 0; k < n; ++k) a[k] = b[key[k].second];
  };
  permute(particles_.position), permute(particles_.velocity), permute(particles_.pressure);
  permute(particles_.number_density), permute(particles_.kind), permute(particles_.free_surface);
  permute(particles_.body), permute(particles_.volume), permute(body_origin_);
}

// A column of water from its floor y_lo (the bed, or a body on it) to its
// free top y_hi, in hydrostatic equilibrium (method.md §3), filled with
// whole rows that fit it exactly: particles of volume v l0^2, each row as
// far from the next as makes the number-density sum of a lattice of such
// rows (computed, not the continuum's) give the EOS density of the row's
// hydrostatic pressure. The row count is the nearest to the height and v
// absorbs the rest, so no column stands proud of the surface or short of
// it. (Rows aligned with the flat bed's and a lowest particle taking the
// remainder, of volume v/2 to 3v/2, were tried: over a body they made ten
// times the noise of this even spread.)
void Solver::fill_column(double y_base, double y_lo, double y_hi, double min_volume,
                         std::vector<Cell>& cells) const {
  const double l0 = case_.l0, height = y_hi - y_lo;
  cells.clear();
  if (height < 0.5 * l0) return;
  const double c = context_.sound_speed;
  const bool hydrostatic = case_.start == "hydrostatic", local = case_.momentum_density == "local";
  const double g = hydrostatic ? case_.g : 0.0;
  // Rows of particles of volume v l0^2, from the top down, until `rows`
  // are laid or the column's height is used up; returns the height covered
  // (or the fractional number of rows, for rows = LONG_MAX).
  auto stack = [&](double v, long rows, bool keep, double height) {
    double y = 0, p_top = 0;
    for (long k = 0; k < rows; ++k) {
      double cell = lattice_.dy, p = p_top;
      for (int it = 0; it < 3; ++it) {
        const double rho = local ? density_from_pressure(p, case_.rho, c, case_.gamma) : case_.rho;
        p = p_top + 0.5 * rho * g * cell;
        cell = lattice_.dy / row_compression(std::pow(1.0 + case_.gamma * p / (case_.rho * c * c), 1.0 / case_.gamma) / v);
      }
      if (keep) cells.push_back({y_hi - y - 0.5 * cell, v * l0 * l0, p, static_cast<int>(k)});
      y += cell;
      p_top = 2 * p - p_top;
      if (rows == LONG_MAX && y >= height) return (k + 1) - (y - height) / cell;
    }
    return y;
  };
  // Over a body, as many rows as over the bare bed while the volumes stay
  // above min_volume l0^2 (see build_scene): neighbouring columns' rows stay
  // in line (where the count changes, the packing has a dislocation, which
  // keeps moving at rest). 0.95 over low beds, since the bare column's own
  // volumes are up to 2 % off l0^2 (0.97 left study 1's bed, A = 0.025 h,
  // a row short at l0 = h/40).
  const double fractional = stack(1.0, LONG_MAX, false, height);
  long rows = std::max(1L, std::lround(fractional));
  if (y_lo > y_base) {
    const long bare = std::max(1L, std::lround(stack(1.0, LONG_MAX, false, y_hi - y_base)));
    rows = std::max(rows, std::min(bare, static_cast<long>(std::floor(fractional / min_volume))));
  }
  double v_lo = 0.5, v_hi = 2.0;
  for (int it = 0; it < 60; ++it) {
    const double v = 0.5 * (v_lo + v_hi);
    (stack(v, rows, false, height) < height ? v_lo : v_hi) = v;
  }
  stack(0.5 * (v_lo + v_hi), rows, true, height);
}

// The uniaxial compression s of the case's lattice (rows dy / s apart, dx
// along a row) whose number density is `ratio` n0: tabulated once from the
// kernel (at r_e = 3.1 l0 it grows 1.30 times as fast as the density).
double Solver::row_compression(double ratio) const {
  if (compression_table_.empty()) {
    const int m = static_cast<int>(std::ceil(2 * context_.re / lattice_.dy)) + 1;
    for (int k = 0; k <= 2000; ++k) {
      const double s = 0.6 + 0.6 * k / 2000.0;  // 0.6 .. 1.2
      double n = 0;
      for (int i = -m; i <= m; ++i)
        for (int j = -m; j <= m; ++j)
          if (i || j) n += kernel_->w(lattice_.site(i, j, s).norm());
      compression_table_.emplace_back(n / lattice_.n0, s);
    }
  }
  const auto& t = compression_table_;
  if (ratio <= t.front().first) return t.front().second;
  if (ratio >= t.back().first) return t.back().second;
  const auto it = std::lower_bound(t.begin(), t.end(), std::make_pair(ratio, 0.0));
  const auto& [n1, s1] = *it;
  const auto& [n0, s0] = *(it - 1);
  return s0 + (s1 - s0) * (ratio - n0) / (n1 - n0);
}

// Relaxation to the scheme's own equilibrium: steps with the bodies held
// still and the fluid's velocity damped with time constant tau
// (scene.settle_damping; default sqrt(h / g), critical for a gravity mode
// 13 h long), so the fill's small imbalances (at the bed, the walls and the
// top rows, where the lattice sums are one-sided) and the gravity modes
// they ring die out without ringing on; then the clock is reset and the
// velocities zeroed. courant > 0: steps of c dt / l0 = courant until the
// last 3 tau, which are the run's own (Case::settle_courant).
void Solver::settle(double duration, double tau, const RelaxationPoll& poll, double courant) {
  const double run_dt = dt_;
  const double fast_dt =
      courant > 0 ? std::max(run_dt, std::min(courant * case_.l0 / context_.sound_speed, 0.9 * dt_limit_)) : run_dt;
  const double fast_until = duration - 3 * tau;
  damping_ = true;
  while (time_ < duration) {
    dt_ = time_ < fast_until ? fast_dt : run_dt;
    const double keep = std::exp(-dt_ / tau);
    if (poll && steps_ % 32 == 0 && !poll(time_, duration)) {
      char at[96];
      std::snprintf(at, sizeof at, " (%.3g of %.3g s relaxed)", time_, duration);
      throw Stopped(std::string("stopped during the relaxation before t = 0") + at);
    }
    step();
    for (std::size_t i = 0; i < particles_.size(); ++i)
      if (particles_.kind[i] == Kind::fluid) particles_.velocity[i] *= keep;
  }
  damping_ = false;
  dt_ = run_dt;
  for (std::size_t i = 0; i < particles_.size(); ++i)
    if (particles_.kind[i] == Kind::fluid) particles_.velocity[i].setZero();
  time_ = 0;
  steps_ = 0;
  phases_ = PhaseSeconds{};  // a run's profile starts with the run
}

// How far the top row of a column filled to y_hi sinks while it relaxes (m):
// the top two rows carry p = 0 (the surface, and the clipped EOS one row
// down), so they sit closer than the fill puts them. The same for every
// column (it depends on the kernel, the lattice and the surface test, not on
// g, h or c), so it is measured once on a small tank with the case's
// numerics, and the fill adds it to every column's top: the relaxed surface
// then lies at the fluid regions' top, y = h. The same tank gives the
// gauges' offset: what their rule reads above that surface at rest (the
// relaxed top rows stand closer than the fill's: about 0.04 l0). Both
// cached per process, for the same probe only.
std::pair<double, double> Solver::surface_calibration(const Solver& s) {
  const Case& c = s.case_;
  const double l0 = c.l0, depth = std::min(c.depth, 16 * l0), width = 48 * l0;
  Case cal = c;
  cal.name = "surface offset";
  cal.fluid.clear();
  cal.walls.clear();
  cal.bodies.clear();
  cal.gauges.clear();
  cal.depth = depth;
  cal.add_tank(0.0, width, 2 * depth);
  cal.sound_speed_factor = s.context_.sound_speed / std::sqrt(c.g * depth);  // the case's c and dt
  cal.dt = s.dt_;
  cal.settle_time = 0;
  // Every number the probe runs with: the offsets are not scale-free (nu
  // and g set a particle Reynolds number), so a value kept for another l0
  // or dt made a run depend on which cases the process had run before.
  std::string key = c.numerics_key();
  for (double v : {c.rho, c.nu, c.g, l0, depth, cal.sound_speed_factor, s.dt_}) {
    char text[32];
    std::snprintf(text, sizeof text, "|%.17g", v);
    key += text;
  }
  static std::mutex mutex;
  static std::map<std::string, std::pair<double, double>> cache;  // offsets / l0
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (auto it = cache.find(key); it != cache.end()) return {it->second.first * l0, it->second.second * l0};
  }
  Solver probe(cal, true, {});
  auto surface = [&] {  // over the middle third, as a gauge reads it at rest: the top row + V / 2 l0
    double sum = 0;
    int count = 0;
    const auto& p = probe.particles_;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.kind[i] == Kind::fluid && p.position[i].y() > depth - l0 &&
          std::abs(p.position[i].x() - 0.5 * width) < width / 6)
        sum += p.position[i].y() + 0.5 * p.volume[i] / probe.lattice_.dx, ++count;
    return sum / count;
  };
  // The sink is the top rows' own acoustic relaxation, whatever damping the
  // case chose for its scene: critically damped, it is over in 10 h / c.
  const double c_probe = probe.context_.sound_speed;
  probe.settle(10 * depth / c_probe, 0.3 * depth / c_probe);
  const double rule = surface(), offset = depth - rule;
  std::vector<double> xs(16);
  for (std::size_t k = 0; k < xs.size(); ++k) xs[k] = 0.5 * width + (k - 7.5) / 16 * (width / 3);
  double read = 0;
  for (double y : WaveGauge::levels(probe.particles_, xs, l0, 0)) {
    if (std::isnan(y)) throw std::logic_error("surface calibration: a gauge of the relaxed tank gave no reading");
    read += y / xs.size();
  }
  std::lock_guard<std::mutex> lock(mutex);
  cache[key] = {offset / l0, (read - rule) / l0};
  return {offset, read - rule};
}

}  // namespace mpe
