// mpe: the command line. Its arguments, exit statuses and output layout are a
// contract other tools rely on:
//   0 success, 1 the run failed, 2 bad case or bad argument, 128 + the signal's
//   number when stopped by one (130 SIGINT, 143 SIGTERM).
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mpe/bench.hpp"
#include "mpe/case_file.hpp"
#include "mpe/checkpoint.hpp"
#include "mpe/error.hpp"
#include "mpe/runner.hpp"

#ifndef MPE_VERSION
#define MPE_VERSION "0.1.0"
#endif

namespace fs = std::filesystem;

namespace {

// Lock-free, so setting it from a signal handler is safe.
std::atomic<bool> stop_requested{false};
std::atomic<int> stop_signal{0};
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<int>::is_always_lock_free);

extern "C" void on_signal(int sig) {
  stop_signal.store(sig);
  stop_requested.store(true);
}

int stopped_status() { return 128 + (stop_signal.load() ? stop_signal.load() : SIGINT); }

void install_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  // SA_RESETHAND: a second Ctrl-C kills at once if the clean stop hangs.
  sa.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

const char* usage =
    "usage: mpe run CASE.toml [--out DIR] [--set key=value ...] [--threads N]\n"
    "       mpe run --resume DIR [--set key=value ...] [--threads N]\n"
    "       mpe bench [CASE.toml] [--steps N] [--blocks N] [--threads 1,2] [--set key=value ...]\n"
    "       mpe --version\n"
    "       mpe --help\n"
    "\n"
    "  run CASE.toml      run the case to its end time\n"
    "  --out DIR          output directory (default: out/<case file stem>)\n"
    "  --set key=value    override a case key before validation, e.g.\n"
    "                     --set time.end=1.5 --set body.0.motion.speed=0.7\n"
    "                     (value in TOML syntax, bare words are strings; repeatable)\n"
    "  --threads N        OpenMP threads (default: the OpenMP default)\n"
    "  --resume DIR       continue the run in DIR from its checkpoint.bin, with the\n"
    "                     case file and --set values it was started with, then the\n"
    "                     --set values given now (e.g. a later time.end); with a\n"
    "                     CASE.toml, that case and only the --set values given now\n"
    "\n"
    "  bench              time N steps (default 200) of a case (default\n"
    "                     cases/lee_fr101.toml, the paper-resolution Lee case) after its\n"
    "                     settling, in blocks (default 3) on each thread count (default 1\n"
    "                     and 2); prints the median block's us·core per particle-step,\n"
    "                     the speed-up, each phase's share and the output's share\n"
    "\n"
    "Writes DIR/particles_NNNNNN.vtp, DIR/particles.pvd, DIR/gauges.csv, DIR/run.json and\n"
    "DIR/checkpoint.bin (at its end, when stopped, and at time.checkpoint_interval and\n"
    "time.checkpoint_wall_interval, default every 600 s of wall time).\n"
    "Ctrl-C or SIGTERM stops cleanly after the current step, with a last frame and a\n"
    "checkpoint (exit status 130 and 143).\n"
    "Exit status: 0 success, 1 run failed, 2 bad case or argument.\n";

struct BadArgument {
  std::string message;
};

struct Args {
  fs::path case_file;  // empty with --resume alone
  std::optional<fs::path> out;
  std::optional<fs::path> resume;
  std::vector<std::string> overrides;
  int threads = 0;
};

