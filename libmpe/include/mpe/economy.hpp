#pragma once
// Scene economy: build only the part of a scene that can change what it
// measures (scene.trim, README "Scene economy").
//
// The water starts at rest, so every wave starts at a source: a body over
// its path, or water the fill leaves out of balance (a region whose top is
// not the still-water level, a side that ends in air). A wall put at x_w
// closes the cut; its reflection can reach the gauges only along a path
// source -> x_w -> gauge, travelled at no more than the fastest gravity
// signal c_g. The cut is kept where that path takes longer than the run:
//
//   t + (|x_w - S(t)| + |x_w - x_gauge|) / c_g >= t_end  for every source
//   point S(t) active at t in [0, t_end],
//
// with c_g = 1.5 sqrt(g H), H the deepest water: a solitary wave at the
// breaking limit a = 0.78 H travels at 1.33 sqrt(g H), and 1.5 leaves 12 %
// over it; 2 sqrt(g H) where water slumps (a dam break's front). The cut
// also stays 4 h from every source (the flow that does not propagate
// decays over a few depths) and 2 r_e beyond every gauge. Each side is cut
// independently, and a side is left whole when the cut saves less than 5 %
// of the water's length (or the scene's own wall is within the reach).
//
// As the run goes on, the gauges' reach shrinks: water beyond an edge x_f
// from which no signal leaving at t can reach a gauge by t_end,
//
//   t + (|x_f - x_gauge| - 4 h) / c_g >= t_end,  and 4 h from every
//   source's path after t,
//
// is frozen at t (scene.freeze): its particles stop where they are and
// become wall particles (those within reach of the water still moving) or
// dormant dummies. A frozen edge is a wall put in at t, so the argument of
// the cut covers it: what reflects there, and what the freeze itself sends
// out, arrive after t_end.
#include <memory>
#include <string>
#include <vector>

#include "mpe/bed_shape.hpp"
#include "mpe/case.hpp"
#include "mpe/seabed_motion.hpp"

namespace mpe {

struct Economy {
  bool trimmed = false;
  // What was left out, or why nothing was (for the progress line and run.json).
  std::string note;
  double x0 = 0, x1 = 0;            // the modelled water's x-range (m)
  double full_x0 = 0, full_x1 = 0;  // the whole scene's water (m)
  double signal_speed = 0;          // c_g (m/s); 0 when not computed
  // Freezing (scene.freeze): from `time` on, the water outside [x0, x1] is
  // frozen; in time order, each edge further in than the one before.
  struct Freeze {
    double time, x0, x1;  // s, m
  };
  std::vector<Freeze> freezes;
  // The edges the gauges allow at each sample time (the freezes are drawn
  // from them), for a resumed run's check of the freezes its checkpoint made.
  std::vector<double> sample_time, allowed_x0, allowed_x1;
  // Whether a freeze made at `f.time` is allowed here: each edge no further
  // in than these gauges and this time.end allow at that time (or at the
  // modelled water's edge, x0 or x1: not frozen).
  bool allows(const Freeze& f) const;
};

// The range of the case's water that the gauges need by c.t_end, given
// each body's shape and motion (in c.bodies' order). Not trimmed when
// c.trim is off, the case has no gauges, nothing forces the water (all of
// it is then the measurement: a scene at rest), or no side can be cut.
Economy plan_economy(const Case& c, const std::vector<std::shared_ptr<BedShape>>& shapes,
                     const std::vector<std::shared_ptr<SeabedMotion>>& motions);

// The same, with the bodies' plug-ins made from the case (what a Solver of
// it would model, without building it). Throws CaseError on a bad case.
Economy plan_economy(const Case& c);

// The case's water and walls cut to x in [x0, x1], each cut side closed by a
// vertical wall as tall as the scene's tallest wall (at least h over the
// water's top); its gauges, bodies and everything else unchanged.
Case trim_case(const Case& c, double x0, double x1);

}  // namespace mpe
