// Neighbour queries from a uniform grid of cells (a cell list): the measured
// alternative to the kd-tree. Indexing is a counting sort of the points by
// cell, column by column, so a query reads one contiguous run of points per
// column of cells it overlaps: no tree to walk, and the points it tests lie
// next to each other in memory.
#include <algorithm>
#include <cmath>

#include "mpe/neighbour_search.hpp"
#include "mpe/registry.hpp"

namespace mpe {
namespace {

class CellList final : public NeighbourSearch {
 public:
  explicit CellList(double side) : side_(side) {}

  void index(std::span<const Vec2> points) override {
    const long n = static_cast<long>(points.size());
    if (n == 0) {
      columns_ = rows_ = 0;
      start_.assign(1, 0);
      return;
    }
    double x0 = points[0].x(), y0 = points[0].y(), x1 = x0, y1 = y0;
    for (const Vec2& p : points) {
      x0 = std::min(x0, p.x()), x1 = std::max(x1, p.x());
      y0 = std::min(y0, p.y()), y1 = std::max(y1, p.y());
    }
    // A particle thrown far from the rest would make the grid mostly empty
    // cells: widen them until there are at most four per point.
    s_ = side_;
    auto extent = [&](double lo, double hi) { return static_cast<long>((hi - lo) / s_) + 1; };
    while (static_cast<double>(extent(x0, x1)) * static_cast<double>(extent(y0, y1)) > 4.0 * n + 64) s_ *= 2;
    x0_ = x0, y0_ = y0;
    columns_ = extent(x0, x1), rows_ = extent(y0, y1);

    cell_.resize(n);
#pragma omp parallel for schedule(static)
    for (long i = 0; i < n; ++i) cell_[i] = static_cast<int>(column(points[i].x()) * rows_ + row(points[i].y()));
    start_.assign(static_cast<std::size_t>(columns_ * rows_ + 1), 0);
    for (long i = 0; i < n; ++i) ++start_[cell_[i] + 1];
    for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    // Stable: within a cell the points keep their order, so queries are deterministic.
    fill_ = start_;
    point_.resize(n);
    id_.resize(n);
    for (long i = 0; i < n; ++i) {
      const int k = fill_[cell_[i]]++;
      point_[k] = points[i];
      id_[k] = static_cast<int>(i);
    }
  }

  void query(const Vec2& q, double radius, std::vector<int>& out) const override {
    if (columns_ == 0) return;
    const double r2 = radius * radius;
    const long c0 = column(q.x() - radius), c1 = column(q.x() + radius);
    const long w0 = row(q.y() - radius), w1 = row(q.y() + radius);
    for (long c = c0; c <= c1; ++c) {
      // Rows w0..w1 of column c are one run of the sorted points, tested
      // branch-free (about half of them are outside the disk, at random).
      const int k0 = start_[c * rows_ + w0], k1 = start_[c * rows_ + w1 + 1];
      std::size_t m = out.size();
      out.resize(m + static_cast<std::size_t>(k1 - k0));
      for (int k = k0; k < k1; ++k) {
        const double x = point_[k].x() - q.x(), y = point_[k].y() - q.y();
        out[m] = id_[k];
        m += x * x + y * y < r2;
      }
      out.resize(m);
    }
  }

 private:
  long column(double x) const { return std::clamp(static_cast<long>(std::floor((x - x0_) / s_)), 0L, columns_ - 1); }
  long row(double y) const { return std::clamp(static_cast<long>(std::floor((y - y0_) / s_)), 0L, rows_ - 1); }

  double side_, s_ = 0, x0_ = 0, y0_ = 0;
  long columns_ = 0, rows_ = 0;
  std::vector<int> cell_, start_, fill_, id_;
  std::vector<Vec2> point_;
};

}  // namespace
}  // namespace mpe

MPE_PLUGIN(NeighbourSearch, cell_list, "uniform grid of cells, counting-sorted column by column",
           {{"cell", "0.5", "cell side / r_e (0.1..2)"}},
           [](const mpe::Params& p, const mpe::PluginContext& c) {
             const double cell = p.number("cell", 0.5, 0.1, 2.0);
             if (!(c.re > 0)) throw mpe::CaseError("neighbours 'cell_list' needs r_e > 0");
             return std::make_unique<mpe::CellList>(cell * c.re);
           })
