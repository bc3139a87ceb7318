// Scene building: wall layers with full support, the surface test on the
// initial lattice, body-fitted bodies, and the time-step limits.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include <omp.h>

#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "mpe/boundary.hpp"
#include "mpe/case.hpp"
#include "mpe/registry.hpp"
#include "mpe/solver.hpp"
#include "scenes.hpp"

using namespace mpe;

using test::add_bump;
using test::tank;

TEST_CASE("wall particles have full support on the initial lattice", "[scene]") {
  for (const char* lattice : {"staggered", "square", "hexagonal"})
  for (double re : {3.1, 4.0}) {
    // Water of whole rows (hexagonal rows are 0.93 l0 apart: 22 of them), so
    // that the fill does not stretch them to fit the depth. The boundary
    // that reads the walls' own number densities (the default's bed is
    // thinner: the test below).
    Case c = tank(re, lattice);
    c.boundary = {"wall_particles", Params("boundary")};
    if (std::string(lattice) == "hexagonal") {
      c.depth = 22 * 0.002 * std::sqrt(std::sqrt(3.0) / 2);
      c.fluid[0].y1 = c.depth;
    }
    Solver s(c);
    const auto& p = s.particles();
    const double n0 = s.lattice().n0;
    int checked = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      // Wall particles under water, away from the surface and the corners' outside.
      if (p.kind[i] != Kind::wall || p.position[i].y() > 0.03) continue;
      INFO("wall particle at " << p.position[i].x() << ", " << p.position[i].y());
      CHECK(std::abs(p.number_density[i] / n0 - 1.0) < 1e-4);
      ++checked;
    }
    CHECK(checked > 100);
    // 2 dummy layers at r_e = 3.1 l0, 3 at 4.0 l0 (method.md §8), one more on
    // a shifted lattice (its shifted rows), and one more again where the
    // hexagonal rows 0.93 l0 apart reach less far: count the bed's rows.
    std::set<long> rows;
    const double dy = s.lattice().dy;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.kind[i] == Kind::dummy && std::abs(p.position[i].x() - 0.05) < 0.02)
        rows.insert(std::lround(p.position[i].y() / dy - 0.5));
    const std::string name = lattice;
    CHECK(rows.size() == (re == 3.1 ? 2u : 3u) + (name != "square" ? 1u : 0u) + (name == "hexagonal" ? 1u : 0u));
  }
}

namespace {

// The default boundary with the bed built whole, as a boundary that reads
// the walls' number densities has it.
class WholeBed final : public Boundary {
 public:
  explicit WholeBed(std::unique_ptr<Boundary> b) : b_(std::move(b)) {}
  int pressure_layers() const override { return b_->pressure_layers(); }
  int dummy_layers() const override { return b_->dummy_layers(); }
  bool reads_wall_number_density() const override { return true; }
  void wall_pressure(const Configuration& c, const Vec2& g, double rho, std::span<double> p) const override {
    b_->wall_pressure(c, g, rho, p);
  }

 private:
  std::unique_ptr<Boundary> b_;
};

// Solid particles (bed, dummies, a deforming bed's own) within l0/2 of x,
// away from the side walls: one a row for x a quarter spacing off a node.
std::size_t solid_rows_at(const Solver& s, double x) {
  std::size_t n = 0;
  const auto& p = s.particles();
  for (std::size_t i = 0; i < p.size(); ++i)
    n += p.kind[i] != Kind::fluid && std::abs(p.position[i].x() - x) < 0.5 * s.lattice().dx;
  return n;
}

std::vector<std::pair<double, double>> sorted_fluid(const Solver& s) {
  std::vector<std::pair<double, double>> r;
  const auto& p = s.particles();
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.kind[i] == Kind::fluid) r.emplace_back(p.position[i].x(), p.position[i].y());
  std::sort(r.begin(), r.end());
  return r;
}

}  // namespace

