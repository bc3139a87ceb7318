#pragma once
// Shape f(s) of a seabed deformation body, s = x - x_c, on a flat bed y = 0,
// and its body-fitted particle layers (method.md §8).
#include <vector>

#include "mpe/particles.hpp"

namespace mpe {

class BedShape {
 public:
  static constexpr const char* concept_name = "bed shape";
  virtual ~BedShape() = default;
  // Height of the body surface above the bed (m) at s = x - x_c; 0 outside it.
  virtual double height(double s) const = 0;
  // The body occupies s in [-half_width, half_width] (m).
  virtual double half_width() const = 0;
  // The untruncated profile and the |s| beyond which it is negligible (below
  // 1e-6 of its peak): a deforming bed follows these, not the particle-built
  // height(), which may stop where the body gets thinner than a particle.
  virtual double surface(double s) const { return height(s); }
  virtual double extent() const { return half_width(); }
  // Whether (s, y) lies inside the body.
  virtual bool inside(double s, double y) const { return y >= 0 && y < height(s); }
  // Particle layer k: the surface offset inward along the normal by (k + 1/2) l0,
  // points at arc-length spacing close to l0, relative to (x_c, 0). Half a
  // spacing inside, as the flat bed's top row sits half a spacing below y = 0:
  // the fluid then meets the surface where the shape puts it (on the surface
  // itself, the body would stand l0/2 taller than its shape). A layer's feet
  // sit at y = l0/2, level with the fluid's first row and a spacing above
  // the bed's top row: a foot higher up (the resampled line's first point
  // above y = 0 is dropped, the next is near l0) leaves a slot between body
  // and bed into which a moving body drives the water ahead of it and
  // pinches it there. The default walks the graph y = f(s); shapes with
  // corners override it.
  virtual std::vector<Vec2> layer(int k, double l0) const;
};

}  // namespace mpe
