// Runs that never lose work: a run continued from its checkpoint gives the
// numbers of the run that never stopped, bit for bit; a stopped or killed
// run leaves a directory that reads back and resumes.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <omp.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <vtkNew.h>
#include <vtkPolyData.h>
#include <vtkXMLPolyDataReader.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "mpe/case_file.hpp"
#include "mpe/checkpoint.hpp"
#include "mpe/error.hpp"
#include "mpe/runner.hpp"
#include "mpe/solver.hpp"
#include "scenes.hpp"

namespace fs = std::filesystem;
using namespace mpe;

namespace {

std::string read(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The tank with a bump sliding through it: the bodies move, lists are
// refreshed and the body's pairs relisted within the steps below.
Case sliding_bump(const char* search) {
  Case c = test::tank(3.1, "staggered", 0.2);
  test::add_bump(c, 0.06, 0.4);
  c.neighbours.type = search;
  c.t_end = 0.05;  // the bump stays in the tank
  return c;
}

void check_same_state(const Solver& a, const Solver& b) {
  REQUIRE(a.time() == b.time());
  REQUIRE(a.steps() == b.steps());
  const Particles &p = a.particles(), &q = b.particles();
  REQUIRE(p.size() == q.size());
  long differ = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    differ += p.position[i] != q.position[i] || p.velocity[i] != q.velocity[i] ||
              p.pressure[i] != q.pressure[i] || p.number_density[i] != q.number_density[i] ||
              p.free_surface[i] != q.free_surface[i];
  CHECK(differ == 0);
}

// The frames particles.pvd lists, each read back by VTK's own reader.
std::vector<std::string> listed_frames(const fs::path& dir) {
  const std::string xml = read(dir / "particles.pvd");
  static const std::regex file(R"re(file="([^"]*)")re");
  std::vector<std::string> out;
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), file); it != std::sregex_iterator(); ++it)
    out.push_back((*it)[1].str());
  return out;
}

bool frame_reads(const fs::path& f) {
  if (!fs::exists(f)) return false;
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName(f.c_str());
  reader->Update();
  return reader->GetErrorCode() == 0 && reader->GetOutput()->GetNumberOfPoints() > 0;
}

const std::string mpe_binary = MPE_BINARY_DIR "/bin/mpe";

pid_t spawn_mpe(const std::vector<std::string>& args) {
  std::vector<std::string> all{mpe_binary};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  pid_t pid = -1;
  const int err = posix_spawn(&pid, mpe_binary.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  REQUIRE(err == 0);
  return pid;
}

int wait_status(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

// Waits (up to two minutes, the scene's relaxation included) until `file` exists.
bool wait_for(const fs::path& file, pid_t pid) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::minutes(2);
  while (std::chrono::steady_clock::now() < until) {
    if (fs::exists(file)) return true;
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return fs::exists(file);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

// The small demo of test_cli.cpp, long enough to be stopped while it runs.
std::vector<std::string> demo_args(const fs::path& out, const std::string& end) {
  return {"run", MPE_SOURCE_DIR "/cases/demo.toml", "--out", out.string(), "--threads", "1",
          "--set", "time.end=" + end, "--set", "time.output_interval=0.002", "--set",
          "time.checkpoint_interval=0.004", "--set", "scene.tank.length=0.3", "--set",
          "body.0.x_center=0.05", "--set", "body.0.motion.speed=0.2", "--set",  // in the tank for 1 s
          "gauge.0.x=0.15", "--set", "gauge.1.x=0.2", "--set",
          "scene.settle_time=0.13"};
}

}  // namespace

TEST_CASE("a run continued from its checkpoint is the run that never stopped, bit for bit", "[checkpoint]") {
  const int n = 40;
  for (const auto& [search, threads] : {std::pair{"kdtree", 2}, std::pair{"cell_list", 1}}) {
    INFO(search << ", " << threads << " threads");
    omp_set_num_threads(threads);
    const Case c = sliding_bump(search);
    Solver whole(c);
    for (int k = 0; k < 2 * n; ++k) whole.step();

    Solver first(c);
    for (int k = 0; k < n; ++k) first.step();
    const fs::path file = fs::temp_directory_path() / "mpe_test_checkpoint.bin";
    write_checkpoint(file, first.checkpoint());
    Solver resumed(c, read_checkpoint(file));
    check_same_state(first, resumed);
    for (int k = 0; k < n; ++k) resumed.step();
    check_same_state(whole, resumed);
    CHECK(resumed.list_refreshes() + resumed.neighbour_builds() > 1);  // the lists changed under way
  }
  omp_set_num_threads(1);
}

TEST_CASE("a checkpoint is read back only into its own scene, and a damaged one is refused", "[checkpoint]") {
  const Case c = sliding_bump("kdtree");
  Solver s(c);
  for (int k = 0; k < 3; ++k) s.step();
  const fs::path file = fs::temp_directory_path() / "mpe_test_checkpoint_other.bin";
  write_checkpoint(file, s.checkpoint());
  Case other = c;
  other.bodies[0].motion.params.set("speed", 0.5);
  CHECK_THROWS_WITH(Solver(other, read_checkpoint(file)), Catch::Contains("another scene or numerics"));
  other = c;
  other.l0 = 0.0025;
  CHECK_THROWS_AS(Solver(other, read_checkpoint(file)), CaseError);
  other = c;
  other.t_end = 0.25;  // a longer run may continue it
  CHECK_NOTHROW(Solver(other, read_checkpoint(file)));

  const std::string bytes = read(file);
  std::ofstream(file, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
  CHECK_THROWS_WITH(read_checkpoint(file), Catch::Contains("cannot be read"));
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 1;
  std::ofstream(file, std::ios::binary).write(flipped.data(), static_cast<std::streamsize>(flipped.size()));
  CHECK_THROWS_WITH(read_checkpoint(file), Catch::Contains("checksum"));
  CHECK_THROWS_WITH(read_checkpoint(file.string() + ".none"), Catch::Contains("not found"));
  CHECK_THROWS_AS(read_checkpoint(file), CaseError);  // bad input: exit status 2 from mpe
}

TEST_CASE("run_case resumed gives the gauges and the final state of the whole run", "[checkpoint]") {
  const fs::path whole = fs::temp_directory_path() / "mpe_test_resume_whole";
  const fs::path parts = fs::temp_directory_path() / "mpe_test_resume_parts";
  fs::remove_all(whole), fs::remove_all(parts);
  Case c = sliding_bump("kdtree");
  c.gauges = {{"a", 0.1, "volume"}, {"b", 0.15, "volume"}};
  c.output_interval = 0.004;
  c.t_end = 0.03;
  RunOptions o;
  o.threads = 1;
  o.out_dir = whole;
  run_case(c, o);

  Case half = c;
  half.t_end = 0.012;
  o.out_dir = parts;
  run_case(half, o);
  o.resume = true;
  const RunSummary s = run_case(c, o);
  CHECK(s.resumed_from == Approx(0.012).margin(1e-3));

  CHECK(read(whole / "gauges.csv") == read(parts / "gauges.csv"));
  const Checkpoint a = read_checkpoint(whole / "checkpoint.bin"), b = read_checkpoint(parts / "checkpoint.bin");
  CHECK(a.time == b.time);
  CHECK(a.position == b.position);
  CHECK(a.velocity == b.velocity);
  CHECK(a.pressure == b.pressure);
  // Every frame listed exists, and the last is the whole run's last, byte for byte.
  const auto frames = listed_frames(parts), whole_frames = listed_frames(whole);
  REQUIRE(frames.size() >= whole_frames.size());
  for (const auto& f : frames) CHECK(fs::exists(parts / f));
  CHECK(read(parts / frames.back()) == read(whole / whole_frames.back()));
  CHECK(read(parts / "run.json").find("\"resumed_from\"") != std::string::npos);

  // A case with other gauges cannot continue the table.
  Case moved = c;
  moved.gauges[1].x = 0.16;
  CHECK_THROWS_WITH(run_case(moved, o), Catch::Contains("resume with the gauges"));
  moved = c;
  moved.gauges[1].name = "c";
  CHECK_THROWS_WITH(run_case(moved, o), Catch::Contains("resume with the gauges"));
  CHECK(read(whole / "gauges.csv") == read(parts / "gauges.csv"));  // nothing lost
}

TEST_CASE("mpe run stopped by SIGTERM or SIGINT leaves a run that reads back and resumes", "[cli][checkpoint]") {
  const int signal = GENERATE(SIGTERM, SIGINT);
  INFO("signal " << signal);
  const fs::path out = fs::temp_directory_path() / ("mpe_test_signal_" + std::to_string(signal));
  fs::remove_all(out);
  const pid_t pid = spawn_mpe(demo_args(out, "1.0"));
  REQUIRE(wait_for(out / "particles_000002.vtp", pid));
  kill(pid, signal);
  const int status = wait_status(pid);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 128 + signal);  // 143 for SIGTERM, 130 for SIGINT
  CHECK(read(out / "run.json").find("\"stopped\": true") != std::string::npos);
  const Checkpoint k = read_checkpoint(out / "checkpoint.bin");
  CHECK(k.time > 0.002);
  for (const auto& f : listed_frames(out)) CHECK(frame_reads(out / f));

  // Continued with the case and --set values it was started with, to a nearer end.
  const double end = k.time + 0.004;
  const std::string cmd = mpe_binary + " run --resume " + out.string() + " --threads 1 --set time.end=" +
                          std::to_string(end) + " >/dev/null 2>&1";
  const int resumed = std::system(cmd.c_str());
  REQUIRE(WIFEXITED(resumed));
  CHECK(WEXITSTATUS(resumed) == 0);
  CHECK(read_checkpoint(out / "checkpoint.bin").time == Approx(end).margin(2e-4));
  for (const auto& f : listed_frames(out)) CHECK(frame_reads(out / f));
}

TEST_CASE("mpe run killed at random moments never leaves a frame it lists unreadable", "[cli][checkpoint]") {
  const fs::path out = fs::temp_directory_path() / "mpe_test_sigkill";
  fs::remove_all(out);
  std::srand(12345);
  pid_t pid = spawn_mpe(demo_args(out, "1.0"));
  REQUIRE(wait_for(out / "checkpoint.bin", pid));
  for (int kill_count = 0; kill_count < 3; ++kill_count) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200 + std::rand() % 1300));
    kill(pid, SIGKILL);
    wait_status(pid);
    const auto frames = listed_frames(out);
    CHECK(!frames.empty());
    for (const auto& f : frames) CHECK(frame_reads(out / f));
    const Checkpoint k = read_checkpoint(out / "checkpoint.bin");  // whole, or the one before
    CHECK(k.time > 0);
    pid = spawn_mpe({"run", "--resume", out.string(), "--threads", "1"});
  }
  kill(pid, SIGKILL);
  wait_status(pid);
}
