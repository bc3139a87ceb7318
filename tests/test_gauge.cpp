// Wave gauges (method.md §9): the height where the water's smoothed volume
// falls to half, found above the highest surface fluid particles on each
// side, and no reading rather than an invented one.
#include <catch2/catch.hpp>

#include <cmath>

#include "mpe/gauge.hpp"

namespace {

constexpr double l0 = 0.002;
constexpr double x0 = 0.1;

// The surface particles' centres lie on the sloping line y = 0.04 + 0.1 (x -
// x0) at x0 + k l0, k in [0, n), with a column of interior fluid under each
// one; spaced l0 apart, each stands for the water up to l0 / 2 above it.
// On a lattice the kernel's half level is within 0.005 l0 of that.
double centres(double x) { return 0.04 + 0.1 * (x - x0); }
double surface(double x) { return centres(x) + 0.5 * l0; }

mpe::Particles sloping_surface(int n = 20) {
  mpe::Particles p;
  for (int k = 0; k < n; ++k) {
    const double x = x0 + k * l0;
    for (int layer = 3; layer >= 1; --layer) p.add({x, centres(x) - layer * l0}, mpe::Kind::fluid, -1, l0 * l0);
    p.add({x, centres(x)}, mpe::Kind::fluid, -1, l0 * l0);
    p.free_surface.back() = 1;
  }
  return p;
}

}  // namespace

TEST_CASE("gauge reads the water's surface over a sloping lattice", "[gauge]") {
  const mpe::Particles p = sloping_surface();
  for (double offset : {5.3, 5.5, 8.01, 12.99}) {
    const double xg = x0 + offset * l0;
    mpe::WaveGauge g("g", xg, l0);
    const auto y = g.level(p);
    REQUIRE(y.has_value());
    CHECK(std::abs(*y - surface(xg)) < 0.006 * l0);
    // The offset (what the rule reads above water at rest) is subtracted.
    CHECK(std::abs(*mpe::WaveGauge("g", xg, l0, 0.1 * l0).level(p) - (*y - 0.1 * l0)) < 1e-15);
  }
}

// Lone particles, water thinner than the kernel: the top centres, joined by a
// line, plus the rest state's half spacing.
TEST_CASE("gauge on a particle counts it on the left side", "[gauge]") {
  mpe::Particles p;
  p.add({1.0, 0.05}, mpe::Kind::fluid, -1, l0 * l0);
  p.add({1.0 + l0, 0.07}, mpe::Kind::fluid, -1, l0 * l0);
  p.free_surface.assign(2, 1);
  mpe::WaveGauge g("g", 1.0, l0);
  const auto y = g.level(p);
  REQUIRE(y.has_value());
  CHECK(std::abs(*y - (0.05 + 0.5 * l0)) < 1e-12);
}

TEST_CASE("gauge uses the highest particle on each side, not the nearest", "[gauge]") {
  mpe::Particles p;
  // Left: a nearer low particle and a farther high one; right likewise.
  p.add({1.0 - 0.5 * l0, 0.040}, mpe::Kind::fluid, -1, l0 * l0);
  p.add({1.0 - 1.5 * l0, 0.046}, mpe::Kind::fluid, -1, l0 * l0);
  p.add({1.0 + 0.5 * l0, 0.041}, mpe::Kind::fluid, -1, l0 * l0);
  p.add({1.0 + 1.5 * l0, 0.050}, mpe::Kind::fluid, -1, l0 * l0);
  p.free_surface.assign(4, 1);
  mpe::WaveGauge g("g", 1.0, l0);
  const auto y = g.level(p);
  REQUIRE(y.has_value());
  // Line through (1 - 1.5 l0, 0.046) and (1 + 1.5 l0, 0.050): midpoint.
  CHECK(std::abs(*y - (0.048 + 0.5 * l0)) < 1e-12);
}

TEST_CASE("gauge elevation is measured from its reference", "[gauge]") {
  const mpe::Particles p = sloping_surface();
  const double xg = x0 + 7.25 * l0;
  mpe::WaveGauge g("probe", xg, l0);
  CHECK(g.name() == "probe");
  CHECK(g.x() == xg);
  CHECK(g.reference() == 0.0);
  g.set_reference(surface(x0));
  CHECK(g.reference() == surface(x0));
  const auto eta = g.elevation(p);
  REQUIRE(eta.has_value());
  CHECK(std::abs(*eta - (*g.level(p) - surface(x0))) < 1e-15);
  CHECK(std::abs(*eta - 0.1 * 7.25 * l0) < 0.006 * l0);
}

