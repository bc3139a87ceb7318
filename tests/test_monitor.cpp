// The stability monitor: every step's checks, the message a failure stops
// with, the series it leaves, and diagnostics.csv.
#include <catch2/catch.hpp>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "mpe/error.hpp"
#include "mpe/monitor.hpp"
#include "mpe/runner.hpp"
#include "mpe/solver.hpp"
#include "scenes.hpp"

namespace fs = std::filesystem;
using namespace mpe;

namespace {

std::string read(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::vector<double>> csv_rows(const fs::path& f) {
  std::ifstream in(f);
  std::string line;
  std::getline(in, line);  // header
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

TEST_CASE("diagnostics.csv follows a quiet tank: energies, volume and the monitor's worst figures", "[monitor]") {
  omp_set_num_threads(1);
  const fs::path out = fs::temp_directory_path() / "mpe_test_diagnostics";
  fs::remove_all(out);
  Case c = test::tank();
  c.t_end = 0.02;
  c.output_interval = 0.005;
  RunOptions o;
  o.out_dir = out;
  run_case(c, o);
  CHECK(read(out / "diagnostics.csv").rfind("t,kinetic_energy,potential_energy,internal_energy,volume,"
                                            "max_compression,min_pair_distance,max_speed,outside,free_surface\n",
                                            0) == 0);
  const auto rows = csv_rows(out / "diagnostics.csv");
  REQUIRE(rows.size() == 5);  // t = 0 and each frame
  // The tank holds 0.1 m x 0.04 m of water. Started from the uncompressed
  // lattice, it falls under its weight and rings (the column's acoustic
  // mode): its volume within the EOS's compression (4 % at the bed at
  // k_c = 5, twice that at the overshoot), its centroid near h/2, the
  // closest pairs a third closer than l0.
  const double volume = 0.1 * 0.04;
  for (const auto& r : rows) {
    REQUIRE(r.size() == 10);
    CHECK(r[4] == Approx(volume).epsilon(0.05));
    CHECK(r[2] / (1000 * 9.81 * r[4]) == Approx(0.02).epsilon(0.05));  // PE / (rho g V) = centroid height
    CHECK(r[3] >= 0.0);         // the EOS's elastic energy
    CHECK(r[5] > 0.0);          // the bed's compression
    CHECK(r[5] < 0.1);
    CHECK(r[6] > 0.5);          // the closest pair
    CHECK(r[6] < 1.01);
    CHECK(r[8] == 0);           // nothing outside
    CHECK(r[9] >= 50);          // the surface row (0.1 m / l0 = 50 particles)
  }
  CHECK(rows.front()[1] == 0.0);  // at rest at t = 0
}

TEST_CASE("the energies close: a column dropped from the uncompressed lattice stores its fall as elastic energy",
          "[monitor]") {
  // Released from the lattice, the column falls under its weight onto its
  // own stiffness and rings: the potential energy it loses is the kinetic
  // energy plus the elastic energy the EOS stores, all of it elastic at the
  // deepest compression (0.03 J/m at k_c = 5). Measured: within 5 % of that
  // over the first swing (the stabilisers take some); a missing or halved
  // internal energy misses by 50 % at the turn.
  omp_set_num_threads(1);
  Case c = test::tank();
  Solver s(c);
  Monitor m(s, c.monitor);
  const double pe0 = m.check(s, true).potential_energy;
  double peak = 0, worst = 0, internal_at_peak = 0;
  while (s.time() < 0.025) {
    s.step();
    const Health& h = m.check(s, true);
    const double fall = pe0 - h.potential_energy;
    worst = std::max(worst, std::abs(h.kinetic_energy + h.internal_energy - fall));
    if (fall > peak) peak = fall, internal_at_peak = h.internal_energy;
  }
  INFO("peak fall " << peak << " J/m, worst imbalance " << worst << ", elastic at the turn " << internal_at_peak);
  CHECK(peak > 0.02);  // 0.03 J/m: it did fall
  CHECK(worst < 0.1 * peak);
  CHECK(internal_at_peak > 0.9 * peak);
}

TEST_CASE("a run that passes a monitor limit stops naming it, and its series ends at the last good step",
          "[monitor]") {
  omp_set_num_threads(1);
  const fs::path out = fs::temp_directory_path() / "mpe_test_monitor_fail";
  for (const auto& [key, message] : {std::pair{"min_pair_distance", "closer than monitor.min_pair_distance"},
                                     std::pair{"max_compression", "above monitor.max_compression"}}) {
    INFO(key);
    fs::remove_all(out);
    Case c = test::tank();
    c.t_end = 0.02;
    // Limits the quiet tank passes within its first steps: the lattice's pairs
    // are l0 apart and close as it compresses under its weight.
    if (std::string(key) == "min_pair_distance") c.monitor.min_pair_distance = 0.999;
    else c.monitor.max_compression = 0.001;
    RunOptions o;
    o.out_dir = out;
    CHECK_THROWS_WITH(run_case(c, o), Catch::Contains(message) && Catch::Contains("fluid particle") &&
                                          Catch::Contains("(step ") && Catch::Contains(") m "));
    const std::string pvd = read(out / "particles.pvd");
    CHECK(pvd.find("timestep=\"0\"") != std::string::npos);
    CHECK(fs::exists(out / "particles_000000.vtp"));
    CHECK(read(out / "run.json").find("\"failed\": true") != std::string::npos);
    CHECK(csv_rows(out / "diagnostics.csv").size() == 2);  // t = 0, and the failing step's figures
  }
}

TEST_CASE("the monitor finds fluid outside the domain and names the particle", "[monitor]") {
  omp_set_num_threads(1);
  Case c = test::tank();
  Solver s(c);
  Monitor m(s, c.monitor);
  m.check(s);
  CHECK_FALSE(m.failure(s));
  std::vector<Vec2> r, v;
  for (std::size_t i = 0; i < s.particles().size(); ++i)
    if (s.particles().kind[i] == Kind::fluid) r.push_back(s.particles().position[i]), v.emplace_back(0.0, 0.0);
  r[8] = Vec2(0.05, 10.0);  // spray far above the walls: it falls back, not outside
  s.place_fluid(r, v);
  CHECK(m.check(s).outside == 0);
  r[7] = Vec2(-0.5, 0.02);  // through the left wall
  s.place_fluid(r, v);
  const Health& h = m.check(s, true);
  CHECK(h.outside == 1);
  CHECK(h.surface > 0);
  const auto why = m.failure(s);
  REQUIRE(why);
  CHECK_THAT(*why, Catch::Contains("left the domain") && Catch::Contains("(-0.5, 0.02) m"));
}

TEST_CASE("a diagnostics row holds the worst of every check since the row before", "[monitor]") {
  omp_set_num_threads(1);
  Case c = test::tank();
  Solver s(c);
  Monitor m(s, c.monitor);
  m.check(s, true);
  const double calm = *m.row()[5];  // min_pair_distance, l0
  std::vector<Vec2> r, v;
  for (std::size_t i = 0; i < s.particles().size(); ++i)
    if (s.particles().kind[i] == Kind::fluid) r.push_back(s.particles().position[i]), v.emplace_back(0.0, 0.0);
  const std::vector<Vec2> rest = r;
  r[8] = r[9] + Vec2(0.3 * c.l0, 0.0);  // a pair closing, between two rows
  s.place_fluid(r, v);
  s.step();  // the closest pair is measured at r*, in the step
  m.check(s);
  s.place_fluid(rest, v);
  s.step();
  m.check(s, true);
  CHECK(m.check(s, true).min_pair_distance > 0.9);
  const auto spike = m.row();
  CHECK(*spike[5] < 0.35);
  CHECK(*spike[5] < calm);
  m.check(s, true);
  CHECK(*m.row()[5] > 0.9);  // the next row starts afresh
}

TEST_CASE("monitor limits out of range are refused before anything runs", "[monitor]") {
  Case c = test::tank();
  c.monitor.max_compression = 0;
  RunOptions o;
  o.out_dir = fs::temp_directory_path() / "mpe_test_monitor_bad";
  fs::remove_all(o.out_dir);
  CHECK_THROWS_WITH(run_case(c, o), Catch::Contains("monitor.max_compression") && Catch::Contains("(0, 10]"));
  c.monitor.max_compression = 0.3;
  c.monitor.min_pair_distance = 1.5;
  CHECK_THROWS_WITH(run_case(c, o), Catch::Contains("monitor.min_pair_distance"));
  CHECK_FALSE(fs::exists(o.out_dir));
}
