#pragma once
// How neighbour lists are found. The solver decides when lists are built
// (the skin rule of method.md §7) and never how.
#include <span>

#include "mpe/particles.hpp"

namespace mpe {

class NeighbourSearch {
 public:
  static constexpr const char* concept_name = "neighbour search";
  virtual ~NeighbourSearch() = default;
  // Fills `out` with, for every particle i, all j != i with |r_j - r_i| < radius,
  // sorted by j. Grows out.capacity when needed; otherwise does not allocate
  // beyond what a previous call held.
  virtual void build(std::span<const Vec2> positions, double radius, NeighbourList& out) = 0;
};

}  // namespace mpe