TEST_CASE("the bed is only as deep as the fluid's support reaches: the same run as with the whole bed",
          "[scene]") {
  Registry<Boundary>::storage().add(
      {"whole_bed", "the default boundary, the bed built whole", {}, [](const Params&, const PluginContext& ctx) {
         return std::make_unique<WholeBed>(
             Registry<Boundary>::instance().create("extrapolated", Params("boundary"), ctx));
       }});
  omp_set_num_threads(1);
  // A rigid bump sliding over the flat bed, and a deforming Gaussian whose
  // flanks reach a slope of 0.8 (the fluid beside a column then reaches
  // r_e sqrt(1 + 0.8^2) = 3.97 l0 below the bed at r_e = 3.1 l0).
  const double A = 0.01, beta = std::pow(0.8 / (A * std::exp(-0.5)), 2) / 2, xc = 0.12;
  for (const std::string scene : {"rigid bump", "deforming Gaussian"}) {
    INFO(scene);
    Case c = tank(3.1, "staggered", 0.3);
    c.t_end = 0.2;
    if (scene == "rigid bump") {
      add_bump(c, 0.1, 0.3);
    } else {
      BodySpec b;
      b.x_center = xc, b.mode = "deforming";
      b.shape = {"gaussian", Params("body.0.shape").set("amplitude", A).set("beta", beta)};
      b.motion = {"instantaneous", Params("body.0.motion").set("speed", 0.2)};
      c.bodies.push_back(b);
    }
    Solver thin(c);
    Case whole_case = c;
    whole_case.boundary = {"whole_bed", Params("boundary")};
    Solver whole(whole_case);
    const double dy = thin.lattice().dy;
    // Rows within r_e of the bed: 3 (0.5, 1.5, 2.5 l0 deep); the whole bed 5.
    CHECK(solid_rows_at(thin, 0.2505) == 3);
    CHECK(solid_rows_at(whole, 0.2505) == 5);
    if (scene == "deforming Gaussian") {
      CHECK(solid_rows_at(thin, xc + 0.0005) == 4);  // under the deforming bed: 3.5 l0 < 3.97 l0
      CHECK(solid_rows_at(whole, xc + 0.0005) == 5);
    }
    // The side walls keep every layer (water over a wall's top meets them all).
    auto layers_at_mid_depth = [&](const Solver& s) {
      std::size_t n = 0;
      const auto& p = s.particles();
      for (std::size_t i = 0; i < p.size(); ++i)
        n += p.kind[i] != Kind::fluid && p.position[i].x() < 0 && p.position[i].y() >= 0.02 &&
             p.position[i].y() < 0.02 + dy;
      return n;
    };
    CHECK(layers_at_mid_depth(thin) == layers_at_mid_depth(whole));
    CHECK(layers_at_mid_depth(thin) >= 4);
    CHECK(thin.particles().size() < whole.particles().size());
    // Nothing the fluid reads is left out: the same water, bit for bit.
    REQUIRE(sorted_fluid(thin) == sorted_fluid(whole));
    for (int k = 0; k < 150; ++k) thin.step(), whole.step();
    CHECK(sorted_fluid(thin) == sorted_fluid(whole));
  }
}

TEST_CASE("the surface test flags the top layer only on a flat lattice", "[scene][surface]") {
  Solver s(tank());
  const auto& p = s.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.kind[i] != Kind::fluid) continue;
    const Vec2& r = p.position[i];
    if (r.x() < 0.01 || r.x() > 0.09) continue;  // corners aside
    const bool top = r.y() > 0.038;
    INFO("particle at " << r.x() << ", " << r.y());
    CHECK(static_cast<bool>(p.free_surface[i]) == top);
  }
}

TEST_CASE("bodies are body-fitted and displace the fluid", "[scene][msd]") {
  Case c = tank();
  add_bump(c, 0.05, 0.5);
  c.t_end = 0.04;  // before the bump reaches the wall
  Solver s(c);
  const auto& p = s.particles();
  std::size_t msd = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec2& r = p.position[i];
    const double q = 2 * (r.x() - 0.05) / 0.049, e = q * q + (r.y() / 0.0065) * (r.y() / 0.0065);
    if (p.kind[i] == Kind::fluid) CHECK(e > 1.0);  // no water inside the bump
    if (p.body[i] == 0 && p.kind[i] == Kind::msd && e > 0.5) {
      // The surface layer lies l0/2 inside the curve (the bed's convention).
      double best = 1e9;
      for (double x = -0.0245; x <= 0.0245; x += 1e-6) {
        const double y = 0.0065 * std::sqrt(std::max(0.0, 1 - (x / 0.0245) * (x / 0.0245)));
        best = std::min(best, std::hypot(r.x() - 0.05 - x, r.y() - y));
      }
      if (best < 0.75 * c.l0) {
        CHECK(best == Approx(0.5 * c.l0).epsilon(0.05));
        ++msd;
      }
    }
  }
  CHECK(msd > 20);  // ~ arc length / l0
}

