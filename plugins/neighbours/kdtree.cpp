// Neighbour lists from a nanoflann kd-tree (nanoflann 1.4 API), queried in
// parallel; each list is sorted by index so the passes walk memory in order.
#include <nanoflann.hpp>
#include <omp.h>

#include <algorithm>
#include <cmath>

#include "mpe/neighbour_search.hpp"
#include "mpe/registry.hpp"

namespace mpe {
namespace {

struct Cloud {
  std::span<const Vec2> p;
  std::size_t kdtree_get_point_count() const { return p.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return p[i][static_cast<int>(d)]; }
  template <class B>
  bool kdtree_get_bbox(B&) const { return false; }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 2,
                                                 std::size_t>;

class KdTree final : public NeighbourSearch {
 public:
  explicit KdTree(int leaf_size) : leaf_size_(leaf_size) {}

  void build(std::span<const Vec2> positions, double radius, NeighbourList& out) override {
    cloud_.p = positions;
    Tree tree(2, cloud_, nanoflann::KDTreeSingleIndexAdaptorParams(leaf_size_));
    tree.buildIndex();
    const long n = static_cast<long>(positions.size());
    const int threads = omp_get_max_threads();
    if (static_cast<int>(scratch_.size()) < threads) scratch_.resize(threads);
    out.count.resize(n);
    if (out.capacity == 0) out.capacity = 32;
    for (;;) {
      out.index.resize(static_cast<std::size_t>(n) * out.capacity);
      int overflow = 0;
#pragma omp parallel reduction(max : overflow)
      {
        auto& hits = scratch_[omp_get_thread_num()];
        nanoflann::SearchParams params;
        params.sorted = false;
#pragma omp for schedule(static)
        for (long i = 0; i < n; ++i) {
          const double q[2] = {positions[i].x(), positions[i].y()};
          hits.clear();
          tree.radiusSearch(q, radius * radius, hits, params);  // squared radius in 1.4
          int c = 0;
          int* dst = out.index.data() + static_cast<std::size_t>(i) * out.capacity;
          for (const auto& h : hits) {
            if (static_cast<long>(h.first) == i || h.second >= radius * radius) continue;
            if (c < out.capacity) dst[c] = static_cast<int>(h.first);
            ++c;
          }
          if (c > out.capacity) overflow = std::max(overflow, c);
          out.count[i] = std::min(c, out.capacity);
          std::sort(dst, dst + out.count[i]);
        }
      }
      if (overflow == 0) return;
      out.capacity = overflow + overflow / 4 + 4;  // rare: grow and redo
    }
  }

 private:
  int leaf_size_;
  Cloud cloud_;
  std::vector<std::vector<std::pair<std::size_t, double>>> scratch_;
};

}  // namespace
}  // namespace mpe

MPE_PLUGIN(NeighbourSearch, kdtree, "nanoflann kd-tree, rebuilt when the skin is used up",
           {{"leaf_size", "10", "kd-tree leaf size (1..64)"}},
           [](const mpe::Params& p, const mpe::PluginContext&) {
             return std::make_unique<mpe::KdTree>(static_cast<int>(p.number("leaf_size", 10, 1, 64)));
           })
