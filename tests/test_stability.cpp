// Stability where methods fail. A dam break onto a wall, coarse enough for
// CI (cases/dam_break.toml: a column 0.1 m wide and 0.2 m high released in
// a tank 0.4 m long); the front strikes the far wall at about 0.2 s. The default is run through the impact beside the
// same scene with one part of the method switched off at a time: the
// stabilisers, the minimum-pressure gradient (the plain p_j - p_i) and the
// correction matrix. What each does is printed; the default must be the
// stable one.
#include <catch2/catch.hpp>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "mpe/case_file.hpp"
#include "mpe/error.hpp"
#include "mpe/monitor.hpp"
#include "mpe/operators.hpp"
#include "mpe/solver.hpp"

using namespace mpe;

namespace {

// cases/dam_break.toml through its impact, with the library's default
// boundary and stabilisers (the case's own, wall_particles and shifting
// added, hold more: the tests below).
Case dam_break() {
  Case c = load_case(MPE_SOURCE_DIR "/cases/dam_break.toml");
  c.boundary = {"extrapolated", Params("boundary")};
  c.stabilisers = Case{}.stabilisers;
  c.t_end = 0.3;
  return c;
}

// Without the default's wall stop (a fluid particle closer than l0/2 to a
// solid one loses the velocity that closes the pair).
Case without_wall_stop(Case c) {
  const auto n = c.stabilisers.size();
  std::erase_if(c.stabilisers, [](const PluginSpec& s) { return s.type == "pair_repulsion"; });
  REQUIRE(c.stabilisers.size() == n - 1);
  return c;
}

struct Outcome {
  double time = 0;                // s reached
  std::optional<std::string> failure;
  double max_compression = 0;     // worst n / n0 - 1 over the run
  double min_pair_distance = 1;   // closest pair over the run (l0)
  double max_speed = 0;           // m/s
};

Outcome run(const Case& c) {
  Outcome o;
  Solver s(c);
  Monitor m(s, c.monitor);
  try {
    while (s.time() < c.t_end) {
      s.step();
      const Health& h = m.check(s);
      o.time = s.time();
      o.max_compression = std::max(o.max_compression, h.max_compression);
      o.min_pair_distance = std::min(o.min_pair_distance, h.min_pair_distance);
      o.max_speed = std::max(o.max_speed, h.max_speed);
      if ((o.failure = m.failure(s))) break;
    }
  } catch (const RunError& e) {
    o.failure = e.what();
  }
  return o;
}

// Where the free surface is no longer single-valued in x: the x of every
// column (l0 wide) in which the largest connected body of water (particles
// within 1.5 l0 of one another: spray that has left it does not count) has
// clear air, more than 3 l0 of it, between two of its particles.
std::vector<double> overturned_columns(const Particles& p, double l0) {
  std::vector<std::size_t> fluid;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.kind[i] == Kind::fluid) fluid.push_back(i);
  const std::size_t n = fluid.size();
  std::vector<std::size_t> parent(n);
  for (std::size_t i = 0; i < n; ++i) parent[i] = i;
  auto find = [&](std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  const double d = 1.5 * l0;
  auto cell_of = [&](const Vec2& r) {
    return std::pair<long, long>(static_cast<long>(std::floor(r.x() / d)), static_cast<long>(std::floor(r.y() / d)));
  };
  std::map<std::pair<long, long>, std::vector<std::size_t>> cells;
  for (std::size_t a = 0; a < n; ++a) cells[cell_of(p.position[fluid[a]])].push_back(a);
  for (const auto& [c, members] : cells)
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy) {
        const auto other = cells.find({c.first + dx, c.second + dy});
        if (other == cells.end()) continue;
        for (std::size_t a : members)
          for (std::size_t b : other->second)
            if (a < b && (p.position[fluid[a]] - p.position[fluid[b]]).squaredNorm() < d * d) parent[find(a)] = find(b);
      }
  std::map<std::size_t, std::size_t> size;
  for (std::size_t a = 0; a < n; ++a) ++size[find(a)];
  std::size_t main = 0, largest = 0;
  for (const auto& [root, k] : size)
    if (k > largest) main = root, largest = k;
  std::map<long, std::vector<double>> columns;
  for (std::size_t a = 0; a < n; ++a)
    if (find(a) == main) {
      const Vec2& r = p.position[fluid[a]];
      columns[static_cast<long>(std::floor(r.x() / l0))].push_back(r.y());
    }
  std::vector<double> out;
  for (auto& [k, ys] : columns) {
    std::sort(ys.begin(), ys.end());
    for (std::size_t j = 1; j < ys.size(); ++j)
      if (ys[j] - ys[j - 1] > 3 * l0) {
        out.push_back((k + 0.5) * l0);
        break;
      }
  }
  return out;
}

