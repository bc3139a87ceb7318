#pragma once
// Runs a case to its end time, writing the VTK series, gauges.csv and run.json.
#include <atomic>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "mpe/case.hpp"
#include "mpe/economy.hpp"

namespace mpe {

struct Progress {
  // relaxing: the relaxation before t = 0 (time and t_end are its seconds
  // relaxed and its length); otherwise the run.
  bool relaxing = false;
  double time = 0, t_end = 0;
  long step = 0;
  double particle_steps_per_second = 0;
  double eta_seconds = 0;  // estimated wall time left
  // The run's scene economy (what was left out of the scene), in the run's reports.
  const Economy* economy = nullptr;
};

struct RunOptions {
  std::filesystem::path out_dir = "out";
  int threads = 0;  // 0: OpenMP default
  std::function<void(const Progress&)> progress;  // called about once a second
  // Set to stop cleanly after a step. During the relaxation before t = 0,
  // run_case throws Stopped instead: nothing has been written yet.
  const std::atomic<bool>* stop = nullptr;
  // Continue the run whose checkpoint is out_dir/checkpoint.bin (see
  // checkpoint.hpp): its frames and gauge rows up to the checkpoint are kept,
  // the later ones written again. The case must be the one it ran (its end
  // time, output interval and checkpoint intervals may change).
  bool resume = false;
  // Recorded in the checkpoints, for `mpe run --resume DIR` (optional).
  std::string case_file;
  std::vector<std::string> overrides;
};

struct RunSummary {
  long steps = 0;
  double dt = 0, t_end = 0, wall_seconds = 0, us_per_particle_step = 0;
  std::size_t particles = 0;
  std::size_t full_particles = 0;  // of the whole scene (scene.trim): particles when nothing was cut
  int threads = 1;
  bool stopped = false;  // stopped early through RunOptions::stop
  double resumed_from = -1;  // s: the checkpoint's time, when resumed; else -1
  int checkpoints = 0;       // written by this run
};

RunSummary run_case(const Case& c, const RunOptions& options);

}  // namespace mpe