TEST_CASE("a rigid body's layers reach down to the fluid's first row: no slot under its feet", "[scene][msd]") {
  // The lowest particle of each outer layer, on each side, at y = l0/2 (a
  // spacing above the bed's top row): higher, it leaves a slot under the
  // body into which a moving body drives the water ahead of it.
  for (const char* shape : {"semi_ellipse", "block"}) {
    INFO(shape);
    Case c = tank();
    BodySpec b;
    b.x_center = 0.05;
    b.shape = {shape, Params("body.0.shape").set("length", 0.049).set("height", 0.02)};
    b.motion = {"instantaneous", Params("body.0.motion").set("speed", 0.5)};
    c.bodies.push_back(b);
    c.t_end = 0.02;
    Solver s(c);
    const auto& p = s.particles();
    double left = 1e9, right = 1e9;  // lowest y of the body's outer (msd) layers on each side
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.body[i] != 0 || p.kind[i] != Kind::msd) continue;
      double& side = p.position[i].x() < 0.05 ? left : right;
      side = std::min(side, p.position[i].y());
    }
    CHECK(left == Approx(0.5 * c.l0).epsilon(0.02));
    CHECK(right == Approx(0.5 * c.l0).epsilon(0.02));
  }
}

TEST_CASE("a deforming bed carries its shape on the bed's own particles", "[scene][msd]") {
  // A Gaussian 0.5 l0 high: too thin for a rigid body, carried by the bed.
  const double A = 0.001, beta = 4000, xc = 0.04, U = 0.2;
  auto f = [&](double s) { return A * std::exp(-beta * s * s); };
  Case c = tank();
  c.t_end = 0.05;
  BodySpec b;
  b.x_center = xc;
  b.shape = {"gaussian", Params("body.0.shape").set("amplitude", A).set("beta", beta)};
  b.motion = {"instantaneous", Params("body.0.motion").set("speed", U)};
  c.bodies.push_back(b);
  REQUIRE_THROWS_WITH(Solver(c), Catch::Contains("too thin for a rigid body"));
  c.bodies[0].mode = "deforming";
  Solver s(c);
  const auto& p = s.particles();
  // Body particles are bed rows (y = -(k + 1/2) l0) raised by f where they stand.
  auto on_bed = [&](std::size_t i, double X) {
    const double rest = p.position[i].y() - f(p.position[i].x() - xc - X);
    const double rows = -rest / c.l0 - 0.5;
    return std::abs(rows - std::round(rows)) < 1e-9 && rows > -0.5;
  };
  std::size_t moving = 0, raised = 0;
  std::vector<double> x0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.body[i] == 0) {
      CHECK(on_bed(i, 0.0));
      ++moving;
      raised += f(p.position[i].x() - xc) > 1e-6;
    }
  CHECK(raised > 20);
  // Over the bump the water starts on the raised bed, half a spacing above it.
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.kind[i] == Kind::fluid) CHECK(p.position[i].y() >= f(p.position[i].x() - xc) + 0.25 * c.l0);
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.body[i] == 0) x0.push_back(p.position[i].x());
  for (int k = 0; k < 50; ++k) s.step();
  std::size_t m = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.body[i] == 0) {
      CHECK(p.position[i].x() == x0[m++]);  // each stays in its column
      CHECK(on_bed(i, U * s.time()));        // riding the shape moved by U t
      CHECK(p.velocity[i].x() == 0.0);
    }
  CHECK(m == moving);
  // A deformation needs a smooth shape: a semi-ellipse's feet are vertical.
  c.bodies[0].shape = {"semi_ellipse", Params("body.0.shape").set("length", 0.02).set("height", 0.004)};
  REQUIRE_THROWS_WITH(Solver(c), Catch::Contains("body.0.mode") && Catch::Contains("rigid"));
}

