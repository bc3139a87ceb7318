#include "mpe/bench.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <unistd.h>

#include "mpe/error.hpp"
#include "mpe/output.hpp"

namespace mpe {

namespace {
using clock = std::chrono::steady_clock;
double since(clock::time_point t0) { return std::chrono::duration<double>(clock::now() - t0).count(); }
}  // namespace

BenchResult bench_case(const Case& c, const BenchOptions& o) {
  if (o.steps < 1 || o.steps > 1'000'000)
    throw CaseError("bench steps = " + std::to_string(o.steps) + " is out of range [1, 1000000]");
  if (o.blocks < 1 || o.blocks > 100)
    throw CaseError("bench blocks = " + std::to_string(o.blocks) + " is out of range [1, 100]");
  if (o.threads.empty()) throw CaseError("bench needs at least one thread count");
  for (int t : o.threads)
    if (t < 1 || t > 4096) throw CaseError("bench thread count " + std::to_string(t) + " is out of range [1, 4096]");

  BenchResult r;
  omp_set_num_threads(o.threads.front());
  const auto t0 = clock::now();
  Solver solver(c);
  r.setup_seconds = since(t0);
  r.particles = solver.counts();
  r.dt = solver.dt();
  const double total = static_cast<double>(r.particles.total);
  for (int i = 0; i < 10; ++i) solver.step();  // warm caches and lists

  for (int threads : o.threads) {
    omp_set_num_threads(threads);
    solver.step();
    struct Block {
      double seconds;
      long builds, refreshes;
      PhaseSeconds phases;
    };
    std::vector<Block> blocks;
    for (int b = 0; b < o.blocks; ++b) {
      solver.reset_phase_seconds();
      const long builds0 = solver.neighbour_builds(), refreshes0 = solver.list_refreshes();
      const auto start = clock::now();
      for (int s = 0; s < o.steps; ++s) solver.step();
      blocks.push_back({since(start), solver.neighbour_builds() - builds0, solver.list_refreshes() - refreshes0,
                        solver.phase_seconds()});
    }
    std::sort(blocks.begin(), blocks.end(), [](const Block& a, const Block& b) { return a.seconds < b.seconds; });
    const Block& m = blocks[blocks.size() / 2];
    BenchTiming t;
    t.threads = threads;
    t.seconds_per_step = m.seconds / o.steps;
    t.us_core_per_particle_step = t.seconds_per_step * threads * 1e6 / total;
    t.builds_per_step = static_cast<double>(m.builds) / o.steps;
    t.refreshes_per_step = static_cast<double>(m.refreshes) / o.steps;
    t.phases = m.phases;
    std::vector<double> rebuilds;
    for (int k = 0; k < 5; ++k) {
      const auto start = clock::now();
      solver.rebuild_neighbours();
      rebuilds.push_back(since(start));
    }
    std::sort(rebuilds.begin(), rebuilds.end());
    t.rebuild_seconds = rebuilds[2];
    r.timings.push_back(t);
  }

  // Output: one frame of every field, written as a run writes it, into a
  // scratch directory that is removed afterwards.
  const auto dir = std::filesystem::temp_directory_path() /
                   ("mpe_bench_" + std::to_string(static_cast<long>(getpid())));
  std::vector<double> frame;
  {
    VtkSeries series(dir, output_fields());
    for (int k = 0; k < 3; ++k) {
      const auto start = clock::now();
      series.write(solver.particles(), solver.time() + k, solver.frozen());
      frame.push_back(since(start));
    }
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  std::sort(frame.begin(), frame.end());
  r.seconds_per_frame = frame[1];
  const double steps_per_frame = c.output_interval > 0 ? c.output_interval / r.dt : 1.0;
  const double run = r.timings.back().seconds_per_step * steps_per_frame;
  r.output_share = r.seconds_per_frame / (r.seconds_per_frame + run);
  return r;
}

std::string format_bench(const std::string& name, const BenchResult& r) {
  std::string s;
  char buf[256];
  auto line = [&](const char* fmt, auto... args) {
    std::snprintf(buf, sizeof buf, fmt, args...);
    s += buf;
  };
  const auto& p = r.particles;
  line("case %s: %zu particles (%zu fluid, %zu wall, %zu dummy, %zu msd), dt = %.3g s\n", name.c_str(), p.total,
       p.fluid, p.wall, p.dummy, p.msd, r.dt);
  line("scene build and settling: %.1f s\n\n", r.setup_seconds);
  line("| threads | s/step | us·core/particle-step | rebuilds/step | list refreshes/step | full rebuild (s) | neighbours | bodies "
       "| viscosity+stabiliser | density+surface | pressure gradient |\n");
  line("|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& t : r.timings) {
    const auto& f = t.phases;
    const double sum = f.total() > 0 ? f.total() : 1.0;
    line("| %d | %.4f | %.3f | %.2f | %.2f | %.4f | %.0f %% | %.0f %% | %.0f %% | %.0f %% | %.0f %% |\n", t.threads,
         t.seconds_per_step, t.us_core_per_particle_step, t.builds_per_step, t.refreshes_per_step, t.rebuild_seconds,
         100 * f.neighbours / sum, 100 * f.bodies / sum,
         100 * f.viscosity / sum, 100 * f.density_surface / sum, 100 * f.pressure_gradient / sum);
  }
  if (r.timings.size() > 1) {
    const auto& a = r.timings.front();
    const auto& b = r.timings.back();
    line("\nspeed-up %d -> %d threads: %.2fx\n", a.threads, b.threads, a.seconds_per_step / b.seconds_per_step);
  }
  line("output: %.3f s per frame, %.1f %% of run time at the case's output interval\n", r.seconds_per_frame,
       100 * r.output_share);
  return s;
}

}  // namespace mpe
