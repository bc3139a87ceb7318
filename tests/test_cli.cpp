// The command line contract: exit statuses, the files of a run, run.json keys.
#include <catch2/catch.hpp>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>

namespace fs = std::filesystem;

namespace {
const std::string mpe = MPE_BINARY_DIR "/bin/mpe";

int run(const std::string& args) {
  const int status = std::system((mpe + " " + args + " >/dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string read(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

TEST_CASE("mpe run writes the series, gauges and run.json", "[cli]") {
  const fs::path out = fs::temp_directory_path() / "mpe_test_cli";
  fs::remove_all(out);
  const std::string demo = MPE_SOURCE_DIR "/cases/demo.toml";
  REQUIRE(run("run " + demo + " --out " + out.string() +
              " --set time.end=0.004 --set time.output_interval=0.002 --set scene.tank.length=0.3"
              " --set body.0.x_center=0.1 --set gauge.0.x=0.15 --set gauge.1.x=0.2 --threads 1"
              " --set scene.settle_time=0.13") == 0);
  CHECK(fs::exists(out / "particles.pvd"));
  CHECK(fs::exists(out / "particles_000000.vtp"));
  CHECK(fs::exists(out / "particles_000002.vtp"));
  const std::string csv = read(out / "gauges.csv");
  CHECK(csv.rfind("t,x7.5h,x12.5h\n", 0) == 0);
  const std::string json = read(out / "run.json");
  for (const char* key : {"\"particles\"", "\"fluid\"", "\"wall\"", "\"dummy\"", "\"total\"", "\"steps\"",
                          "\"dt\"", "\"t_end\"", "\"threads\": 1", "\"wall_seconds\"",
                          "\"us_per_particle_step\"", "\"list_refreshes\"", "\"phase_seconds\"",
                          "\"pressure_gradient\""})
    CHECK(json.find(key) != std::string::npos);
  const std::string pvd = read(out / "particles.pvd");
  CHECK(pvd.find("timestep=\"0\"") != std::string::npos);
}

TEST_CASE("mpe exits 2 on a bad case or argument, before writing anything", "[cli]") {
  const fs::path out = fs::temp_directory_path() / "mpe_test_cli_bad";
  fs::remove_all(out);
  const std::string demo = MPE_SOURCE_DIR "/cases/demo.toml";
  CHECK(run("run " + demo + " --out " + out.string() + " --set physics.nuu=1") == 2);
  CHECK(run("run " + demo + " --out " + out.string() + " --set time.dt=0.01") == 2);
  CHECK(run("run " + demo + " --out " + out.string() + " --set body.0.motion.type=warp") == 2);
  CHECK(run("run /nonexistent/case.toml --out " + out.string()) == 2);
  CHECK(run("run " + demo + " --threads many") == 2);
  CHECK(run("frobnicate") == 2);
  CHECK(run("run --resume " + out.string()) == 2);  // no checkpoint there
  CHECK(run("run --resume " + out.string() + " --out /tmp/elsewhere") == 2);
  CHECK_FALSE(fs::exists(out));
  CHECK(run("--version") == 0);
}

// The demo relaxes for 20 sqrt(h / g) (over a minute on one thread) before
// t = 0: a Ctrl-C then stops it within a few dozen steps, with status 130,
// and nothing is written.
TEST_CASE("mpe run stops on SIGINT while the scene relaxes, writing nothing", "[cli]") {
  const fs::path out = fs::temp_directory_path() / "mpe_test_cli_relax";
  fs::remove_all(out);
  const std::string demo = MPE_SOURCE_DIR "/cases/demo.toml";
  const auto start = std::chrono::steady_clock::now();
  const int status = std::system(("timeout --preserve-status -s INT 3 " + mpe + " run " + demo + " --out " +
                                  out.string() + " --threads 1 >/dev/null 2>&1").c_str());
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 130);
  CHECK(seconds < 20);
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("mpe bench runs and prints its figures, and bad arguments exit 2", "[cli][bench]") {
  // The benchmark's figures are read by people, not asserted (the machines
  // are shared and noisy): this checks only that it runs and reports.
  const fs::path log = fs::temp_directory_path() / "mpe_test_bench.txt";
  const std::string demo = MPE_SOURCE_DIR "/cases/demo.toml";
  const std::string small =
      " --set scene.tank.length=0.3 --set body.0.x_center=0.1 --set time.end=0.2 --set gauge=[]";
  const int status = std::system((mpe + " bench " + demo + " --steps 3 --blocks 1 --threads 1,2" + small + " >" +
                                  log.string() + " 2>&1").c_str());
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
  const std::string out = read(log);
  INFO(out);
  for (const char* s : {"particles", "us·core/particle-step", "speed-up 1 -> 2 threads", "output:",
                        "neighbours", "full rebuild (s)", "pressure gradient"})
    CHECK(out.find(s) != std::string::npos);
  CHECK(run("bench " + demo + " --steps 0") == 2);
  CHECK(run("bench " + demo + " --threads 0") == 2);
  CHECK(run("bench /nonexistent/case.toml") == 2);
}
