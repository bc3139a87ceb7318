#pragma once
// Files a run writes. Kept apart from the physics: these only read state.
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mpe/particles.hpp"

namespace mpe {

// Writes `text` (any bytes) to `file` through a temporary file and a rename:
// a reader, or a killed run, sees the old file or the whole new one.
// Throws RunError if it cannot.
void write_atomically(const std::filesystem::path& file, const std::string& text);

// particles_NNNNNN.vtp frames (XML PolyData, appended binary, zlib) and the
// particles.pvd collection, rewritten after every frame so that an
// interrupted run leaves a valid series.
class VtkSeries {
 public:
  // fields: any of velocity, pressure, number_density, kind, free_surface.
  // resume_at: continue the series in dir, keeping the frames its
  // particles.pvd lists up to that time (s) and dropping the later ones.
  VtkSeries(std::filesystem::path dir, std::vector<std::string> fields,
            std::optional<double> resume_at = std::nullopt);
  // Time of the last frame (s), if any.
  std::optional<double> last_time() const {
    return times_.empty() ? std::nullopt : std::optional<double>(times_.back());
  }
  // frozen (Solver::frozen(), or empty): water the scene economy froze is
  // written with kind code 4, "frozen", not as the wall or dummy it acts as.
  void write(const Particles& p, double time, std::span<const std::uint8_t> frozen = {});
  int frames() const { return static_cast<int>(times_.size()); }

 private:
  void write_collection() const;
  std::filesystem::path dir_;
  std::vector<std::string> fields_;
  std::vector<double> times_;
  std::vector<std::string> files_;
};

// A table against time, gauges.csv or diagnostics.csv: column t, then one
// per name; an empty cell where there is no valid reading. Flushed on
// every row.
class GaugeTable {
 public:
  // resume_at: continue the table in file, keeping its rows up to that
  // time (s); throws CaseError if its gauges are not `names`.
  GaugeTable(const std::filesystem::path& file, const std::vector<std::string>& names,
             std::optional<double> resume_at = std::nullopt);
  ~GaugeTable();
  GaugeTable(const GaugeTable&) = delete;  // owns an open file
  GaugeTable& operator=(const GaugeTable&) = delete;
  void add(double t, const std::vector<std::optional<double>>& values);

 private:
  struct Impl;
  Impl* impl_;
};

// Known output fields, for validating a case.
const std::vector<std::string>& output_fields();

}  // namespace mpe
