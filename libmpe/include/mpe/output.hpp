#pragma once
// Files a run writes. Kept apart from the physics: these only read state.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "mpe/particles.hpp"

namespace mpe {

// particles_NNNNNN.vtp frames (XML PolyData, appended binary, zlib) and the
// particles.pvd collection, rewritten after every frame so that an
// interrupted run leaves a valid series.
class VtkSeries {
 public:
  // fields: any of velocity, pressure, number_density, kind, free_surface.
  VtkSeries(std::filesystem::path dir, std::vector<std::string> fields);
  void write(const Particles& p, double time);
  int frames() const { return static_cast<int>(times_.size()); }

 private:
  void write_collection() const;
  std::filesystem::path dir_;
  std::vector<std::string> fields_;
  std::vector<double> times_;
  std::vector<std::string> files_;
};

// gauges.csv: column t, then one per gauge; an empty cell where a gauge has
// no valid reading. Flushed on every row.
class GaugeTable {
 public:
  GaugeTable(const std::filesystem::path& file, const std::vector<std::string>& names);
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
