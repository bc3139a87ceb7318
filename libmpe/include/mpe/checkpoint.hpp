#pragma once
// A run's whole state at the end of a step, on disk: a run continued from
// it (Solver(Case, Checkpoint), `mpe run --resume DIR`) gives the numbers of
// the run that never stopped, bit for bit, at the same thread count and
// library build. It holds what the next step reads (the particle arrays,
// the time and step count) and what the scene was built with (the fill's
// surface offset, the gauges' datum), so a resume neither relaxes nor
// calibrates again; the neighbour lists are rebuilt (they are exact, and
// sorted, so the sums come out the same).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "mpe/particles.hpp"

namespace mpe {

struct Checkpoint {
  // How the run was started, for `mpe run --resume DIR`: the case file
  // (absolute path) and its --set overrides. Empty for a case built in C++
  // or Python, whose caller gives the case again.
  std::string case_file;
  std::vector<std::string> overrides;
  // The run's gauges (name, x, rule), which a resumed run must keep: it
  // continues their table. Set by run_case.
  std::string gauges;
  // Of the scene and its numerics (Solver::fingerprint()): a checkpoint is
  // only read back into the scene it was written from.
  std::uint64_t fingerprint = 0;
  double time = 0;  // s
  long steps = 0;
  double surface_offset = 0, gauge_offset = 0;  // m (Solver's accessors of the same names)
  // The water's x-range the scene was built with (scene.trim, economy.hpp):
  // a resumed run is built with it, whatever its new end time would trim.
  double modelled_x0 = 0, modelled_x1 = 0;  // m
  std::vector<Vec2> position, velocity;
  std::vector<double> pressure, number_density;
  std::vector<std::uint8_t> free_surface;
  // Freezing (economy.hpp): every particle's kind now (water frozen is a
  // wall or a dummy), the freezes made as (time, x0, x1) triples, and the
  // frozen water's volume, potential and internal energy.
  std::vector<Kind> kind;
  std::vector<double> freezes;
  std::vector<double> frozen_totals;
};

// Writes to a temporary file and renames it: the file is always either the
// previous checkpoint or the whole new one. Throws RunError if it cannot.
void write_checkpoint(const std::filesystem::path& file, const Checkpoint& c);

// Throws CaseError (bad input: nothing runs, exit status 2) naming the file
// and what is wrong with it (missing, not a checkpoint, truncated, corrupt).
Checkpoint read_checkpoint(const std::filesystem::path& file);

}  // namespace mpe
