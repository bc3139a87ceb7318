#pragma once
// Particle state, structure of arrays: the one place the state lives.
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

namespace mpe {

using Vec2 = Eigen::Vector2d;
using Mat2 = Eigen::Matrix2d;

// fluid: moves under the momentum equation.
// wall:  fixed, carries pressure, takes part in the surface test.
// dummy: fills the support of walls and bodies; number density only (no pressure).
// msd:   pressure-carrying layer of a moving seabed deformation body.
enum class Kind : std::uint8_t { fluid = 0, wall = 1, dummy = 2, msd = 3 };

inline bool carries_pressure(Kind k) { return k != Kind::dummy; }
inline const char* kind_name(Kind k) {
  switch (k) {
    case Kind::fluid: return "fluid";
    case Kind::wall: return "wall";
    case Kind::dummy: return "dummy";
    default: return "msd";
  }
}

struct Particles {
  std::vector<Vec2> position;          // m
  std::vector<Vec2> velocity;          // m/s
  std::vector<double> pressure;        // Pa
  std::vector<double> number_density;  // n_i (dimensionless), at the last corrector
  std::vector<Kind> kind;
  std::vector<std::uint8_t> free_surface;  // 1 on the free surface
  std::vector<int> body;                   // index of the MSD body it moves with, or -1
  // Volume (m^2 per unit width) at zero pressure: l0^2 on the lattice; a
  // fluid column fitted to its depth has slightly larger or smaller ones.
  // Each neighbour counts in the number density with volume / l0^2.
  std::vector<double> volume;

  std::size_t size() const { return position.size(); }
  void add(const Vec2& r, Kind k, int body_index = -1, double v = 0.0) {
    position.push_back(r);
    velocity.push_back(Vec2::Zero());
    pressure.push_back(0.0);
    number_density.push_back(0.0);
    kind.push_back(k);
    free_surface.push_back(0);
    body.push_back(body_index);
    volume.push_back(v);
  }
  std::size_t count(Kind k) const {
    std::size_t c = 0;
    for (Kind x : kind) c += (x == k);
    return c;
  }
};

// Neighbour lists, fixed stride: the neighbours of i are
// index[i * capacity .. i * capacity + count[i]), sorted by index, j != i.
// They may include particles slightly beyond r_e (a skin); every pass checks r < r_e.
struct NeighbourList {
  int capacity = 0;
  std::vector<int> count;
  std::vector<int> index;
  std::span<const int> of(std::size_t i) const {
    return {index.data() + i * static_cast<std::size_t>(capacity),
            static_cast<std::size_t>(count[i])};
  }
};

}  // namespace mpe
