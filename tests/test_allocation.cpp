// The time loop allocates nothing: Solver::step() on a scene whose moving
// bed forces list refreshes, body-pair listings and full rebuilds, counted
// by replacing the global operator new for this test program (counting only
// while a test asks). What this cannot see: nanoflann 1.4's kd-tree takes its
// node pool from malloc in every buildIndex() (the cell list has no pool).
#include <catch2/catch.hpp>
#include <omp.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "mpe/case.hpp"
#include "mpe/solver.hpp"
#include "scenes.hpp"

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};

void* allocate(std::size_t n) {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
}  // namespace

// Every form of new and delete, so that all of them meet in malloc and free
// (a nothrow new left to the runtime, freed by the delete here, is what
// AddressSanitizer reports as an alloc-dealloc mismatch).
void* operator new(std::size_t n) { return allocate(n); }
void* operator new[](std::size_t n) { return allocate(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return allocate(n);
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

using namespace mpe;

TEST_CASE("the time step allocates nothing, through refreshes and rebuilds", "[alloc][neighbours]") {
  for (const char* search : {"kdtree", "cell_list"})
    for (int threads : {1, 2}) {
      INFO("neighbour search " << search << ", " << threads << " threads");
      omp_set_num_threads(threads);
      // Lee's bump started at once at 0.6 m/s in a short tank: the water it
      // pushes uses up its skin every few steps.
      Case c = test::tank(3.1, "staggered", 0.2);
      c.neighbours.type = search;
      test::add_bump(c, 0.06, 0.6);
      c.t_end = 0.03;  // 100 steps, the bump in the tank
      Solver s(c);
      for (int k = 0; k < 20; ++k) s.step();  // lists grown to their size, threads started
      const long builds = s.neighbour_builds(), refreshes = s.list_refreshes(), listings = s.body_pair_listings();
      allocations = 0;
      counting = true;
      for (int k = 0; k < 80; ++k) s.step();
      counting = false;
      CHECK(s.list_refreshes() > refreshes);  // the paths that could allocate were taken
      CHECK(s.body_pair_listings() > listings);
      CHECK(s.neighbour_builds() > builds);
      CHECK(allocations == 0);
    }
}