// Steps s to c.t_end with the monitor after every step, failing the test
// at the first limit passed (nothing non-finite, nothing outside the
// domain, no collapse); every `every` steps calls sample().
template <class Sample>
void run_watched(Solver& s, Monitor& m, const Case& c, long every, Sample sample) {
  while (s.time() < c.t_end - 1e-9) {
    s.step();
    m.check(s);
    INFO("t = " << s.time() << ": " << m.failure(s).value_or(""));
    REQUIRE_FALSE(m.failure(s));
    if (s.steps() % every == 0) sample();
  }
}

}  // namespace

TEST_CASE("a dam break: the default holds through the impact, each part switched off fails",
          "[stability]") {
  omp_set_num_threads(1);
  const Case base = dam_break();
  auto report = [](const std::string& name, const Outcome& o) {
    std::printf("dam break, %s: to %.3f s, worst n/n0 - 1 %.3f, closest pair %.3f l0, vmax %.2f m/s%s\n",
                name.c_str(), o.time, o.max_compression, o.min_pair_distance, o.max_speed,
                o.failure ? (", " + *o.failure).c_str() : "");
  };
  // The parts switched off one at a time, each with and without the
  // default's wall stop.
  Case no_stabiliser = base, plain_gradient = base, no_correction = base;
  no_stabiliser.stabilisers.clear();
  plain_gradient.min_pressure_weight = 0;
  no_correction.correction_matrix = false;
  std::map<std::string, Outcome> with, without;
  for (const auto& [name, c] : {std::pair{"default", base}, std::pair{"plain p_j - p_i", plain_gradient},
                                std::pair{"no correction matrix", no_correction}}) {
    with[name] = run(c);
    without[name] = run(without_wall_stop(c));
    report(name, with[name]);
    report(std::string(name) + ", no wall stop", without[name]);
  }
  const Outcome none = run(no_stabiliser);
  report("no stabiliser", none);

  const Outcome& def = with["default"];
  INFO("default: " << def.failure.value_or("survived"));
  REQUIRE_FALSE(def.failure);
  // Measured, the worst of every step: 0.151 at the impact, closest pair
  // 0.178 l0 (0.082 without the wall stop: a particle against the wall);
  // the monitor stops a run at 0.3 and 0.02 l0.
  CHECK(def.max_compression < 0.2);
  CHECK(def.min_pair_distance > 0.05);
  // The wall stop is not what holds the impact: without it the default
  // holds too, with the same worst compression.
  CHECK_FALSE(without["default"].failure);
  CHECK(without["default"].max_compression == Approx(def.max_compression).epsilon(0.05));
  // Measured: no stabiliser fails at 0.17 s by a pair collapse (0.019 l0;
  // compressed past 0.3 at 0.23 s before the pair loops went four at a time:
  // round-off picks which of the two comes first), the plain gradient and no
  // correction matrix without the wall stop at 0.19 and 0.23 s, each
  // compressed past the monitor's 0.3 (the plain gradient inside the left wall
  // as the column slides down it, the other inside the far wall where the
  // front strikes it). Each goes beyond the default in one of the two measures
  // the monitor stops on. With the wall stop those two reach 0.3 s: what
  // failed there was a particle driven into a wall (printed, not required; the
  // plain gradient's failure with it comes later, in the test below).
  for (const auto& [name, o] : {std::pair{"no stabiliser", none},
                                std::pair{"plain p_j - p_i, no wall stop", without["plain p_j - p_i"]},
                                std::pair{"no correction matrix, no wall stop", without["no correction matrix"]}}) {
    INFO(name << ": " << o.failure.value_or("survived"));
    CHECK(o.failure);
    CHECK(o.time < def.time);
    CHECK((o.max_compression > def.max_compression || o.min_pair_distance < 0.5 * def.min_pair_distance));
  }
}