TEST_CASE("physical nonsense is refused before the scene is built, with the reason", "[scene][refusal]") {
  using Catch::Contains;
  SECTION("a rigid body under one l0 tall") {
    Case c = tank(3.1, "staggered", 0.3);
    add_bump(c, 0.1, 0.1);
    c.t_end = 0.1;
    c.l0 = 0.0065 / 0.9;  // the bump 0.9 l0 tall
    REQUIRE_THROWS_WITH(Solver(c), Contains("body.0 is 0.9 l0 tall") && Contains("l0 <= 0.0065 m"));
    c.l0 = 0.0065 / 1.1;
    CHECK_NOTHROW(Solver(c));
  }
  SECTION("a body outside the water, or in a wall") {
    Case c = tank(3.1, "staggered", 0.3);
    add_bump(c, 0.5, 0.1);  // beyond the tank's right wall at x = 0.3
    REQUIRE_THROWS_WITH(Solver(c), Contains("body.0 spans [0.4755, 0.5245] m at the start") &&
                                       Contains("outside the water's x-range [0, 0.3]"));
    c.bodies[0].x_center = 0.01;  // half of it in the left wall
    REQUIRE_THROWS_WITH(Solver(c), Contains("body.0 spans [-0.0145, 0.0345] m at the start"));
    c.bodies[0].x_center = 0.1;
    c.walls.push_back({0.11, 0.13, 0.0, 0.02});  // a step the bump starts inside
    REQUIRE_THROWS_WITH(Solver(c), Contains("overlaps the wall [0.11, 0.13] x [0, 0.02] m"));
  }
  SECTION("a motion that drives a body through a wall within the run") {
    Case c = tank(3.1, "staggered", 0.3);
    add_bump(c, 0.1, 0.5);
    c.t_end = 0.5;  // the bump's front reaches x = 0.3 at t = 0.351 s
    REQUIRE_THROWS_WITH(Solver(c), Contains("at t = 0.35") && Contains("its motion drives it there") &&
                                       Contains("'time.end'"));
    c.t_end = 0.3;
    CHECK_NOTHROW(Solver(c));
  }
  SECTION("a deforming bed that reaches the end of the water") {
    Case c = tank(3.1, "staggered", 0.3);
    BodySpec b;
    b.mode = "deforming";
    b.x_center = 0.05;  // the Gaussian is 0.78 l0 high at the left wall
    b.shape = {"gaussian", Params("body.0.shape").set("amplitude", 0.004).set("beta", 400.0)};
    b.motion = {"instantaneous", Params("body.0.motion").set("speed", 0.1)};
    c.bodies.push_back(b);
    REQUIRE_THROWS_WITH(Solver(c), Contains("body.0 (deforming, x_center = 0.05 m) reaches the end of the water at the start"));
    c.bodies[0].x_center = 0.15;
    c.t_end = 0.05;
    CHECK_NOTHROW(Solver(c));
  }
  SECTION("a gauge outside the water, or on a body above it") {
    Case c = tank(3.1, "staggered", 0.3);
    c.gauges.push_back({"far", 0.7, "volume"});
    REQUIRE_THROWS_WITH(Solver(c), Contains("'gauge.0.x' = 0.7 (gauge 'far') is outside the water") &&
                                       Contains("[0, 0.3]"));
    c.gauges[0].x = 0.15;
    BodySpec b;
    b.x_center = 0.15;
    b.shape = {"block", Params("body.0.shape").set("length", 0.04).set("height", 0.05)};
    b.motion = {"instantaneous", Params("body.0.motion").set("speed", 0.0)};
    c.bodies.push_back(b);
    REQUIRE_THROWS_WITH(Solver(c), Contains("stands on body.0, which is taller than the water"));
  }
}

TEST_CASE("time step: Courant default, a user dt that breaks a limit is refused", "[scene][dt]") {
  Case c = tank();
  Solver s(c);
  const double sound = s.context().sound_speed;
  CHECK(sound == Approx(5 * std::sqrt(9.81 * 0.04)));
  CHECK(s.dt() == Approx(0.3 * c.l0 / sound));
  CHECK(s.dt() < s.dt_limit());
  c.dt = 1e-3 * 0.9;
  REQUIRE_THROWS_WITH(Solver(c), Catch::Contains("time.dt") && Catch::Contains("limit"));
  c.dt = 2e-4;
  CHECK(Solver(c).dt() == 2e-4);
}

