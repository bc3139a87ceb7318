// The relaxed state cached on disk (scene.settle_cache): read back, a run
// gives the numbers it gives relaxed afresh, bit for bit; the key tells
// apart what changes the relaxation and ignores what does not; a damaged
// or unwritable cache is relaxed around, never an error.
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "mpe/case.hpp"
#include "mpe/solver.hpp"

using namespace mpe;
namespace fs = std::filesystem;

namespace {

// MPE_CACHE_DIR set to a fresh directory for the test's lifetime.
struct CacheDir {
  fs::path dir;
  explicit CacheDir(const std::string& name) : dir(fs::temp_directory_path() / name) {
    fs::remove_all(dir);
    setenv("MPE_CACHE_DIR", dir.c_str(), 1);
  }
  ~CacheDir() {
    unsetenv("MPE_CACHE_DIR");
    fs::remove_all(dir);
  }
  std::vector<fs::path> files() const {
    std::vector<fs::path> f;
    if (fs::exists(dir / "relaxed"))
      for (const auto& e : fs::directory_iterator(dir / "relaxed")) f.push_back(e.path());
    return f;
  }
};

// A small tank with Lee's bump (rigid), its relaxation shortened.
Case scene(double speed = 0.3) {
  Case c;
  c.depth = 0.03;
  c.l0 = 0.003;
  c.add_tank(0.0, 0.2, 0.06);
  BodySpec b;
  b.x_center = 0.1;
  b.shape = {"semi_ellipse", Params("body.0.shape").set("length", 0.049).set("height", 0.0065)};
  b.motion = {"instantaneous", Params("body.0.motion").set("speed", speed)};
  c.bodies.push_back(b);
  c.settle_time = 0.05;
  c.t_end = 0.1;  // within the tank
  return c;
}

bool same_state(const Solver& a, const Solver& b) {
  const Particles &p = a.particles(), &q = b.particles();
  return p.position == q.position && p.velocity == q.velocity && p.pressure == q.pressure &&
         p.number_density == q.number_density;
}

}  // namespace

TEST_CASE("a cached relaxation gives the run's numbers bit for bit", "[scene][cache]") {
  CacheDir cache("mpe_test_cache_same");
  const Case c = scene();
  Solver fresh(c);
  CHECK_FALSE(fresh.relaxed_from_cache());
  REQUIRE(cache.files().size() == 1);
  Solver cached(c);
  CHECK(cached.relaxed_from_cache());
  Case off = c;
  off.settle_cache = false;
  Solver uncached(off);
  CHECK_FALSE(uncached.relaxed_from_cache());
  CHECK(same_state(fresh, cached));
  CHECK(same_state(fresh, uncached));
  // A relaxation moved the water: what was read back is not the fill.
  Case none = c;
  none.settle_time = 0;
  CHECK_FALSE(same_state(fresh, Solver(none)));
  for (int k = 0; k < 30; ++k) fresh.step(), cached.step(), uncached.step();
  CHECK(same_state(fresh, cached));
  CHECK(same_state(fresh, uncached));
  CHECK(cached.neighbour_builds() == fresh.neighbour_builds());
}

TEST_CASE("the relaxation cache's key: the scene and numerics count, the motion does not", "[scene][cache]") {
  CacheDir cache("mpe_test_cache_key");
  Solver first(scene(0.3));
  // Another bed speed below sqrt(g h) (a sweep over Fr < 1): the same
  // relaxation, read back. Above it the speed sets c, and the relaxation's
  // step with it.
  CHECK(Solver(scene(0.4)).relaxed_from_cache());
  CHECK_FALSE(Solver(scene(0.6)).relaxed_from_cache());
  Case t_end = scene();
  t_end.t_end = 0.2;  // another end, the bump still in the tank
  CHECK(Solver(t_end).relaxed_from_cache());
  CHECK(cache.files().size() == 2);
  // What the relaxation reads: each relaxes afresh and is kept beside.
  Case deeper = scene(), longer = scene(), viscous = scene(), moved = scene(), weighted = scene();
  deeper.depth = 0.032;
  longer.settle_time = 0.06;
  viscous.nu = 2e-6;
  moved.bodies[0].x_center = 0.11;
  weighted.min_pressure_weight = 0.6;
  for (const Case* c : {&deeper, &longer, &viscous, &moved, &weighted}) CHECK_FALSE(Solver(*c).relaxed_from_cache());
  CHECK(cache.files().size() == 7);
}

TEST_CASE("a damaged or unwritable relaxation cache is relaxed around", "[scene][cache]") {
  const Case c = scene();
  {
    CacheDir cache("mpe_test_cache_damaged");
    Solver fresh(c);
    const fs::path file = cache.files().at(0);
    const auto size = fs::file_size(file);
    for (auto cut : {size - 1, size / 2, std::uintmax_t{3}}) {
      fs::resize_file(file, cut);  // truncated: relaxed again, and the file written whole again
      Solver again(c);
      CHECK_FALSE(again.relaxed_from_cache());
      CHECK(same_state(fresh, again));
      CHECK(fs::file_size(file) == size);
    }
    {
      std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
      f.seekg(static_cast<std::streamoff>(size / 2));
      const char byte = static_cast<char>(f.get());
      f.seekp(static_cast<std::streamoff>(size / 2));
      f.put(static_cast<char>(~byte));  // one byte changed: the checksum tells
    }
    CHECK_FALSE(Solver(c).relaxed_from_cache());
    CHECK(Solver(c).relaxed_from_cache());
  }
  // A cache directory that cannot be made: the run relaxes, and says nothing.
  setenv("MPE_CACHE_DIR", "/proc/mpe_no_such_dir", 1);
  Solver s(c);
  CHECK_FALSE(s.relaxed_from_cache());
  unsetenv("MPE_CACHE_DIR");
}