TEST_CASE("a block with vertical edges at Fr = 0.7: stable, the flow separates behind it", "[stability]") {
  // A block 0.04 m long and 0.012 m (6 l0) tall slides at Fr = 0.7 in
  // water 0.04 m deep. In the block's frame the water streams over it in -x;
  // behind it (x < the block) the stream leaves the block's top edge as a
  // shear layer over slower water: vorticity dv/dx - du/dy > 0, a
  // counter-clockwise recirculation. Measured from the particle velocities
  // (the corrected gradient over fluid neighbours, operators.hpp).
  omp_set_num_threads(1);
  Case c;
  c.depth = 0.04;
  c.l0 = 0.002;
  c.settle_time = 0;
  c.add_tank(0.0, 0.5, 0.08);
  const double U = 0.7 * std::sqrt(c.g * c.depth), L = 0.04, H = 0.012, x0 = 0.1;
  BodySpec b;
  b.x_center = x0;
  b.shape = {"block", Params("body.0.shape").set("length", L).set("height", H)};
  b.motion = {"instantaneous", Params("body.0.motion").set("speed", U)};
  c.bodies.push_back(b);
  c.t_end = 0.25;
  Solver s(c);
  Monitor m(s, c.monitor);
  double worst_compression = 0, closest = 1;
  while (s.time() < c.t_end) {
    s.step();
    const Health& h = m.check(s);
    INFO("t = " << s.time() << ": " << m.failure(s).value_or(""));
    REQUIRE_FALSE(m.failure(s));
    worst_compression = std::max(worst_compression, h.max_compression);
    closest = std::min(closest, h.min_pair_distance);
  }
  const Particles& p = s.particles();
  const Configuration conf{p.position, p.kind, p.number_density, s.neighbours(), s.kernel(), s.lattice()};
  const double xb = x0 + U * s.time();  // the block's centre now
  // Mean vorticity in boxes H high over the bed: behind the block (its wake,
  // 2 H long), and far ahead of it (undisturbed water, for scale).
  auto mean_vorticity = [&](double xa, double xc) {
    double sum = 0;
    int count = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Vec2& r = p.position[i];
      if (p.kind[i] != Kind::fluid || r.x() < xa || r.x() > xc || r.y() > 1.5 * H) continue;
      const Mat2 G = velocity_gradient(conf, p.velocity, i, true);
      sum += G(1, 0) - G(0, 1);
      ++count;
    }
    return count ? sum / count : 0.0;
  };
  const double wake = mean_vorticity(xb - L / 2 - 2 * H, xb - L / 2), ahead = mean_vorticity(0.4, 0.45);
  std::printf("block at Fr 0.7: wake vorticity %.2f U/H, far ahead %.3f U/H; worst n/n0 - 1 %.3f, closest pair %.3f l0\n",
              wake * H / U, ahead * H / U, worst_compression, closest);
  CHECK(wake * H / U > 0.3);
  CHECK(std::abs(ahead) * H / U < 0.1 * wake * H / U);
}