TEST_CASE("gauge gives no reading when one side is missing", "[gauge]") {
  const mpe::Particles p = sloping_surface(20);
  const double last = x0 + 19 * l0;
  // Right of the last particle: only a left side.
  mpe::WaveGauge right_missing("r", last + 0.5 * l0, l0);
  CHECK_FALSE(right_missing.level(p).has_value());
  CHECK_FALSE(right_missing.elevation(p).has_value());
  // Left of the first particle: only a right side.
  mpe::WaveGauge left_missing("l", x0 - 0.5 * l0, l0);
  CHECK_FALSE(left_missing.level(p).has_value());
  // A gap in the surface wider than the window on one side.
  mpe::Particles gap;
  gap.add({1.0 - 0.5 * l0, 0.04}, mpe::Kind::fluid, -1, l0 * l0);
  gap.add({1.0 + 2.5 * l0, 0.04}, mpe::Kind::fluid, -1, l0 * l0);
  gap.free_surface.assign(2, 1);
  CHECK_FALSE(mpe::WaveGauge("g", 1.0, l0).level(gap).has_value());
}

TEST_CASE("gauge gives no reading with no surface particle within 2 l0", "[gauge]") {
  const mpe::Particles p = sloping_surface(20);
  CHECK_FALSE(mpe::WaveGauge("far", x0 + 40 * l0, l0).level(p).has_value());
  CHECK_FALSE(mpe::WaveGauge("far", x0 - 10 * l0, l0).level(p).has_value());
  CHECK_FALSE(mpe::WaveGauge("empty", 1.0, l0).level(mpe::Particles{}).has_value());
}

TEST_CASE("gauge ignores non-surface and non-fluid particles", "[gauge]") {
  mpe::Particles p = sloping_surface();
  const double xg = x0 + 6.4 * l0;
  const double expected = *mpe::WaveGauge("g", xg, l0).level(p);
  // Higher than the surface but not on it: interior fluid (splash), and
  // boundary particles flagged as surface by the detector.
  p.add({xg - 0.3 * l0, 1.0}, mpe::Kind::fluid, -1, l0 * l0);
  p.add({xg + 0.3 * l0, 1.0}, mpe::Kind::fluid, -1, l0 * l0);
  for (mpe::Kind k : {mpe::Kind::wall, mpe::Kind::dummy, mpe::Kind::msd}) {
    p.add({xg - 0.2 * l0, 2.0}, k);
    p.free_surface.back() = 1;
    p.add({xg + 0.2 * l0, 2.0}, k);
    p.free_surface.back() = 1;
  }
  const auto y = mpe::WaveGauge("g", xg, l0).level(p);
  REQUIRE(y.has_value());
  CHECK(*y == expected);
  CHECK(std::abs(*y - surface(xg)) < 0.006 * l0);

  // Only non-surface fluid and surface-flagged walls near a gauge: no reading.
  mpe::Particles q;
  q.add({1.0 - l0, 0.04}, mpe::Kind::fluid, -1, l0 * l0);
  q.add({1.0 + l0, 0.04}, mpe::Kind::fluid, -1, l0 * l0);
  q.add({1.0 - l0, 0.05}, mpe::Kind::wall);
  q.add({1.0 + l0, 0.05}, mpe::Kind::msd);
  q.free_surface = {0, 0, 1, 1};
  CHECK_FALSE(mpe::WaveGauge("g", 1.0, l0).level(q).has_value());
}

TEST_CASE("a splash above the water reads as the water under it", "[gauge]") {
  // A droplet, a pair and a spray (particles 2 l0 apart) in the air over the
  // gauge, flagged as surface as the detector flags them: the kernel never
  // fills to half there, so the reading is the water's. (A reading of the
  // droplet would be its height plus l0/2: a wave that is not there. A row
  // l0 apart fills to 0.57 at its centres: it is water, a jet, and is read.)
  const double xg = x0 + 9.3 * l0;
  const double expected = *mpe::WaveGauge("g", xg, l0).level(sloping_surface());
  CHECK(std::abs(expected - surface(xg)) < 0.006 * l0);
  for (double above : {4.0, 10.0, 40.0}) {
    const double y = surface(xg) + above * l0;
    mpe::Particles drop = sloping_surface(), pair = sloping_surface(), spray = sloping_surface();
    auto splash = [](mpe::Particles& p, mpe::Vec2 r) {
      p.add(r, mpe::Kind::fluid, -1, l0 * l0);
      p.free_surface.back() = 1;
    };
    splash(drop, {xg - 0.4 * l0, y});
    splash(pair, {xg - 0.5 * l0, y});
    splash(pair, {xg + 0.6 * l0, y + 0.3 * l0});
    for (int k = -3; k <= 3; ++k) splash(spray, {xg + 2 * k * l0, y});
    for (mpe::Particles* p : {&drop, &pair, &spray}) {
      const auto level = mpe::WaveGauge("g", xg, l0).level(*p);
      REQUIRE(level.has_value());
      CHECK(std::abs(*level - expected) < 1e-9);
    }
  }
}

