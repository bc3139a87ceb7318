#pragma once
// Which particles lie on the free surface (and so get p = 0), method.md §6.
#include <span>

#include "mpe/kernel.hpp"

namespace mpe {

// A configuration of the particles as the operators see it.
struct Configuration {
  std::span<const Vec2> position;        // m
  std::span<const Kind> kind;
  std::span<const double> number_density;
  const NeighbourList& neighbours;
  const Kernel& kernel;
  const Lattice& lattice;
  // Particle volumes (m^2; empty: every particle l0^2). The pressure gradient
  // weights each neighbour by volume / l0^2, as the number density does.
  std::span<const double> volume = {};
  // In the predictor, when a stabiliser asks for it (uses_velocity_gradient):
  // each fluid particle's velocity_gradient over its fluid neighbours
  // (operators.hpp), zero for the others; empty otherwise.
  std::span<const Mat2> velocity_gradient = {};
  // After the corrector of the predictor-corrector scheme, for the first
  // stabiliser that moves particles there: each particle's squared distance
  // (m^2) to its closest neighbour at r*, from the number density's pass.
  // r^{k+1} differs from r* by dt^2 grad p / rho, so a stabiliser that acts
  // on close pairs only can skip a particle whose closest neighbour was well
  // beyond its range. Empty otherwise.
  std::span<const double> closest_neighbour2 = {};
};

class FreeSurfaceDetector {
 public:
  static constexpr const char* concept_name = "free-surface detector";
  virtual ~FreeSurfaceDetector() = default;
  // Sets flag[i] = 1 for fluid, wall and msd particles on the free surface
  // (0 otherwise; dummy particles are always 0).
  virtual void detect(const Configuration& c, std::span<std::uint8_t> flag) const = 0;
};

}  // namespace mpe