TEST_CASE("a particle thrown alone at a wall: the dam break to its end with the default walls", "[stability]") {
  // With the library's stabilisers the impact throws one particle up the far
  // wall at 4.4 m/s, over the walls' 1 m tops (to 1.175 m), and it flies alone
  // across the tank. It carries no pressure, so the extrapolated wall it meets
  // carries none either: without the wall stop it passes through the left wall
  // at 0.90 s (measured; since the pair loops went four at a time it is
  // crushed into the wall's top at 0.89 s instead, compressed past the
  // monitor's 0.3, at x = -0.014 m: either way, inside the wall). With the
  // stop the run reaches 1 s, but only because the particle comes down on the
  // left wall's top, inside the monitor's box (printed, not asserted); the
  // plain gradient, which held to 0.3 s with the wall stop (above), flings a
  // particle out at 0.62 s.
  // The case's shifting takes out the energy the corrected gradient makes
  // (the next test): the jet's tip stays below the walls' tops (0.97 m), and
  // the run holds to 1 s (measured without the wall stop too, its closest
  // pair 0.026 l0: not asserted, that near the monitor's 0.02).
  omp_set_num_threads(1);
  Case c = dam_break();
  c.t_end = 1.0;
  Case plain = c, shipped = load_case(MPE_SOURCE_DIR "/cases/dam_break.toml");
  plain.min_pressure_weight = 0;
  shipped.boundary = c.boundary;
  REQUIRE(shipped.t_end == 1.0);
  const Outcome def = run(c), bare = run(without_wall_stop(c)), plain_gradient = run(plain),
                with_shifting = run(shipped);
  for (const auto& [name, o] : {std::pair{"default", def}, std::pair{"without the wall stop", bare},
                                std::pair{"plain p_j - p_i", plain_gradient},
                                std::pair{"the case's stabilisers (shifting added)", with_shifting}})
    std::printf("dam break to 1 s, extrapolated walls, %s: to %.3f s, worst n/n0 - 1 %.3f, closest pair %.3f l0%s\n",
                name, o.time, o.max_compression, o.min_pair_distance, o.failure ? (", " + *o.failure).c_str() : "");
  INFO("with shifting: " << with_shifting.failure.value_or("survived"));
  CHECK_FALSE(with_shifting.failure);
  REQUIRE(bare.failure);
  CHECK_THAT(*bare.failure, Catch::Contains("left the domain") || Catch::Contains("at (-0.0"));  // x < 0: the left wall
  CHECK(bare.time > 0.5);  // well after the impact: the lone particle's flight
  REQUIRE(plain_gradient.failure);
  CHECK(plain_gradient.time > 0.3);
}

TEST_CASE("the dam break's energy can only fall before the impact: with the case's shifting it does",
          "[stability]") {
  // Released at rest, the column's kinetic + potential + elastic energy
  // can only fall (viscosity) until the front strikes the far wall at about
  // 0.2 s. With the library's stabilisers it rises, 8.9 % by 0.2 s with the
  // case's walls (measured; 11.2 % with the extrapolated ones): the
  // corrected gradient on the arrangement the spreading stretches, as mean
  // flow, whatever the spacing or the step (docs/validation_findings.md).
  // With the case's shifting: at most 0.08 % above the start, 0.955 of it at
  // 0.2 s. The bounds: the case at most 1 % above its start, the default
  // at least 5 %.
  omp_set_num_threads(1);
  const Case shipped = load_case(MPE_SOURCE_DIR "/cases/dam_break.toml");
  Case library = shipped;
  library.stabilisers = Case{}.stabilisers;
  auto highest = [](Case c) {
    c.t_end = 0.2;
    Solver s(c);
    Monitor m(s, c.monitor);
    auto energy = [&] {
      const Health& h = m.check(s, true);
      return h.kinetic_energy + h.potential_energy + h.internal_energy;
    };
    const double e0 = energy();
    double top = e0;
    run_watched(s, m, c, 20, [&] { top = std::max(top, energy()); });
    return std::pair{top / e0, energy() / e0};
  };
  const auto [case_top, case_end] = highest(shipped);
  const auto [default_top, default_end] = highest(library);
  std::printf("dam break to 0.2 s: energy at most %.4f, at the end %.4f of its start with the case's stabilisers; "
              "%.4f, %.4f with the library's\n", case_top, case_end, default_top, default_end);
  CHECK(case_top < 1.01);
  CHECK(case_end < 1.0);
  CHECK(default_end > 1.05);
}

TEST_CASE("the dam break of cases/dam_break.toml runs to its end, its volume kept within 0.5 %", "[stability]") {
  // Impact, a jet up the far wall, overturning and reconnection, 1 s, with
  // its walls' own EOS pressure (boundary "wall_particles").
  omp_set_num_threads(1);
  const Case c = load_case(MPE_SOURCE_DIR "/cases/dam_break.toml");
  REQUIRE(c.t_end == 1.0);
  Solver s(c);
  Monitor m(s, c.monitor);
  const double volume0 = m.check(s, true).volume;
  double worst_change = 0;
  run_watched(s, m, c, 200,
              [&] { worst_change = std::max(worst_change, std::abs(m.check(s, true).volume / volume0 - 1)); });
  worst_change = std::max(worst_change, std::abs(m.check(s, true).volume / volume0 - 1));
  std::printf("dam break to 1 s: volume within %.3f %% (sampled every 200 steps)\n", 100 * worst_change);
  CHECK(worst_change < 0.005);  // 0.380 % measured (0.385 % before the case took shifting)
}

