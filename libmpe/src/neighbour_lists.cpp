// The neighbour lists of the time step (Solver's, declared in solver.hpp):
// the full kd-tree rebuild, the refresh of the particles that used up their
// skin, and the body pairs listed in the bodies' own frames.
#include <omp.h>

#include <algorithm>
#include <cstring>

#include "mpe/solver.hpp"

namespace mpe {

// Neighbour lists: valid while every particle has moved less than skin/2
// since its list was made. The particles a moving body pushes use up their
// skin in a few steps while the rest of the water has hardly moved, so
// those that have become "movers" are re-anchored where they are (mover_at_)
// and only their pairs are listed again, from the full build's index for
// the others and an index of the movers' anchors; the whole is rebuilt only
// when the movers are many. A pair is listed when its two anchors (built_at_
// for the others, mover_at_ for a mover) are closer than r_e + skin: valid
// while each has moved < skin/2 from its anchor, and the same rule on both
// sides, so the lists stay symmetric. A refresh costs what its few
// re-anchored particles' pairs cost, not what the movers' region does.
//
// A sliding body's particles never become movers: in the body's own frame
// they stand still, so their pairs are looked up in an index of the body
// at X = 0, built once. Another particle a lists body b's particle m when
// |(r_a - X_b) - m| < r_e + skin at the listing, which stays valid while
// |Δr_a| + |ΔX_b| < skin (the whole skin: m does not move in that frame).
// All the body pairs are listed again together when the largest Δr_a near
// a body plus the largest ΔX_b reaches the skin (2 skins for particles
// that were beyond r_e + 2 skin of every body). A rigid particle's list is
// its rigid neighbours (any body) and every other particle whose list
// holds it, so the lists stay symmetric.

void Solver::update_neighbours(std::span<const Vec2> positions) {
  const double skin = radius_ - context_.re, half_skin = 0.5 * skin, hs2 = half_skin * half_skin;
  const long n = static_cast<long>(positions.size());
  bool rebuild = builds_ == 0 || lists_stale_ || half_skin <= 0;
  if (!rebuild) {
    int refresh = 0;
    double near2 = 0, far2 = 0;  // largest squared displacement since the body pairs' listing
    const std::uint8_t* const rigid = rigid_.data();
    const bool sliding = !rigid_bodies_.empty();
    // A refresh is due when a particle has used up half its skin; it then
    // re-anchors every particle that has used up 3/4 of that as well, which
    // would be due in a step or two: a fifth as many refreshes, each with
    // more particles (measured on the 4 m Lee flume over 2 s: the neighbour
    // phase 17.7 s against 12.9 s, 15,392 refreshes and 67 full builds
    // against 3,210 and 83).
    const double early2 = 0.75 * 0.75 * hs2;
#pragma omp parallel for reduction(+ : refresh) reduction(max : near2, far2)
    for (long i = 0; i < n; ++i) {
      if (rigid[i]) continue;
      const double d2_anchor = (positions[i] - (mover_[i] ? mover_at_[i] : built_at_[i])).squaredNorm();
      moved_[i] = d2_anchor >= early2;  // re-anchored by refresh_lists, if a refresh is due
      refresh += d2_anchor >= hs2;
      if (!sliding) continue;
      const double d2 = (positions[i] - listed_at_[i]).squaredNorm();
      if (listed_near_[i]) near2 = std::max(near2, d2);
      else far2 = std::max(far2, d2);
    }
    bool relist = false;
    if (sliding) {
      double dX = 0;
      for (int b : rigid_bodies_) dX = std::max(dX, std::abs(body_displacement(positions, b) - listed_X_[b]));
      relist = std::sqrt(near2) + dX >= skin || std::sqrt(far2) + dX >= 2 * skin ||
               (rigid_bodies_.size() > 1 && 2 * dX >= skin);
    }
    if (refresh == 0 && !relist) return;
    // (A refresh keeps the body pairs: the rigid lists stay as they are.)
    rebuild = (refresh > 0 && !refresh_lists(positions)) ||
              (relist && !(list_body_pairs(positions) && relist_rigid()));
  }
  if (!rebuild) return;
  std::copy(positions.begin(), positions.end(), built_at_.begin());  // the index reads these
  for (;;) {
    search_->build(built_at_, radius_, neighbours_);
    std::fill(holds_rigid_.begin(), holds_rigid_.end(), 0);
    if (rigid_bodies_.empty() || (list_body_pairs(positions) && relist_rigid())) break;
    neighbours_.capacity += neighbours_.capacity / 4 + 4;  // rare: the body pairs filled a list
  }
  near_.capacity = neighbours_.capacity;
  near_.count.resize(n);
  near_.index.resize(neighbours_.index.size());
  std::fill(mover_.begin(), mover_.end(), 0);
  movers_.clear();
  ++builds_;
  lists_stale_ = false;
}

// Re-anchors the particles that moved skin/2 from their anchors and lists
// their pairs again (see update_neighbours). False when a full rebuild is
// due instead: the movers are over a tenth of the particles, or a list
// outgrew its capacity. The body pairs listed in the bodies' frames are
// kept as they are.
bool Solver::refresh_lists(std::span<const Vec2> positions) {
  const long n = static_cast<long>(positions.size());
  const std::uint8_t* const rigid = rigid_.data();
  const int cap = neighbours_.capacity;
  moving_.clear();
  const auto old_movers = static_cast<std::ptrdiff_t>(movers_.size());
  auto collect = [&](long i) {
    moving_.push_back(static_cast<int>(i));
    if (!mover_[i]) mover_[i] = 1, movers_.push_back(static_cast<int>(i));
  };
  long i = 0;
  for (; i + 8 <= n; i += 8) {  // few have moved: their flags read eight at a time
    std::uint64_t flags;
    std::memcpy(&flags, moved_.data() + i, sizeof flags);
    if (flags)
      for (long q = i; q < i + 8; ++q)
        if (moved_[q]) collect(q);
  }
  for (; i < n; ++i)
    if (moved_[i]) collect(i);
  if (movers_.size() * 10 > static_cast<std::size_t>(n)) return false;
  // Every other particle whose list holds a re-anchored one may have to drop it.
  affected_.clear();
  auto affect = [&](int j) {
    if (!rigid[j] && !moved_[j] && !affected_flag_[j]) affected_flag_[j] = 1, affected_.push_back(j);
  };
  for (int i : moving_)
    for (int j : neighbours_.of(i)) affect(j);
  // The new movers, ascending, after the earlier ones, ascending: merged
  // through a buffer sized once (std::inplace_merge would allocate one).
  merged_.resize(movers_.size());
  std::merge(movers_.begin(), movers_.begin() + old_movers, movers_.begin() + old_movers, movers_.end(),
             merged_.begin());
  movers_.swap(merged_);
  const long nm = static_cast<long>(movers_.size());
  mover_points_.resize(nm);
  for (int i : moving_) mover_at_[i] = positions[i];
  for (long k = 0; k < nm; ++k) mover_points_[k] = mover_at_[movers_[k]];
  mover_search_->index(mover_points_);
  size_scratch();
  int overflow = 0;
  const long nt = static_cast<long>(moving_.size());
#pragma omp parallel reduction(+ : overflow)
  {
    auto& cand = refresh_scratch_[omp_get_thread_num()];
    auto& kept_rigid = kept_scratch_[omp_get_thread_num()];
    // The re-anchored: the others where the full build indexed them, the
    // movers at their anchors, and the rigid particles their lists held.
#pragma omp for schedule(dynamic, 4)
    for (long k = 0; k < nt; ++k) {
      const int i = moving_[k];
      int* dst = neighbours_.index.data() + static_cast<std::size_t>(i) * cap;
      kept_rigid.clear();
      for (int q = 0; q < neighbours_.count[i]; ++q)
        if (rigid[dst[q]]) kept_rigid.push_back(dst[q]);
      int m = 0;
      cand.clear();
      search_->query(mover_at_[i], radius_, cand);
      for (int j : cand) {
        if (mover_[j] || rigid[j]) continue;  // stale in that index
        if (m < cap) dst[m] = j;
        ++m;
      }
      cand.clear();
      mover_search_->query(mover_at_[i], radius_, cand);
      for (int q : cand) {
        if (movers_[q] == i) continue;
        if (m < cap) dst[m] = movers_[q];
        ++m;
      }
      for (int j : kept_rigid) {
        if (m < cap) dst[m] = j;
        ++m;
      }
      if (m > cap) ++overflow;
      neighbours_.count[i] = std::min(m, cap);
      std::sort(dst, dst + neighbours_.count[i]);
    }
  }
  // ... and every other particle whose list holds one now gains it.
  edits_.clear();
  for (int i : moving_)
    for (int j : neighbours_.of(i))
      if (!rigid[j] && !moved_[j]) {
        affect(j);
        edits_.push_back(static_cast<std::uint64_t>(j) << 32 | static_cast<std::uint32_t>(i));
      }
  std::sort(edits_.begin(), edits_.end());  // by particle, as one integer: cheaper than pairs
  const long na = static_cast<long>(affected_.size());
#pragma omp parallel for schedule(dynamic, 16) reduction(+ : overflow)
  for (long k = 0; k < na; ++k) {
    const int a = affected_[k];
    affected_flag_[a] = 0;
    int* dst = neighbours_.index.data() + static_cast<std::size_t>(a) * cap;
    int m = 0;
    for (int q = 0; q < neighbours_.count[a]; ++q)
      if (!moved_[dst[q]]) dst[m++] = dst[q];
    auto e = std::lower_bound(edits_.begin(), edits_.end(), static_cast<std::uint64_t>(a) << 32);
    for (; e != edits_.end() && static_cast<int>(*e >> 32) == a; ++e) {
      if (m == cap) break;
      dst[m++] = static_cast<int>(*e & 0xffffffffu);
    }
    if (e != edits_.end() && static_cast<int>(*e >> 32) == a) ++overflow;
    std::sort(dst, dst + m);  // a short list: std::inplace_merge would allocate a buffer for it
    neighbours_.count[a] = m;
  }
  for (int i : moving_) moved_[i] = 0;
  if (overflow) return false;
  ++refreshes_;
  return true;
}

void Solver::set_up_body_frames() {
  const std::size_t n = particles_.size();
  rigid_.assign(n, 0);
  listed_at_.assign(n, Vec2::Zero());
  listed_near_.assign(n, 0);
  holds_rigid_.assign(n, 0);
  listed_X_.assign(motions_.size(), 0.0);
  frames_.resize(motions_.size());
  for (std::size_t i = 0; i < n; ++i) {
    const int b = particles_.body[i];
    if (b < 0 || deforming_[b]) continue;
    rigid_[i] = 1;
    rigid_particles_.push_back(static_cast<int>(i));
    frames_[b].members.push_back(static_cast<int>(i));
    frames_[b].points.push_back(body_origin_[i]);
  }
  for (std::size_t b = 0; b < frames_.size(); ++b) {
    BodyFrame& f = frames_[b];
    if (f.members.empty()) continue;
    rigid_bodies_.push_back(static_cast<int>(b));
    f.lo = f.hi = f.points[0];
    for (const Vec2& p : f.points) f.lo = f.lo.cwiseMin(p), f.hi = f.hi.cwiseMax(p);
    f.search = Registry<NeighbourSearch>::instance().create(case_.neighbours.type, case_.neighbours.params, context_);
    f.search->index(f.points);
  }
  rigid_pairs_.count.assign(rigid_particles_.size(), 0);
}

// Per-thread scratch for the refreshes (grows only if the thread count does).
void Solver::size_scratch() {
  const std::size_t threads = omp_get_max_threads();
  if (refresh_scratch_.size() >= threads) return;
  refresh_scratch_.resize(threads), kept_scratch_.resize(threads);
  // Room for a query's points: a crowded disk holds a few lists' worth.
  for (auto& v : refresh_scratch_) v.reserve(8 * static_cast<std::size_t>(neighbours_.capacity));
  for (auto& v : kept_scratch_) v.reserve(2 * static_cast<std::size_t>(neighbours_.capacity));
}

// Body b's displacement in the configuration `positions` (its particles
// sit at body_origin_ + (X_b, 0)).
double Solver::body_displacement(std::span<const Vec2> positions, int b) const {
  const BodyFrame& f = frames_[b];
  return positions[f.members[0]].x() - f.points[0].x();
}

// Lists every pair with a sliding body's particle in the bodies' frames
// (see update_neighbours): the rigid part of every other particle's list,
// and each rigid particle's rigid neighbours. False when a list outgrew its
// capacity.
bool Solver::list_body_pairs(std::span<const Vec2> positions) {
  const long n = static_cast<long>(positions.size());
  const double skin = radius_ - context_.re, reach = radius_ + skin;
  for (int b : rigid_bodies_) listed_X_[b] = body_displacement(positions, b);
  const int cap = neighbours_.capacity;
  if (rigid_pairs_.capacity != cap) {  // at the first build, or when the lists grew
    rigid_pairs_.capacity = cap;
    rigid_pairs_.index.resize(rigid_particles_.size() * static_cast<std::size_t>(cap));
  }
  const std::uint8_t* const rigid = rigid_.data();
  // Is p within d of body b's box where it is now?
  auto by = [&](const Vec2& p, int b, double d) {
    const BodyFrame& f = frames_[b];
    const double X = listed_X_[b];
    return p.x() > f.lo.x() + X - d && p.x() < f.hi.x() + X + d && p.y() > f.lo.y() - d && p.y() < f.hi.y() + d;
  };
  // Appends body b's particles within the list radius of p (of the body's
  // frame: p - X_b) to dst[m..], but for `self`; false when over cap.
  auto add_body = [&](const Vec2& p, int b, int self, int* dst, int& m, std::vector<int>& cand) {
    const BodyFrame& f = frames_[b];
    cand.clear();
    f.search->query(p - Vec2(listed_X_[b], 0.0), radius_, cand);
    for (int q : cand) {
      if (f.members[q] == self) continue;
      if (m == cap) return false;
      dst[m++] = f.members[q];
    }
    return true;
  };
  size_scratch();
  int overflow = 0;
#pragma omp parallel reduction(+ : overflow)
  {
    auto& cand = refresh_scratch_[omp_get_thread_num()];
#pragma omp for schedule(dynamic, 256)
    for (long i = 0; i < n; ++i) {
      if (rigid[i]) continue;
      const Vec2 a = positions[i];
      listed_at_[i] = a;
      bool near = false, inside = false;
      for (int b : rigid_bodies_) near = near || by(a, b, reach), inside = inside || by(a, b, radius_);
      listed_near_[i] = near;
      if (!inside && !holds_rigid_[i]) continue;
      int* dst = neighbours_.index.data() + static_cast<std::size_t>(i) * cap;
      int m = 0;
      for (int k = 0; k < neighbours_.count[i]; ++k)
        if (!rigid[dst[k]]) dst[m++] = dst[k];
      const int kept = m;
      bool ok = true;
      for (int b : rigid_bodies_)
        if (ok && by(a, b, radius_)) ok = add_body(a, b, -1, dst, m, cand);
      if (!ok) {
        ++overflow;
        continue;
      }
      std::sort(dst, dst + m);
      neighbours_.count[i] = m;
      holds_rigid_[i] = m > kept;
    }
#pragma omp for schedule(dynamic, 16)
    for (long k = 0; k < static_cast<long>(rigid_particles_.size()); ++k) {
      const int i = rigid_particles_[k];
      int* dst = rigid_pairs_.index.data() + static_cast<std::size_t>(k) * cap;
      int m = 0;
      bool ok = true;
      for (int b : rigid_bodies_)
        if (ok && by(positions[i], b, radius_)) ok = add_body(positions[i], b, i, dst, m, cand);
      if (!ok) ++overflow;
      std::sort(dst, dst + m);
      rigid_pairs_.count[k] = m;
    }
  }
  if (overflow) return false;
  ++body_listings_;
  return true;
}

// Each rigid particle's list: its rigid neighbours and every other particle
// whose list holds it, sorted. False when over capacity.
bool Solver::relist_rigid() {
  if (rigid_particles_.empty()) return true;
  const int cap = neighbours_.capacity;
  const long n = static_cast<long>(particles_.size());
  for (std::size_t k = 0; k < rigid_particles_.size(); ++k) {
    const int i = rigid_particles_[k];
    std::copy_n(rigid_pairs_.index.data() + k * cap, rigid_pairs_.count[k],
                neighbours_.index.data() + static_cast<std::size_t>(i) * cap);
    neighbours_.count[i] = rigid_pairs_.count[k];
  }
  bool overflow = false;
  for (long a = 0; a < n; ++a) {
    if (!holds_rigid_[a]) continue;
    for (int j : neighbours_.of(a)) {
      if (!rigid_[j]) continue;
      int& count = neighbours_.count[j];
      if (count == cap) {
        overflow = true;
        continue;
      }
      neighbours_.index[static_cast<std::size_t>(j) * cap + count++] = static_cast<int>(a);
    }
  }
  if (overflow) return false;
  for (std::size_t k = 0; k < rigid_particles_.size(); ++k) {
    int* dst = neighbours_.index.data() + static_cast<std::size_t>(rigid_particles_[k]) * cap;
    std::sort(dst, dst + neighbours_.count[rigid_particles_[k]]);
  }
  return true;
}

}  // namespace mpe
