#pragma once
// How neighbours are found. The solver decides when lists are built (the
// skin rule of method.md §7) and which particles' lists to refresh; a
// search only indexes points and answers radius queries.
#include <span>
#include <vector>

#include "mpe/particles.hpp"

namespace mpe {

class NeighbourSearch {
 public:
  static constexpr const char* concept_name = "neighbour search";
  virtual ~NeighbourSearch() = default;
  // Indexes `points`, which are read by reference until the next index():
  // they must not change or move in between.
  virtual void index(std::span<const Vec2> points) = 0;
  // Appends to `out` every indexed j with |points[j] - q| < radius, in an
  // order fixed by the index (deterministic). Safe to call from several
  // threads at once.
  virtual void query(const Vec2& q, double radius, std::vector<int>& out) const = 0;

  // Indexes `positions` and fills `out` with, for every particle i, all
  // j != i with |r_j - r_i| < radius, sorted by j (the passes walk memory
  // in order: measured, unsorted lists made them twice as slow). Queries go
  // by cells of 1.5 radius: one query per cell, which each of its particles
  // then filters. Grows
  // out.capacity when needed; otherwise allocates nothing beyond what a
  // previous call held.
  void build(std::span<const Vec2> positions, double radius, NeighbourList& out);

 private:
  std::vector<std::pair<std::uint64_t, int>> cell_of_;  // (cell key, particle), sorted
  std::vector<int> cell_start_;
  std::vector<std::vector<int>> candidates_, kept_;     // per thread
};

}  // namespace mpe