TEST_CASE("neighbour lists hold every pair within r_e while a body moves (refreshes and rebuilds)", "[scene][neighbours]") {
  // The water a sliding bump pushes uses up its skin long before the rest:
  // those particles are re-anchored and their pairs listed again alone, and
  // the bumps' own pairs are listed in their frames (update_neighbours). At
  // every step the lists at r^k must still hold every pair closer than r_e,
  // each once, symmetrically. The second scene has two bumps closing on
  // each other (gap 0.012 m, then 0.003 m: pairs between the two bodies).
  // Both neighbour searches.
  for (const char* search : {"kdtree", "cell_list"})
  for (int bumps : {1, 2}) {
    Case c = tank(3.1, "staggered", bumps == 1 ? 0.2 : 0.25);
    c.neighbours.type = search;
    INFO("neighbour search " << search << ", bumps " << bumps);
    add_bump(c, 0.06, 0.6);
    if (bumps == 2) add_bump(c, 0.121, 0.2);
    c.t_end = 0.03;  // 120 steps
    Solver s(c);
    // r^{k+1} differs from r* (where the lists were last checked) by the
    // pressure correction dt^2 grad p / rho, far below 0.02 l0.
    const double re = s.context().re - 0.02 * c.l0, re2 = re * re;
    long checked = 0;
    for (int step = 0; step < 120; ++step) {
      s.step();
      if (step % 20 != 19) continue;
      const auto& r = s.particles().position;
      const auto& nb = s.neighbours();
      const long n = static_cast<long>(r.size());
      long missing = 0, duplicates = 0, asymmetric = 0;
      for (long i = 0; i < n; ++i) {
        std::set<int> listed(nb.of(i).begin(), nb.of(i).end());
        duplicates += static_cast<long>(nb.of(i).size() - listed.size());
        for (long j = 0; j < n; ++j) {
          if (j == i || (r[j] - r[i]).squaredNorm() >= re2) continue;
          if (!listed.count(static_cast<int>(j))) ++missing;
          const auto other = nb.of(j);
          if (std::find(other.begin(), other.end(), static_cast<int>(i)) == other.end()) ++asymmetric;
        }
      }
      CHECK(missing == 0);
      CHECK(duplicates == 0);
      CHECK(asymmetric == 0);
      ++checked;
    }
    CHECK(checked == 6);
    CHECK(s.list_refreshes() > 0);                              // the refresh path was taken
    CHECK(s.body_pair_listings() > s.neighbour_builds());        // and the bodies' frames were listed between builds
  }
}

TEST_CASE("place_fluid moves the fluid and rebuilds the lists, and refuses bad input", "[scene][neighbours]") {
  // The same water with its particles renumbered end to end: every particle
  // far from where its lists were built. A step must then give what the
  // same step gives the unchanged twin, which stale lists could not.
  Case c = tank(3.1, "staggered", 0.1);
  Solver s(c), twin(c);
  const auto& p = s.particles();
  std::vector<std::size_t> fluid;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.kind[i] == Kind::fluid) fluid.push_back(i);
  const std::size_t n = fluid.size();
  std::vector<Vec2> r(n), v(n, Vec2::Zero());
  for (std::size_t k = 0; k < n; ++k) r[k] = p.position[fluid[n - 1 - k]];
  s.place_fluid(r, v);
  s.step();
  twin.step();
  double dr = 0, dn = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = fluid[k], j = fluid[n - 1 - k];
    dr = std::max(dr, (p.position[i] - twin.particles().position[j]).norm());
    dn = std::max(dn, std::abs(p.number_density[i] - twin.particles().number_density[j]));
  }
  CHECK(dr < 1e-12);
  CHECK(dn < 1e-9);
  r.pop_back();
  CHECK_THROWS_WITH(s.place_fluid(r, v), Catch::Contains("one row per fluid particle"));
  r.emplace_back(std::nan(""), 0.0);
  CHECK_THROWS_WITH(s.place_fluid(r, v), Catch::Contains("not finite"));
}
