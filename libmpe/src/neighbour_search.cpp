#include "mpe/neighbour_search.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

namespace mpe {

void NeighbourSearch::build(std::span<const Vec2> positions, double radius, NeighbourList& out) {
  index(positions);
  const long n = static_cast<long>(positions.size());
  out.count.assign(n, 0);
  if (out.capacity == 0) out.capacity = 32;
  if (n == 0) return;

  // Cells of side s = 1.5 radius; a query of radius + s / sqrt(2) from a
  // cell's centre finds every neighbour of each of its particles. Large
  // cells: a query costs more than filtering its extra candidates (measured
  // at paper resolution: a full build took 0.094 s with cells of radius / 2,
  // 0.055 s with radius, 0.047 s with 1.5 radius, 0.049 s with 2 radius).
  const double s = 1.5 * radius;
  double x0 = positions[0].x(), y0 = positions[0].y();
  for (const Vec2& p : positions) x0 = std::min(x0, p.x()), y0 = std::min(y0, p.y());
  cell_of_.resize(n);
#pragma omp parallel for schedule(static)
  for (long i = 0; i < n; ++i) {
    const auto cx = static_cast<std::uint64_t>((positions[i].x() - x0) / s);
    const auto cy = static_cast<std::uint64_t>((positions[i].y() - y0) / s);
    cell_of_[i] = {(cx << 32) | cy, static_cast<int>(i)};
  }
  std::sort(cell_of_.begin(), cell_of_.end());
  cell_start_.clear();
  for (long k = 0; k < n; ++k)
    if (k == 0 || cell_of_[k].first != cell_of_[k - 1].first) cell_start_.push_back(static_cast<int>(k));
  cell_start_.push_back(static_cast<int>(n));
  const long cells = static_cast<long>(cell_start_.size()) - 1;

  const int threads = omp_get_max_threads();
  if (static_cast<int>(candidates_.size()) < threads) candidates_.resize(threads), kept_.resize(threads);
  const double r2 = radius * radius, reach = radius + s * std::sqrt(0.5);
  for (;;) {
    out.index.resize(static_cast<std::size_t>(n) * out.capacity);
    // Room for a query's candidates in every thread's buffers (a crowded
    // disk of 2.06 radii holds four to five lists' worth): grown only as
    // each thread met its most crowded cell, a later build could allocate
    // in whichever thread the dynamic schedule gave a denser one
    // (tests/test_allocation.cpp).
    for (auto* buffers : {&candidates_, &kept_})
      for (auto& v : *buffers) v.reserve(8 * static_cast<std::size_t>(out.capacity));
    int overflow = 0;
#pragma omp parallel reduction(max : overflow)
    {
      auto& cand = candidates_[omp_get_thread_num()];
      auto& kept = kept_[omp_get_thread_num()];
#pragma omp for schedule(dynamic, 16)
      for (long c = 0; c < cells; ++c) {
        const std::uint64_t key = cell_of_[cell_start_[c]].first;
        const Vec2 centre(x0 + (static_cast<double>(key >> 32) + 0.5) * s,
                          y0 + (static_cast<double>(key & 0xffffffffu) + 0.5) * s);
        cand.clear();
        query(centre, reach, cand);
        std::sort(cand.begin(), cand.end());  // once for the cell: each particle's list keeps the order
        if (kept.size() < cand.size()) kept.resize(cand.size());
        for (int k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
          const int i = cell_of_[k].second;
          const Vec2 ri = positions[i];
          // Branch-free into the thread's buffer (a third of the candidates
          // are out of reach, at random), then copied to the list.
          int* buf = kept.data();
          int m = 0;
          for (int j : cand) {
            const double x = positions[j].x() - ri.x(), y = positions[j].y() - ri.y();
            buf[m] = j;
            m += (x * x + y * y < r2) & (j != i);
          }
          overflow = std::max(overflow, m > out.capacity ? m : 0);
          out.count[i] = std::min(m, out.capacity);
          int* dst = out.index.data() + static_cast<std::size_t>(i) * out.capacity;
          std::copy(buf, buf + out.count[i], dst);
        }
      }
    }
    if (overflow == 0) return;
    out.capacity = overflow + overflow / 4 + 4;  // rare: grow and redo
  }
}

}  // namespace mpe