namespace {

// A flat surface whose rows are squeezed to a spacing sx and stretched to
// l0^2 / sx apart (each particle keeps the area l0^2), centres of the top row
// at y = top, staggered as the relaxed rest state is, the top two rows
// flagged as surface (the detector flags both at rest).
mpe::Particles squeezed(double sx, double top) {
  mpe::Particles p;
  const double sy = l0 * l0 / sx;
  for (int row = 0; row < 6; ++row)
    for (int k = -40; k <= 40; ++k) {
      p.add({1.0 + (k + 0.5 * (row % 2)) * sx, top - row * sy}, mpe::Kind::fluid, -1, l0 * l0);
      p.free_surface.back() = row < 2;
    }
  return p;
}

}  // namespace

TEST_CASE("a crest's stretched rows read the water's height, not their top centres", "[gauge]") {
  constexpr double top = 0.05;
  // At rest (sx = l0) the top centres plus l0/2. Where a crest squeezes the
  // rows (0.6 l0 apart along and 1.7 l0 across under a solitary wave of
  // 0.5 h) the water stands 0.83 l0 above them, where a trough stretches
  // them (1.25 l0) 0.4 l0. Within 0.035 l0 (the kernel's error on rows that
  // far apart); the top centres plus l0/2 would be 0.33 l0 low at 0.6.
  for (double sx : {1.0, 0.6, 0.8, 1.25}) {
    const mpe::Particles p = squeezed(sx * l0, top);
    for (double xg : {1.0, 1.0 + 0.3 * sx * l0, 1.0 - 0.77 * sx * l0}) {
      const auto y = mpe::WaveGauge("g", xg, l0).level(p);
      REQUIRE(y.has_value());
      CHECK(std::abs(*y - (top + 0.5 * l0 / sx)) < (sx < 0.7 ? 0.035 : 0.012) * l0);
      // The paper's rule, kept for comparison: the top centres + l0/2.
      const auto paper = mpe::WaveGauge("g", xg, l0, 0.1 * l0, true).level(p);
      REQUIRE(paper.has_value());
      CHECK(std::abs(*paper - (top + 0.5 * l0)) < 1e-12);
    }
  }
}

TEST_CASE("a profile of readings is the gauges' readings", "[gauge]") {
  // One sort of the fluid by x for many points: the same rule, the same
  // readings (to the order of the kernel sums), NaN where a gauge has none.
  mpe::Particles p = sloping_surface(20);
  const mpe::Particles crest = squeezed(0.6 * l0, 0.06);
  for (std::size_t i = 0; i < crest.size(); ++i) {
    p.add(crest.position[i], mpe::Kind::fluid, -1, l0 * l0);
    p.free_surface.back() = crest.free_surface[i];
  }
  p.add({0.5, 0.2}, mpe::Kind::wall);
  std::vector<double> xs;
  for (double x = x0 - 3 * l0; x < x0 + 25 * l0; x += 0.37 * l0) xs.push_back(x);
  for (double x = 0.98; x < 1.02; x += 0.29 * l0) xs.push_back(x);
  const std::vector<double> y = mpe::WaveGauge::levels(p, xs, l0, 0.04 * l0);
  REQUIRE(y.size() == xs.size());
  int read = 0;
  for (std::size_t k = 0; k < xs.size(); ++k) {
    const auto one = mpe::WaveGauge("g", xs[k], l0, 0.04 * l0).level(p);
    CHECK(one.has_value() == !std::isnan(y[k]));
    if (!one) continue;
    CHECK(std::abs(*one - y[k]) < 1e-12);
    ++read;
  }
  CHECK(read > 100);
  CHECK(std::isnan(y.front()));  // left of the first particle
}