TEST_CASE("a large-amplitude oscillating MSD runs two periods, its volume kept within 0.5 %", "[stability]") {
  // cases/oscillating_large.toml: a bump 0.3 h tall swept over its own
  // length at Fr 0.63; its water rises 0.70 h above the still level.
  omp_set_num_threads(1);
  const Case c = load_case(MPE_SOURCE_DIR "/cases/oscillating_large.toml");
  REQUIRE(c.t_end == 2.0);
  Solver s(c);
  Monitor m(s, c.monitor);
  const double volume0 = m.check(s, true).volume;
  double worst_change = 0, crest = 0;
  run_watched(s, m, c, 100, [&] {
    worst_change = std::max(worst_change, std::abs(m.check(s, true).volume / volume0 - 1));
    const Particles& p = s.particles();
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.kind[i] == Kind::fluid) crest = std::max(crest, p.position[i].y() - c.depth);
  });
  worst_change = std::max(worst_change, std::abs(m.check(s, true).volume / volume0 - 1));
  std::printf("oscillating MSD, stroke 0.2 m at Fr 0.63, 2 s: volume within %.3f %%, highest particle %.2f h above h\n",
              100 * worst_change, crest / c.depth);
  CHECK(crest > 0.15 * c.depth);  // large amplitude: the waves are not small
  CHECK(worst_change < 0.005);
}

namespace {

// Lee's semi-ellipse (4.9 cm long) three times as tall, h/2, impulsively
// started at a supercritical Froude number in water 0.04 m deep, l0 = h/10.
// (Lee's own bump, 0.16 h tall, makes at Fr 1.2 and 1.5 a hump over the
// body that neither runs ahead nor breaks within 1.5 s.) The precursor
// wave ahead of the body steepens as the body feeds it and overturns; the
// run goes on through the breaking. Returns the first time the free
// surface overturns more than 2 l0 ahead of the body's front.
std::optional<double> supercritical_run(double froude, double length, double t_end) {
  omp_set_num_threads(1);
  char speed[64];
  std::snprintf(speed, sizeof speed, "body.0.motion.speed=%.17g", froude * std::sqrt(9.81 * 0.04));
  const Case c = load_case(MPE_SOURCE_DIR "/cases/lee_fr101_coarse.toml",
                           {"scene.tank.length=" + std::to_string(length), "body.0.x_center=0.3", "gauge=[]",
                            "body.0.shape.height=0.02", speed, "time.end=" + std::to_string(t_end)});
  const double x_wall = length;
  Solver s(c);
  Monitor m(s, c.monitor);
  REQUIRE(overturned_columns(s.particles(), c.l0).empty());  // water at rest is single-valued
  std::optional<double> broke;
  double crest = 0;  // highest water ahead of the body (m above h)
  INFO("Fr " << froude);
  run_watched(s, m, c, 20, [&] {
    const Particles& p = s.particles();
    double front = -1e9;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.body[i] == 0) front = std::max(front, p.position[i].x());
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.kind[i] == Kind::fluid && p.position[i].x() > front) crest = std::max(crest, p.position[i].y() - c.depth);
    if (!broke)
      for (double x : overturned_columns(p, c.l0))
        if (x > front + 2 * c.l0 && x < x_wall - 3 * c.l0) broke = s.time();
  });
  std::printf("supercritical Fr %.1f, bump h/2: ran to %.2f s; crest ahead of the body %.2f h; ", froude, s.time(),
              crest / c.depth);
  if (broke)
    std::printf("the precursor overturns at %.3f s\n", *broke);
  else
    std::printf("no overturning ahead of the body\n");
  CHECK(crest > 0.5 * c.depth);
  return broke;
}

}  // namespace

TEST_CASE("supercritical Fr 1.2 over a tall semi-ellipse: the precursor steepens and breaks, the run goes on",
          "[stability]") {
  const auto broke = supercritical_run(1.2, 2.0, 1.0);
  REQUIRE(broke);
  CHECK(*broke > 0.3);  // 0.82 s measured: the wave first grows, then breaks
}

TEST_CASE("supercritical Fr 1.5 over a tall semi-ellipse: the precursor steepens and breaks, the run goes on",
          "[stability]") {
  const auto broke = supercritical_run(1.5, 2.5, 2.0);
  REQUIRE(broke);
  CHECK(*broke > 0.3);  // 1.36 s measured
}