// An integer option's value in [lo, hi], or a BadArgument naming the option.
int parse_integer(const std::string& name, const std::string& s, long lo, long hi, const char* note = "") {
  std::size_t used = 0;
  long n = lo - 1;
  try {
    n = std::stol(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != s.size() || s.empty() || n < lo || n > hi)
    throw BadArgument{name + " expects an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]" +
                      note + ", got '" + s + "'"};
  return static_cast<int>(n);
}

void check_override(const std::string& s) {
  const auto eq = s.find('=');
  if (eq == std::string::npos || eq == 0)
    throw BadArgument{"--set expects key=value, got '" + s + "'"};
}

// args: everything after "run".
Args parse_run(const std::vector<std::string>& args) {
  Args a;
  bool have_case = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    // "--opt=value" or "--opt value".
    auto option_value = [&](std::string_view name) -> std::optional<std::string> {
      const std::string eq = std::string(name) + "=";
      if (arg.rfind(eq, 0) == 0) return arg.substr(eq.size());
      if (arg != name) return std::nullopt;
      if (i + 1 >= args.size()) throw BadArgument{std::string(name) + " expects a value"};
      return args[++i];
    };
    if (arg == "--help" || arg == "-h") {
      std::fputs(usage, stdout);
      std::exit(0);
    } else if (auto v = option_value("--out")) {
      if (v->empty()) throw BadArgument{"--out expects a directory"};
      a.out = *v;
    } else if (auto v = option_value("--resume")) {
      if (v->empty()) throw BadArgument{"--resume expects a run directory"};
      a.resume = *v;
    } else if (auto v = option_value("--threads")) {
      a.threads = parse_integer("--threads", *v, 0, 4096, " (0: OpenMP default)");
    } else if (auto v = option_value("--set")) {
      check_override(*v);
      a.overrides.push_back(*v);
      // "--set a=1 b=2": further key=value words belong to the same --set.
      while (i + 1 < args.size() && args[i + 1].rfind("-", 0) != 0 &&
             args[i + 1].find('=') != std::string::npos && (have_case || a.resume)) {
        a.overrides.push_back(args[++i]);
      }
    } else if (arg.size() > 1 && arg[0] == '-') {
      throw BadArgument{"unknown option '" + arg + "' (see mpe --help)"};
    } else if (!have_case) {
      a.case_file = arg;
      have_case = true;
    } else {
      throw BadArgument{"unexpected argument '" + arg + "' (one case file per run)"};
    }
  }
  if (!have_case && !a.resume)
    throw BadArgument{"missing case file (usage: mpe run CASE.toml ... or mpe run --resume DIR)"};
  if (a.resume && a.out && fs::path(*a.out) != *a.resume)
    throw BadArgument{"--resume continues the run in its own directory: give no --out"};
  return a;
}

std::string format_seconds(double s) {
  char buf[32];
  if (s < 100)
    std::snprintf(buf, sizeof buf, "%.0f s", s);
  else if (s < 6000)
    std::snprintf(buf, sizeof buf, "%.0f min", s / 60);
  else
    std::snprintf(buf, sizeof buf, "%.1f h", s / 3600);
  return buf;
}

int run(Args a) {
  std::error_code ec;
  if (a.resume && a.case_file.empty()) {
    // The case as the run was started, then what is set now.
    const mpe::Checkpoint k = mpe::read_checkpoint(*a.resume / "checkpoint.bin");
    if (k.case_file.empty())
      throw BadArgument{"the checkpoint in '" + a.resume->string() +
                        "' was not written by `mpe run`: give the case (mpe run CASE.toml --resume DIR)"};
    a.case_file = k.case_file;
    a.overrides.insert(a.overrides.begin(), k.overrides.begin(), k.overrides.end());
  }
  if (!fs::is_regular_file(a.case_file, ec))
    throw BadArgument{"case file '" + a.case_file.string() + "' not found"};
  const mpe::Case c = mpe::load_case(a.case_file, a.overrides);

  mpe::RunOptions options;
  options.out_dir = a.resume ? *a.resume : a.out ? *a.out : fs::path("out") / a.case_file.stem();
  options.resume = a.resume.has_value();
  options.case_file = fs::absolute(a.case_file, ec).string();
  options.overrides = a.overrides;
  options.threads = a.threads;
  options.stop = &stop_requested;

  const bool tty = isatty(STDERR_FILENO) != 0;
  bool line_open = false;
  auto last_plain = std::chrono::steady_clock::now();
  bool economy_said = false;
  options.progress = [&](const mpe::Progress& p) {
    if (p.economy && p.economy->trimmed && !economy_said) {  // once, on a line of its own
      if (line_open) std::fputc('\n', stderr);
      std::fprintf(stderr, "scene: %s\n", p.economy->note.c_str());
      economy_said = true, line_open = false;
    }
    char buf[160];
    if (p.relaxing)
      std::snprintf(buf, sizeof buf, "relaxing before t = 0: %.3f/%.3f s  ETA %s", p.time, p.t_end,
                    format_seconds(p.eta_seconds).c_str());
    else
      std::snprintf(buf, sizeof buf, "t = %.3f/%.3f s  step %ld  %.1e particle-steps/s  ETA %s", p.time,
                    p.t_end, p.step, p.particle_steps_per_second, format_seconds(p.eta_seconds).c_str());
    if (tty) {
      // \r plus trailing blanks: one line rewritten in place, no leftovers.
      std::fprintf(stderr, "\r %-76s", buf);
      std::fflush(stderr);
      line_open = true;
    } else {
      // Logs and pipes: a plain line every ~10 s instead of a flood.
      const auto now = std::chrono::steady_clock::now();
      if (now - last_plain >= std::chrono::seconds(10)) {
        last_plain = now;
        std::fprintf(stderr, "%s\n", buf);
      }
    }
  };
  auto close_line = [&] {
    if (line_open) std::fputc('\n', stderr);
    line_open = false;
  };

  install_handlers();
  mpe::RunSummary s;
  try {
    s = mpe::run_case(c, options);
  } catch (const mpe::Stopped& e) {
    close_line();
    std::fprintf(stderr, "mpe: %s: %s; nothing written\n", c.name.c_str(), e.what());
    return stopped_status();
  } catch (...) {
    close_line();
    throw;
  }
  close_line();

  char resumed[48] = "", whole[64] = "";
  if (s.full_particles != s.particles)
    std::snprintf(whole, sizeof whole, " (of %zu in the whole scene)", s.full_particles);
  if (s.resumed_from >= 0) std::snprintf(resumed, sizeof resumed, ", resumed at t = %.6g s", s.resumed_from);
  std::printf(
      "mpe: %s: %zu particles%s, %ld steps, dt = %.3g s, t = %.6g s%s, %.1f s wall, %.3g "
      "us/particle-step (%d threads), output %s%s\n",
      c.name.c_str(), s.particles, whole, s.steps, s.dt, s.t_end, resumed, s.wall_seconds,
      s.us_per_particle_step, s.threads, options.out_dir.string().c_str(),
      s.stopped ? " (stopped early; continue with mpe run --resume DIR)" : "");
  std::fflush(stdout);
  return s.stopped ? stopped_status() : 0;
}

