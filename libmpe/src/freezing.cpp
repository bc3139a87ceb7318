// Freezing (scene.freeze, economy.hpp): the water the gauges can no longer
// see stops where it is and becomes part of the walls.
#include <algorithm>
#include <cmath>

#include "mpe/error.hpp"
#include "mpe/operators.hpp"
#include "mpe/solver.hpp"

namespace mpe {

namespace {
std::string metres(double x) { return to_string(Params::Value(x)); }
}  // namespace

// The frozen edges moved in to f's. A side still at the modelled water's
// edge is not frozen: water pressed against the end wall there may stand a
// little beyond it.
void Solver::move_frozen_edges(const Economy::Freeze& f) {
  if (f.x0 > economy_.x0 + 1e-9) frozen_x0_ = std::max(frozen_x0_, f.x0);
  if (f.x1 < economy_.x1 - 1e-9) frozen_x1_ = std::min(frozen_x1_, f.x1);
}

// Freezes the water outside [f.x0, f.x1] at the start of a step: each
// particle there stops. Those within reach of the water still moving (r_e
// plus the skin and 2 l0 for water pushed against the edge) carry its
// pressure as wall particles, the rest lie dormant as dummies (no list, no
// pressure), as do the walls and beds beyond that reach. The bodies keep
// theirs (no source comes within 4 h of a frozen edge). The lists are
// rebuilt at the step's first update.
void Solver::freeze(const Economy::Freeze& f) {
  move_frozen_edges(f);
  const double band = radius_ + 2 * case_.l0, c = context_.sound_speed;
  auto& p = particles_;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double x = p.position[i].x();
    if (p.body[i] >= 0 || (x >= frozen_x0_ && x <= frozen_x1_)) continue;
    const bool near_edge = x >= frozen_x0_ - band && x <= frozen_x1_ + band;
    if (p.kind[i] == Kind::fluid) {
      const double mass = case_.rho * p.volume[i];
      const double density = density_from_pressure(p.pressure[i], case_.rho, c, case_.gamma);
      frozen_totals_[0] += mass / density;
      frozen_totals_[1] += mass * case_.g * p.position[i].y();
      frozen_totals_[2] += mass * tait_internal_energy(density / case_.rho, c, case_.gamma);
      frozen_[i] = 1;
      p.velocity[i].setZero();
      r_next_[i] = r_star_[i] = p.position[i];
      p.kind[i] = near_edge ? Kind::wall : Kind::dummy;
    } else if (!near_edge) {
      p.kind[i] = Kind::dummy;
    }
  }
  dormant_ = 0;
  for (std::size_t i = 0; i < p.size(); ++i) dormant_ += p.kind[i] == Kind::dummy && fill_kind_[i] != Kind::dummy;
  freezes_made_.push_back(f);
  lists_stale_ = true;
}

// A resumed run: the kinds and freezes of its checkpoint, if these gauges
// and this time.end allow what it froze; then the planned freezes not
// made yet.
void Solver::restore_frozen(const Checkpoint& from) {
  auto& p = particles_;
  if (from.kind.size() != p.size()) throw CaseError("the checkpoint's kinds do not fit the scene");
  for (std::size_t k = 0; k + 2 < from.freezes.size(); k += 3) {
    const Economy::Freeze f{from.freezes[k], from.freezes[k + 1], from.freezes[k + 2]};
    if (!economy_.allows(f))
      throw CaseError("the checkpoint's run froze the water outside x in [" + metres(f.x0) + ", " + metres(f.x1) +
                      "] m at t = " + metres(f.time) + " s (scene.freeze: what its gauges no longer saw by its "
                      "time.end); these gauges and time.end = " + metres(case_.t_end) +
                      " s need it: run the case again from the start (or with scene.freeze = false)");
    move_frozen_edges(f);
    freezes_made_.push_back(f);
  }
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Kind was = fill_kind_[i], now = from.kind[i];
    const bool frozen = was == Kind::fluid && (now == Kind::wall || now == Kind::dummy);
    if (now != was && !frozen && !(now == Kind::dummy && p.body[i] < 0))
      throw CaseError("the checkpoint's particle kinds do not follow from the scene's (particle " +
                      std::to_string(i) + "): resume with the case it was written from");
    p.kind[i] = now;
    frozen_[i] = frozen;
    if (frozen) r_next_[i] = r_star_[i] = p.position[i];
    dormant_ += now == Kind::dummy && was != Kind::dummy;
  }
  std::copy_n(from.frozen_totals.begin(), 3, frozen_totals_.begin());
  // Skip the planned freezes that freeze nothing more (a side at the
  // modelled water's edge freezes nothing).
  auto covered = [&](const Economy::Freeze& f) {
    return (f.x0 <= economy_.x0 + 1e-9 || f.x0 <= frozen_x0_) && (f.x1 >= economy_.x1 - 1e-9 || f.x1 >= frozen_x1_);
  };
  while (next_freeze_ < economy_.freezes.size() && covered(economy_.freezes[next_freeze_])) ++next_freeze_;
}

}  // namespace mpe
