#include "mpe/kernel.hpp"

#include <cmath>
#include <stdexcept>

namespace mpe {

void Kernel::tabulate() {
  // 2^12 intervals in r2: the linear-interpolation error is largest near r = 0,
  // where neighbours never are (closer than 0.3 r_e ~ l0 is a collapse);
  // beyond 0.3 r_e it is below 1e-6 w(0.3 r_e) for the shipped kernels. The
  // table's 32 kB fit a core's first-level cache beside the particles'
  // data: at 2^16 (512 kB) its reads waited on the second level and cost
  // the vectorised pair loops (pack.hpp) 6 % of a step.
  constexpr std::size_t n = 1 << 12;
  table_.assign(n + 2, 0.0);
  const double step = re2_ / n;
  for (std::size_t k = 0; k <= n; ++k) table_[k] = w(std::sqrt(k * step));
  table_[n] = table_[n + 1] = 0.0;
  inv_step_ = 1.0 / step;
  r2_below_ = std::nextafter(re2_, 0.0);
}

Packing packing_from_name(const std::string& name) {
  if (name == "square") return Packing::square;
  if (name == "staggered") return Packing::staggered;
  if (name == "hexagonal") return Packing::hexagonal;
  throw std::invalid_argument("unknown packing \"" + name + "\" (square, staggered, hexagonal)");
}

Lattice lattice_constants(const Kernel& kernel, double l0, Packing packing) {
  Lattice L;
  L.l0 = l0;
  L.packing = packing;
  L.dx = L.dy = l0;
  if (packing == Packing::hexagonal) {
    L.dx = l0 * std::sqrt(2.0 / std::sqrt(3.0));
    L.dy = l0 * l0 / L.dx;
  }
  const int m = static_cast<int>(std::ceil(kernel.re() / L.dy)) + 1;
  double sum_w = 0, sum_r2w = 0, sum_rw = 0;
  for (int i = -m; i <= m; ++i)
    for (int j = -m; j <= m; ++j) {
      if (i == 0 && j == 0) continue;
      const double r = L.site(i, j).norm();
      if (r >= kernel.re() || r == 0) continue;
      const double w = kernel.w(r);
      sum_w += w;
      sum_r2w += r * r * w;
      sum_rw += r * w;
    }
  L.n0 = sum_w;
  L.lambda = sum_r2w / sum_w;
  L.m0 = sum_rw;
  return L;
}

}  // namespace mpe
