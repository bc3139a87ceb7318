#pragma once
// Weight function w(r) shared by every operator, and the lattice constants
// computed from it on the scene's packing (method.md §1).
#include <cmath>
#include <string>
#include <vector>

#include "mpe/particles.hpp"

namespace mpe {

class Kernel {
 public:
  static constexpr const char* concept_name = "kernel";
  explicit Kernel(double re) : re_(re), re2_(re * re) {}
  virtual ~Kernel() = default;
  // Weight at distance r (m); zero for r >= r_e.
  virtual double w(double r) const = 0;
  double re() const { return re_; }

  // The hot loops' form: weight at squared distance r2 (m^2), without a sqrt
  // or a virtual call, interpolated linearly in r2 from a table that
  // tabulate() fills (error below 1e-6 w(0.3 r_e) beyond 0.3 r_e; exact w until then).
  void tabulate();
  double w2(double r2) const {
    if (r2 >= re2_) return 0.0;
    if (table_.empty()) return w(std::sqrt(r2));
    return table()(r2);
  }
  // w2 without the support test or the untabulated case, for r2 in [0, r_e^2)
  // (the lists cut to the support): the hot loops' form, hoisted out of them.
  // w is null before tabulate().
  struct Table {
    const double* w = nullptr;
    double inv_step = 0;
    double r2_below = 0;  // the largest r^2 it takes: the double below r_e^2
    double operator()(double r2) const {
      const double x = r2 * inv_step;
      const int k = static_cast<int>(x);
      const double f = x - static_cast<double>(k);
      return w[k] + f * (w[k + 1] - w[k]);
    }
  };
  Table table() const { return table_.empty() ? Table{} : Table{table_.data(), inv_step_, r2_below_}; }

 private:
  double re_, re2_;
  double inv_step_ = 0, r2_below_ = 0;
  std::vector<double> table_;
};

// The packing a scene is filled with. Each particle has the volume l0^2:
// square and staggered rows are l0 apart with l0 along a row; hexagonal
// rows are sqrt(3)/2 a apart with a = (2 / sqrt(3))^(1/2) l0 = 1.0746 l0
// along a row (six neighbours at a).
enum class Packing { square, staggered, hexagonal };
// "square", "staggered", "hexagonal"; throws std::invalid_argument otherwise.
Packing packing_from_name(const std::string& name);

// Sums over the neighbours of an interior particle of the packing, evaluated
// numerically (never from a continuum formula).
struct Lattice {
  double l0 = 0;
  double n0 = 0;      // sum w
  double lambda = 0;  // sum r^2 w / sum w (m^2)
  double m0 = 0;      // sum r w (m), for the surface test
  Packing packing = Packing::square;
  double dx = 0, dy = 0;  // spacing along a row and between rows (m); dx dy = l0^2
  // Odd rows shifted by dx / 2 (each particle in the hollow between two of the row below).
  bool shifted() const { return packing != Packing::square; }
  // Node (i, j) relative to node (0, 0), rows scaled by 1/s (a uniaxial compression s).
  Vec2 site(long i, long j, double s = 1.0) const {
    return {(static_cast<double>(i) + (shifted() && (j & 1) ? 0.5 : 0.0)) * dx, static_cast<double>(j) * dy / s};
  }
};

Lattice lattice_constants(const Kernel& kernel, double l0, Packing packing = Packing::square);

}  // namespace mpe
