#pragma once
// The particle operators of method.md §2-§4, shared by the solver and tests.
#include <cmath>
#include <span>
#include <vector>

#include "mpe/free_surface.hpp"
#include "mpe/pack.hpp"

namespace mpe {

// The pair loops' share of particles per thread is taken in chunks as the
// threads come free: frozen water (scene economy), dummies and walls cost
// next to nothing, so equal index ranges are unequal work (a 4 m Lee run
// waited at the loops' ends for 19 % of its time once the water behind the
// bump froze). Each particle's result is its own: the same numbers for any
// schedule.
inline constexpr int kPairChunk = 1024;

// x^gamma, by squaring for a whole gamma (the default 7: std::pow cost 3 % of a step).
inline double power(double x, double gamma) {
  const int k = static_cast<int>(gamma);
  if (k != gamma || k < 1 || k > 64) return std::pow(x, gamma);
  double result = 1.0;
  for (int e = k; e; e >>= 1, x *= x)
    if (e & 1) result *= x;
  return result;
}

// Tait equation of state (method.md §3), negative pressure clipped to 0 (Pa).
inline double tait_pressure(double n, double n0, double rho, double c, double gamma) {
  const double p = rho * c * c / gamma * (power(n / n0, gamma) - 1.0);
  return p > 0 ? p : 0.0;
}

// x^(1/gamma) for 1 < x <= 1.5 and a whole gamma in 2..16 (the EOS's range
// and the default 7): three Newton steps on y^gamma = x from the
// second-order Taylor guess reach the last bit, at a third of std::pow's
// cost (pow was 6 % of a step); std::pow otherwise.
inline double root(double x, double gamma) {
  const int k = static_cast<int>(gamma);
  const double u = x - 1.0;
  if (k != gamma || k < 2 || k > 16 || !(u > 0 && u <= 0.5)) return std::pow(x, 1.0 / gamma);
  double y = 1.0 + u / k * (1.0 - 0.5 * (k - 1) * u / k);
  for (int it = 0; it < 3; ++it) {
    const double y1 = power(y, k - 1);
    y -= (y1 * y - x) / (k * y1);
  }
  return y;
}

// Density (kg/m^3) that the Tait EOS gives for pressure p: its inverse,
// rho (1 + gamma p / (rho c^2))^(1/gamma); rho where p = 0 (clipped or surface).
inline double density_from_pressure(double p, double rho, double c, double gamma) {
  return p > 0 ? rho * root(1.0 + gamma * p / (rho * c * c), gamma) : rho;
}

// Elastic energy per unit mass (J/kg) that the Tait EOS stores at density
// ratio x = rho / rho0 (from density_from_pressure): e = int p / rho^2 d rho
// from rho0, (B / rho0) [x^(gamma-1) / (gamma-1) + 1/x - gamma/(gamma-1)]
// with B = rho0 c^2 / gamma; p^2 / (2 rho0^2 c^2) for small p, 0 at x = 1.
// The weakly compressible water's third energy beside the kinetic and the
// potential: a hydrostatic column of depth h stores rho g^2 h^3 / (6 c^2)
// per m^2 of bed.
inline double tait_internal_energy(double x, double c, double gamma) {
  if (!(x > 1)) return 0.0;
  return c * c / gamma * (power(x, gamma - 1.0) / (gamma - 1.0) + 1.0 / x - gamma / (gamma - 1.0));
}

// Minimum-pressure gradient with correction matrix (method.md §4) at particle i:
// (d / n0) D_i^-1 sum_j [(p_j - p_hat_i) / r^2] r_ji w, over fluid, wall and msd
// neighbours, p_hat_i = p_i - lambda (p_i - min(p_i, min_j p_j)) (lambda = 1:
// method.md §4; 0: the plain p_j - p_i, exact for a linear field with D_i);
// D_i^-1 := I when det D_i < 0.01 or fewer than 4 neighbours, or when not
// `correct` (the plain MPS gradient, for comparison).
struct PressureGradient {
  Vec2 gradient = Vec2::Zero();  // Pa/m
  Mat2 correction_matrix = Mat2::Zero();
  bool corrected = false;        // D_i^-1 applied (else the fallback)
};

// What the pressure gradient reads of each neighbour j, side by side so that
// four neighbours' are two paired loads (pack::load2): (p_j, V_j / l0^2)
// where j carries pressure (V_j / l0^2 := 1 without volumes), (p_j, 0) for
// dummies. Filled once a step, after the pressures are final.
inline void pressure_weights(const Configuration& c, std::span<const double> p, std::span<Vec2> out) {
  const long n = static_cast<long>(p.size());
  const double inv_l0_2 = 1.0 / (c.lattice.l0 * c.lattice.l0);
#pragma omp parallel for schedule(static)
  for (long i = 0; i < n; ++i)
    out[i] = Vec2(p[i], !carries_pressure(c.kind[i]) ? 0.0 : c.volume.empty() ? 1.0 : c.volume[i] * inv_l0_2);
}

inline PressureGradient pressure_gradient(const Configuration& c, std::span<const Vec2> weights,
                                          std::size_t i, double min_pressure_weight, bool correct = true) {
  constexpr int d = 2;
  const double re2 = c.kernel.re() * c.kernel.re();
  // One pass: sum_j (p_j - p_hat) e_j = sum_j p_j e_j - p_hat sum_j e_j with
  // e_j = r_ji w / r^2, so p_hat need not be known before the sum. The sums
  // are scalars in registers and the arrays raw pointers: Eigen's sums and
  // its stores, which may alias anything, kept them in memory (measured: a
  // third slower).
  const Vec2* const r = c.position.data();
  const Vec2* const pw = weights.data();  // (p_j, V_j / l0^2 or 0): pressure_weights
  const double xi = r[i].x(), yi = r[i].y();
  double p_hat = pw[i].x();
  int count = 0;
  double spx = 0, spy = 0, sex = 0, sey = 0, dxx = 0, dxy = 0, dyy = 0;
  const Kernel::Table table = c.kernel.table();
  const std::span<const int> list = c.neighbours.of(i);
  const int* const nb = list.data();
  const int m = static_cast<int>(list.size());
  int k = 0;
  if (table.w) {  // four at a time (pack.hpp)
    using pack::d4;
    d4 p_hat4 = pack::splat(p_hat), count4{}, spx4{}, spy4{}, sex4{}, sey4{}, dxx4{}, dxy4{}, dyy4{};
    const d4 re2_below = pack::splat(table.r2_below);
    for (; k + 4 <= m; k += 4) {
      const int j0 = nb[k], j1 = nb[k + 1], j2 = nb[k + 2], j3 = nb[k + 3];
      d4 x, y, pj, vol;
      pack::load2(r[j0].data(), r[j1].data(), r[j2].data(), r[j3].data(), x, y);
      pack::load2(pw[j0].data(), pw[j1].data(), pw[j2].data(), pw[j3].data(), pj, vol);
      x -= xi, y -= yi;
      const d4 r2 = x * x + y * y;
      // Counted: within the support (not NaN) and carrying pressure.
      const d4 on = (r2 < re2 ? pack::splat(1.0) : d4{}) * (vol > d4{} ? pack::splat(1.0) : d4{});
      const d4 w_r2 = on > d4{} ? pack::weight(table, pack::min(r2, re2_below)) / r2 * vol : d4{};
      p_hat4 = on > d4{} ? pack::min(p_hat4, pj) : p_hat4;
      count4 += on;
      const d4 ex = w_r2 * x, ey = w_r2 * y;
      spx4 += pj * ex, spy4 += pj * ey;
      sex4 += ex, sey4 += ey;
      dxx4 += ex * x, dxy4 += ex * y, dyy4 += ey * y;
    }
    p_hat = std::min({p_hat, p_hat4[0], p_hat4[1], p_hat4[2], p_hat4[3]});
    count += static_cast<int>(pack::sum(count4));
    spx += pack::sum(spx4), spy += pack::sum(spy4), sex += pack::sum(sex4), sey += pack::sum(sey4);
    dxx += pack::sum(dxx4), dxy += pack::sum(dxy4), dyy += pack::sum(dyy4);
  }
  for (; k < m; ++k) {
    const int j = nb[k];
    const double pj = pw[j].x(), vol = pw[j].y();
    if (!(vol > 0)) continue;
    const double x = r[j].x() - xi, y = r[j].y() - yi, r2 = x * x + y * y;
    if (!(r2 < re2)) continue;  // (NaN too: the table needs r2 in [0, r_e^2))
    const double w = table.w ? table(r2) : c.kernel.w2(r2);
    const double w_r2 = w / r2 * vol;
    p_hat = std::min(p_hat, pj);
    ++count;
    const double ex = w_r2 * x, ey = w_r2 * y;
    spx += pj * ex, spy += pj * ey;
    sex += ex, sey += ey;
    dxx += ex * x, dxy += ex * y, dyy += ey * y;
  }
  p_hat = pw[i].x() - min_pressure_weight * (pw[i].x() - p_hat);
  const double scale = d / c.lattice.n0;
  PressureGradient out;
  out.correction_matrix << scale * dxx, scale * dxy, scale * dxy, scale * dyy;
  out.gradient = scale * Vec2(spx - p_hat * sex, spy - p_hat * sey);
  const Mat2& M = out.correction_matrix;
  const double det = M(0, 0) * M(1, 1) - M(0, 1) * M(1, 0);
  if (correct && count >= 4 && det >= 0.01) {
    out.gradient = Vec2(M(1, 1) * out.gradient.x() - M(0, 1) * out.gradient.y(),
                        M(0, 0) * out.gradient.y() - M(1, 0) * out.gradient.x()) / det;
    out.corrected = true;
  }
  return out;
}

// The same at one particle from the pressures themselves (tests, diagnostics:
// builds the weights of every particle for it).
inline PressureGradient pressure_gradient(const Configuration& c, std::span<const double> p, std::size_t i,
                                          double min_pressure_weight, bool correct = true) {
  std::vector<Vec2> weights(p.size());
  pressure_weights(c, p, weights);
  return pressure_gradient(c, weights, i, min_pressure_weight, correct);
}

// Corrected velocity gradient at particle i (1/s), G_i = [sum_j w v_ji r_ji^T / r^2] D_i^-1,
// exact for a linear field; over fluid neighbours only, or over every
// neighbour with its (prescribed) velocity. Zero where D_i is singular, by
// the pressure gradient's rule (det of (d / n0) D_i < 0.01, or fewer than 4 neighbours).
// The sums are a struct so that a pass that reads the same pairs for
// something else (the solver's viscosity) can accumulate them on the way.
struct VelocityGradientSum {
  double gxx = 0, gxy = 0, gyx = 0, gyy = 0, dxx = 0, dxy = 0, dyy = 0;  // scalars: see pressure_gradient
  int count = 0;
  void add(const Vec2& rji, double r2, double w, const Vec2& vji) { add_scaled(rji, w / r2, vji); }
  void add_scaled(const Vec2& rji, double w_r2, const Vec2& vji) {  // w_r2 = w / r^2
    const double ex = w_r2 * rji.x(), ey = w_r2 * rji.y();
    gxx += vji.x() * ex, gxy += vji.x() * ey, gyx += vji.y() * ex, gyy += vji.y() * ey;
    dxx += ex * rji.x(), dxy += ex * rji.y(), dyy += ey * rji.y();
    ++count;
  }
  Mat2 gradient(double n0) const {
    const double scale = 2.0 / n0, det = dxx * dyy - dxy * dxy;
    if (count < 4 || scale * scale * det < 0.01) return Mat2::Zero();
    // G D^-1 with D^-1 = [dyy -dxy; -dxy dxx] / det
    Mat2 out;
    out << gxx * dyy - gxy * dxy, gxy * dxx - gxx * dxy, gyx * dyy - gyy * dxy, gyy * dxx - gyx * dxy;
    return out / det;
  }
};

inline Mat2 velocity_gradient(const Configuration& c, std::span<const Vec2> v, std::size_t i, bool fluid_only) {
  const double re2 = c.kernel.re() * c.kernel.re();
  VelocityGradientSum sum;
  for (int j : c.neighbours.of(i)) {
    if (fluid_only && c.kind[j] != Kind::fluid) continue;
    const Vec2 rji = c.position[j] - c.position[i];
    const double r2 = rji.squaredNorm();
    if (r2 >= re2) continue;
    sum.add(rji, r2, c.kernel.w2(r2), v[j] - v[i]);
  }
  return sum.gradient(c.lattice.n0);
}

// velocity_gradient of every fluid particle over its fluid neighbours (zero
// for the others): the configuration's own when the solver computed them
// (Configuration::velocity_gradient), else computed into scratch.
inline std::span<const Mat2> fluid_velocity_gradients(const Configuration& c, std::span<const Vec2> v,
                                                      std::vector<Mat2>& scratch) {
  if (!c.velocity_gradient.empty()) return c.velocity_gradient;
  const long n = static_cast<long>(c.position.size());
  scratch.resize(n);
#pragma omp parallel for schedule(static)
  for (long i = 0; i < n; ++i)
    scratch[i] = c.kind[i] == Kind::fluid ? velocity_gradient(c, v, i, true) : Mat2::Zero();
  return scratch;
}

}  // namespace mpe
