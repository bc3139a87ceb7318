#pragma once
// The speed benchmark (mpe bench): a fixed number of steps of a case on 1
// and on N threads, timed phase by phase. Figures, not a test: the machine
// is shared and noisy, so each figure is the median of several blocks.
#include <string>
#include <vector>

#include "mpe/case.hpp"
#include "mpe/solver.hpp"

namespace mpe {

struct BenchOptions {
  int steps = 200;                 // steps per block (after the scene's settling and a warm-up)
  int blocks = 3;                  // blocks per thread count; the median block is reported
  std::vector<int> threads{1, 2};  // thread counts, in the order run
};

struct BenchTiming {
  int threads = 1;
  double seconds_per_step = 0;     // median block
  double us_core_per_particle_step = 0;
  double builds_per_step = 0;      // neighbour-list rebuilds
  double refreshes_per_step = 0;   // refreshes of the movers' lists alone
  double rebuild_seconds = 0;      // one full rebuild of the lists (median of 5)
  PhaseSeconds phases;             // of the median block
};

struct BenchResult {
  ParticleCounts particles;
  double dt = 0;
  double setup_seconds = 0;        // scene build and settling, on the first thread count
  double seconds_per_frame = 0;    // one VTK frame of every output field (median of 3)
  double output_share = 0;         // of run time at the case's output interval, on the last thread count
  std::vector<BenchTiming> timings;
};

BenchResult bench_case(const Case& c, const BenchOptions& options);

// The benchmark as the table mpe bench prints.
std::string format_bench(const std::string& name, const BenchResult& r);

}  // namespace mpe
