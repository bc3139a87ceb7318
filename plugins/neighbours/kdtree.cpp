// Neighbour queries from a nanoflann kd-tree (nanoflann 1.4 API).
#include <nanoflann.hpp>

#include <memory>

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

  void index(std::span<const Vec2> points) override {
    // One tree, built again on the new points (it reads cloud_ by reference):
    // its index array keeps its capacity, so a rebuild in the time loop
    // allocates only the node pool's blocks, which nanoflann 1.4 frees and
    // takes anew in every buildIndex().
    cloud_.p = points;
    if (!tree_) tree_ = std::make_unique<Tree>(2, cloud_, nanoflann::KDTreeSingleIndexAdaptorParams(leaf_size_));
    tree_->buildIndex();
  }

  void query(const Vec2& q, double radius, std::vector<int>& out) const override {
    // Straight into `out`: no list of (index, distance) pairs to copy from.
    struct Collect {
      double radius;  // squared, as nanoflann 1.4 passes distances
      std::vector<int>& out;
      std::size_t size() const { return out.size(); }
      bool full() const { return true; }
      bool addPoint(double d2, std::size_t j) {
        if (d2 < radius) out.push_back(static_cast<int>(j));
        return true;
      }
      double worstDist() const { return radius; }
    } collect{radius * radius, out};
    const double xy[2] = {q.x(), q.y()};
    tree_->radiusSearchCustomCallback(xy, collect, nanoflann::SearchParams());
  }

 private:
  int leaf_size_;
  Cloud cloud_;
  std::unique_ptr<Tree> tree_;
};

}  // namespace
}  // namespace mpe

MPE_PLUGIN(NeighbourSearch, kdtree, "nanoflann kd-tree, rebuilt when the skin is used up",
           {{"leaf_size", "10", "kd-tree leaf size (1..64)"}},
           [](const mpe::Params& p, const mpe::PluginContext&) {
             return std::make_unique<mpe::KdTree>(static_cast<int>(p.number("leaf_size", 10, 1, 64)));
           })