int bench(const std::vector<std::string>& args) {
  fs::path file = "cases/lee_fr101.toml";
  std::vector<std::string> overrides;
  mpe::BenchOptions o;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= args.size()) throw BadArgument{arg + " expects a value"};
      return args[++i];
    };
    if (arg == "--help" || arg == "-h") {
      std::fputs(usage, stdout);
      std::exit(0);
    } else if (arg == "--steps") {
      o.steps = parse_integer("--steps", value(), 1, 1'000'000);
    } else if (arg == "--blocks") {
      o.blocks = parse_integer("--blocks", value(), 1, 100);
    } else if (arg == "--threads") {
      const std::string list = value();
      o.threads.clear();
      std::size_t start = 0;
      while (start <= list.size()) {
        const auto comma = std::min(list.find(',', start), list.size());
        o.threads.push_back(parse_integer("--threads", list.substr(start, comma - start), 1, 4096));
        start = comma + 1;
      }
    } else if (arg == "--set") {
      const std::string v = value();
      check_override(v);
      overrides.push_back(v);
    } else if (arg.size() > 1 && arg[0] == '-') {
      throw BadArgument{"unknown option '" + arg + "' (see mpe --help)"};
    } else {
      file = arg;
    }
  }
  std::error_code ec;
  if (!fs::is_regular_file(file, ec))
    throw BadArgument{"case file '" + file.string() + "' not found (mpe bench [CASE.toml])"};
  const mpe::Case c = mpe::load_case(file, overrides);
  const mpe::BenchResult r = mpe::bench_case(c, o);
  std::fputs(mpe::format_bench(c.name, r).c_str(), stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  try {
    if (args.empty()) {
      std::fputs(usage, stderr);
      return 2;
    }
    if (args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
      std::fputs(usage, stdout);
      return 0;
    }
    if (args[0] == "--version") {
      std::printf("mpe %s\n", MPE_VERSION);
      return 0;
    }
    if (args[0] == "bench") return bench({args.begin() + 1, args.end()});
    if (args[0] != "run")
      throw BadArgument{"unknown command '" + args[0] + "' (see mpe --help)"};
    return run(parse_run({args.begin() + 1, args.end()}));
  } catch (const BadArgument& e) {
    std::fprintf(stderr, "mpe: error: %s\n", e.message.c_str());
    return 2;
  } catch (const mpe::CaseError& e) {
    std::fprintf(stderr, "mpe: error: %s\n", e.what());
    return 2;
  } catch (const mpe::RunError& e) {
    std::fprintf(stderr, "mpe: error: run failed: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mpe: error: %s\n", e.what());
    return 1;
  }
}
