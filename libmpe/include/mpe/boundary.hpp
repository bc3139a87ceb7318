#pragma once
// Wall particles (method.md §8): how many layers a wall needs and what
// pressure the pressure-carrying layers get.
#include <span>

#include "mpe/free_surface.hpp"

namespace mpe {

class Boundary {
 public:
  static constexpr const char* concept_name = "boundary";
  virtual ~Boundary() = default;
  // Pressure-carrying layers (wall or msd kind) next to the fluid.
  virtual int pressure_layers() const = 0;
  // Dummy layers behind them, so that every wall particle has full support.
  virtual int dummy_layers() const = 0;
  // Whether a wall particle's own number density is read. If not, the bed
  // is built only as deep as the fluid's support reaches (the side walls
  // keep their layers: water going over a wall's top meets all of them).
  virtual bool reads_wall_number_density() const { return true; }
  // Called after the EOS and the surface test have set p for fluid and wall
  // particles; may replace the pressure of wall and msd particles.
  // gravity is the acceleration vector (m/s^2), rho the density.
  virtual void wall_pressure(const Configuration& c, const Vec2& gravity, double rho,
                             std::span<double> pressure) const = 0;
};

}  // namespace mpe
