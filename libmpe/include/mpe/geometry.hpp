#pragma once
// Small geometric helpers shared by bed shapes and the scene builder.
#include <vector>

#include "mpe/particles.hpp"

namespace mpe {

// Points along the polyline at equal arc-length spacing close to `spacing`,
// both ends included.
std::vector<Vec2> resample_polyline(const std::vector<Vec2>& line, double spacing);

}  // namespace mpe
