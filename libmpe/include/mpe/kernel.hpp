#pragma once
// Weight function w(r) shared by every operator, and the lattice constants
// computed from it on the initial square lattice (method.md §1).
#include "mpe/particles.hpp"

namespace mpe {

class Kernel {
 public:
  static constexpr const char* concept_name = "kernel";
  explicit Kernel(double re) : re_(re) {}
  virtual ~Kernel() = default;
  // Weight at distance r (m); zero for r >= r_e.
  virtual double w(double r) const = 0;
  double re() const { return re_; }

 private:
  double re_;
};

// Sums over the neighbours of an interior particle of a square lattice of
// spacing l0, evaluated numerically (never from a continuum formula).
struct Lattice {
  double l0 = 0;
  double n0 = 0;      // sum w
  double lambda = 0;  // sum r^2 w / sum w (m^2)
  double m0 = 0;      // sum r w (m), for the surface test
};

Lattice lattice_constants(const Kernel& kernel, double l0);

}  // namespace mpe
