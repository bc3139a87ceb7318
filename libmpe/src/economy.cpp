#include "mpe/economy.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "mpe/registry.hpp"

namespace mpe {

namespace {

std::string metres(double x) {
  char s[32];
  std::snprintf(s, sizeof s, "%.4g", x);
  return s;
}

bool inside(const Rect& r, double x, double y) { return x > r.x0 && x < r.x1 && y > r.y0 && y < r.y1; }

// A source of waves: x in [lo_k, hi_k] at the sample times t_k.
struct Source {
  std::vector<double> lo, hi;
};

}  // namespace

Economy plan_economy(const Case& c, const std::vector<std::shared_ptr<BedShape>>& shapes,
                     const std::vector<std::shared_ptr<SeabedMotion>>& motions) {
  Economy e;
  e.full_x0 = INFINITY, e.full_x1 = -INFINITY;
  double top = -INFINITY, bottom = INFINITY;
  for (const Rect& r : c.fluid)
    e.full_x0 = std::min(e.full_x0, r.x0), e.full_x1 = std::max(e.full_x1, r.x1), top = std::max(top, r.y1),
    bottom = std::min(bottom, r.y0);
  e.x0 = e.full_x0, e.x1 = e.full_x1;
  if (!c.trim) return e.note = "scene.trim = false: the whole scene", e;
  if (c.gauges.empty() && c.keep.empty()) return e.note = "no gauges: the whole scene", e;

  // Sample times: a body moves at most l0 between them (and the bound below
  // widens each source by that much).
  double peak = 0;
  for (const auto& m : motions) peak = std::max(peak, m->peak_speed());
  const long K = static_cast<long>(std::clamp(std::ceil(peak * c.t_end / c.l0), 200.0, 1e5));
  std::vector<double> t(K + 1);
  for (long k = 0; k <= K; ++k) t[k] = c.t_end * k / K;
  const double slack = peak * c.t_end / K;

  std::vector<Source> sources;
  for (std::size_t b = 0; b < shapes.size(); ++b) {
    if (!(motions[b]->peak_speed() > 0)) continue;  // a body held still is part of the water at rest
    const BedShape& f = *shapes[b];
    // A deforming bed's tail is below 1e-6 of its peak only far out (4.1
    // sigma for a Gaussian); what it radiates from where it is below 1e-3 of
    // the peak is of that order of the waves, under any gauge's resolution.
    double w = f.half_width();
    if (c.bodies[b].mode == "deforming") {
      const double peak_height = std::max(std::abs(f.surface(0)), 1e-300);
      w = 0;
      for (int k = 4000; k >= 0; --k) {
        const double s = f.extent() * k / 4000.0;
        if (std::max(std::abs(f.surface(s)), std::abs(f.surface(-s))) >= 1e-3 * peak_height) {
          w = s + f.extent() / 4000.0;
          break;
        }
      }
    }
    Source s;
    for (double tk : t) {
      const double X = c.bodies[b].x_center + motions[b]->displacement(tk);
      s.lo.push_back(X - w - slack), s.hi.push_back(X + w + slack);
    }
    sources.push_back(std::move(s));
  }
  // Water the fill leaves out of balance: a region whose top is not the
  // still-water level slumps everywhere; a side that ends in air, at that side.
  const double tol = 0.5 * c.l0;
  auto covered = [&](double x, double y) {
    for (const Rect& r : c.walls)
      if (inside(r, x, y)) return true;
    for (const Rect& r : c.fluid)
      if (inside(r, x, y)) return true;
    return false;
  };
  const std::size_t bodies = sources.size();
  for (const Rect& r : c.fluid) {
    if (std::abs(r.y1 - c.depth) > tol) {
      sources.push_back({std::vector<double>(K + 1, r.x0), std::vector<double>(K + 1, r.x1)});
      continue;
    }
    for (double x : {r.x0, r.x1}) {
      const double out = x == r.x0 ? x - tol : x + tol;
      bool open = false;
      for (int k = 0; k < 8 && !open; ++k) open = !covered(out, r.y0 + (k + 0.5) * (r.y1 - r.y0) / 8);
      if (open) sources.push_back({std::vector<double>(K + 1, x), std::vector<double>(K + 1, x)});
    }
  }
  if (sources.empty()) return e.note = "nothing forces the water: the whole scene", e;

  // Water that slumps spreads as a dam break, whose front (Ritter's) runs
  // at 2 sqrt(g H): faster than any wave a body makes.
  e.signal_speed = (sources.size() > bodies ? 2.0 : 1.5) * std::sqrt(c.g * (top - std::min(bottom, 0.0)));
  const double cg = e.signal_speed;
  // The gauges read the water within a few spacings, and a wall reaches r_e
  // into it: the cut keeps 2 r_e more. Around a source the flow that does
  // not propagate (the impulsive start's, the evanescent modes) decays as
  // exp(-pi |x| / 2h) at worst: 4 h of water on either side keeps it to 0.2 %.
  const double pad = 2 * c.re_over_l0 * c.l0, near = std::max(4 * c.depth, pad);
  double g_lo = INFINITY, g_hi = -INFINITY;
  for (const GaugeSpec& g : c.gauges) g_lo = std::min(g_lo, g.x), g_hi = std::max(g_hi, g.x);
  if (!c.keep.empty()) g_lo = std::min(g_lo, c.keep[0]), g_hi = std::max(g_hi, c.keep[1]);
  // The smallest range that keeps every path source -> cut -> gauge long enough.
  double x0 = g_lo - pad, x1 = g_hi + pad;
  for (const Source& s : sources)
    for (long k = 0; k <= K; ++k) {
      const double reach = cg * (c.t_end - t[k]);
      x0 = std::min({x0, s.lo[k] - near, 0.5 * (s.lo[k] + g_lo - reach) - pad});
      x1 = std::max({x1, s.hi[k] + near, 0.5 * (s.hi[k] + g_hi + reach) + pad});
    }
  // A cut that saves less than 5 % of the water's length is not worth a wall.
  const double worth = std::max(4 * c.l0, 0.05 * (e.full_x1 - e.full_x0));
  const bool cut0 = x0 > e.full_x0 + worth, cut1 = x1 < e.full_x1 - worth;
  if (!cut0 && !cut1) {
    e.note = "the gauges' reach by time.end (" + metres(c.t_end) + " s at " + metres(cg) +
             " m/s) covers the whole scene";
  } else {
    e.trimmed = true;
    e.x0 = cut0 ? x0 : e.full_x0, e.x1 = cut1 ? x1 : e.full_x1;
    e.note = "modelled x in [" + metres(e.x0) + ", " + metres(e.x1) + "] m of [" + metres(e.full_x0) + ", " +
             metres(e.full_x1) + "] m: beyond it nothing reaches a gauge and returns by time.end (" +
             metres(c.t_end) + " s at " + metres(cg) + " m/s); scene.trim = false builds it whole";
  }

  // Freezing: the edges allowed at each t_k (economy.hpp), every source's
  // extent from t_k on taken from the samples after it. A freeze is itself
  // a source: the water beside a new wall adjusts to it, and what does not
  // propagate of that decays over a few depths, so the edge keeps `near`
  // from the gauges besides the reach.
  e.sample_time = t;
  e.allowed_x0.assign(K + 1, 0.0), e.allowed_x1.assign(K + 1, 0.0);
  double future_lo = INFINITY, future_hi = -INFINITY;
  for (long k = K; k >= 0; --k) {
    for (const Source& s : sources) future_lo = std::min(future_lo, s.lo[k]), future_hi = std::max(future_hi, s.hi[k]);
    const double reach = cg * (c.t_end - t[k]);
    e.allowed_x0[k] = std::min(g_lo - near - reach, future_lo - near);
    e.allowed_x1[k] = std::max(g_hi + near + reach, future_hi + near);
  }
  if (!c.freeze) return e;
  // Each freeze rebuilds the lists: one whenever an edge can move in by 2 %
  // of the water's length (at least 10 l0), which leaves about 1 % of the
  // water moving that could have been frozen.
  const double step = std::max(10 * c.l0, 0.02 * (e.x1 - e.x0));
  double edge0 = e.x0, edge1 = e.x1;
  for (long k = 0; k < K; ++k) {
    const bool in0 = e.allowed_x0[k] >= edge0 + step, in1 = e.allowed_x1[k] <= edge1 - step;
    if (!in0 && !in1) continue;
    if (in0) edge0 = e.allowed_x0[k];
    if (in1) edge1 = e.allowed_x1[k];
    e.freezes.push_back({t[k], edge0, edge1});
  }
  if (!e.freezes.empty()) {
    const Economy::Freeze& last = e.freezes.back();
    e.note += "; from t = " + metres(e.freezes.front().time) + " s the water the gauges can no longer see is "
              "frozen, by time.end all but x in [" + metres(last.x0) + ", " + metres(last.x1) + "] m (" +
              std::to_string(e.freezes.size()) + " freezes; scene.freeze = false keeps it moving)";
  }
  return e;
}

bool Economy::allows(const Freeze& f) const {
  // The allowed edges move in as time goes on: the sample at or before f.time.
  const auto it = std::upper_bound(sample_time.begin(), sample_time.end(), f.time + 1e-12);
  if (it == sample_time.begin()) return false;
  const std::size_t k = static_cast<std::size_t>(it - sample_time.begin()) - 1;
  // A side at the modelled water's edge is not frozen.
  return (f.x0 <= x0 + 1e-9 || f.x0 <= allowed_x0[k] + 1e-9) && (f.x1 >= x1 - 1e-9 || f.x1 >= allowed_x1[k] - 1e-9);
}

Economy plan_economy(const Case& c) {
  c.validate();
  PluginContext ctx;
  ctx.l0 = c.l0, ctx.re = c.re_over_l0 * c.l0, ctx.depth = c.depth, ctx.rho = c.rho, ctx.g = c.g, ctx.nu = c.nu;
  ctx.gamma = c.gamma, ctx.base_dir = c.base_dir;
  std::vector<std::shared_ptr<BedShape>> shapes;
  std::vector<std::shared_ptr<SeabedMotion>> motions;
  for (const BodySpec& b : c.bodies) {
    shapes.push_back(b.shape_object ? b.shape_object
                                    : std::shared_ptr<BedShape>(Registry<BedShape>::instance().create(
                                          b.shape.type, b.shape.params, ctx)));
    motions.push_back(b.motion_object ? b.motion_object
                                      : std::shared_ptr<SeabedMotion>(Registry<SeabedMotion>::instance().create(
                                            b.motion.type, b.motion.params, ctx)));
  }
  return plan_economy(c, shapes, motions);
}

Case trim_case(const Case& c, double x0, double x1) {
  Case t = c;
  const double T = 8.0 * c.l0;  // as add_tank: more than any boundary's layers
  double full0 = INFINITY, full1 = -INFINITY, top = -INFINITY, wall_top = -INFINITY, wall_bottom = INFINITY;
  for (const Rect& r : c.fluid) full0 = std::min(full0, r.x0), full1 = std::max(full1, r.x1), top = std::max(top, r.y1);
  for (const Rect& r : c.walls) wall_top = std::max(wall_top, r.y1), wall_bottom = std::min(wall_bottom, r.y0);
  if (!std::isfinite(wall_bottom)) wall_bottom = -T;
  const double height = std::max(wall_top, top + c.depth);
  auto clip = [](std::vector<Rect>& rects, double a, double b) {
    std::vector<Rect> kept;
    for (Rect r : rects) {
      r.x0 = std::max(r.x0, a), r.x1 = std::min(r.x1, b);
      if (r.x1 > r.x0) kept.push_back(r);
    }
    rects = std::move(kept);
  };
  clip(t.fluid, x0, x1);
  clip(t.walls, x0 - T, x1 + T);
  if (x0 > full0) t.walls.push_back({x0 - T, x0, wall_bottom, height});
  if (x1 < full1) t.walls.push_back({x1, x1 + T, wall_bottom, height});
  return t;
}

}  // namespace mpe
