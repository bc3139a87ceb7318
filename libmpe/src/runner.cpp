#include "mpe/runner.hpp"

#include <omp.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mpe/checkpoint.hpp"
#include "mpe/error.hpp"
#include "mpe/gauge.hpp"
#include "mpe/monitor.hpp"
#include "mpe/output.hpp"
#include "mpe/solver.hpp"

namespace fs = std::filesystem;

namespace mpe {

namespace {

// A minimal streaming JSON writer: objects, arrays, strings, numbers, bools.
// Commas and indentation are tracked per nesting level.
class Json {
 public:
  Json& begin_object() { return open('{'); }
  Json& end_object() { return close('}'); }
  Json& begin_array() { return open('['); }
  Json& end_array() { return close(']'); }

  Json& key(const std::string& k) {
    separate();
    string_literal(k);
    out_ += ": ";
    after_key_ = true;
    return *this;
  }
  Json& value(const std::string& s) {
    separate();
    string_literal(s);
    return *this;
  }
  Json& value(const char* s) { return value(std::string(s)); }
  Json& value(bool b) {
    separate();
    out_ += b ? "true" : "false";
    return *this;
  }
  Json& value(double x) {
    separate();
    if (!std::isfinite(x)) {  // JSON has no inf/nan
      out_ += "null";
    } else {
      // Shortest text that reads back to the same double: as exact as
      // %.17g, without the 0.040000000000000001 noise.
      char buf[32];
      const auto r = std::to_chars(buf, buf + sizeof buf, x);
      out_.append(buf, r.ptr);
    }
    return *this;
  }
  Json& value(long x) {
    separate();
    out_ += std::to_string(x);
    return *this;
  }
  Json& value(int x) { return value(static_cast<long>(x)); }
  Json& value(std::size_t x) {
    separate();
    out_ += std::to_string(x);
    return *this;
  }
  template <class T>
  Json& field(const std::string& k, const T& v) {
    key(k);
    return value(v);
  }

  const std::string& text() const { return out_; }

 private:
  Json& open(char c) {
    separate();
    out_ += c;
    first_.push_back(true);
    return *this;
  }
  Json& close(char c) {
    const bool empty = first_.back();
    first_.pop_back();
    if (!empty) newline();
    out_ += c;
    if (first_.empty()) out_ += '\n';
    return *this;
  }
  // Before any value or key: a comma unless first in its container, then a
  // new indented line; a value right after its key stays on the key's line.
  void separate() {
    if (after_key_) {
      after_key_ = false;
      return;
    }
    if (first_.empty()) return;
    if (!first_.back()) out_ += ',';
    first_.back() = false;
    newline();
  }
  void newline() {
    out_ += '\n';
    out_.append(2 * first_.size(), ' ');
  }
  void string_literal(const std::string& s) {
    out_ += '"';
    for (unsigned char ch : s) {
      switch (ch) {
        case '"': out_ += "\\\""; break;
        case '\\': out_ += "\\\\"; break;
        case '\b': out_ += "\\b"; break;
        case '\f': out_ += "\\f"; break;
        case '\n': out_ += "\\n"; break;
        case '\r': out_ += "\\r"; break;
        case '\t': out_ += "\\t"; break;
        default:
          if (ch < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", ch);
            out_ += buf;
          } else {
            out_ += static_cast<char>(ch);  // UTF-8 passes through
          }
      }
    }
    out_ += '"';
  }

  std::string out_;
  std::vector<bool> first_;
  bool after_key_ = false;
};

void write_value(Json& j, const Params::Value& v) {
  if (auto b = std::get_if<bool>(&v)) {
    j.value(*b);
  } else if (auto d = std::get_if<double>(&v)) {
    j.value(*d);
  } else if (auto s = std::get_if<std::string>(&v)) {
    j.value(*s);
  } else {
    j.begin_array();
    for (double x : std::get<std::vector<double>>(v)) j.value(x);
    j.end_array();
  }
}

void write_plugin(Json& j, const std::string& k, const PluginSpec& spec, bool object = false) {
  j.key(k).begin_object();
  j.field("type", spec.type);
  // Set as an object from C++/Python: the type and params may not describe it.
  if (object) j.field("object", true);
  j.key("params").begin_object();
  for (const auto& [name, v] : spec.params.values()) {
    j.key(name);
    write_value(j, v);
  }
  j.end_object();
  j.end_object();
}

void write_rects(Json& j, const std::string& k, const std::vector<Rect>& rects) {
  j.key(k).begin_array();
  for (const Rect& r : rects)
    j.begin_object().field("x0", r.x0).field("x1", r.x1).field("y0", r.y0).field("y1", r.y1)
        .end_object();
  j.end_array();
}

struct RunRecord {
  long steps = 0;
  double wall_seconds = 0, step_seconds = 0, us_per_particle_step = 0;
  int threads = 1, frames = 0, checkpoints = 0;
  double resumed_from = -1, checkpoint_time = -1;
  bool stopped = false;
  std::optional<std::string> failure;
};

void write_run_json(const fs::path& file, const Case& c, const Solver& s,
                    const std::vector<WaveGauge>& gauges, const RunRecord& r) {
  Json j;
  j.begin_object();
  j.field("name", c.name);
  j.key("physics").begin_object();
  j.field("rho", c.rho).field("nu", c.nu).field("g", c.g).field("gamma", c.gamma);
  j.field("sound_speed_factor", c.sound_speed_factor).field("momentum_density", c.momentum_density)
      .field("min_pressure_weight", c.min_pressure_weight).field("correction_matrix", c.correction_matrix);
  j.end_object();
  j.field("depth", c.depth).field("l0", c.l0).field("re_over_l0", c.re_over_l0);
  write_rects(j, "fluid", c.fluid);
  write_rects(j, "walls", c.walls);
  j.key("bodies").begin_array();
  for (const BodySpec& b : c.bodies) {
    j.begin_object();
    j.field("x_center", b.x_center).field("mode", b.mode);
    write_plugin(j, "shape", b.shape, b.shape_object != nullptr);
    write_plugin(j, "motion", b.motion, b.motion_object != nullptr);
    j.end_object();
  }
  j.end_array();
  write_plugin(j, "kernel", c.kernel);
  write_plugin(j, "neighbours", c.neighbours);
  write_plugin(j, "boundary", c.boundary);
  write_plugin(j, "free_surface", c.free_surface);
  j.key("stabilisers").begin_array();
  for (const PluginSpec& st : c.stabilisers) {
    j.begin_object().field("type", st.type).key("params").begin_object();
    for (const auto& [name, v] : st.params.values()) {
      j.key(name);
      write_value(j, v);
    }
    j.end_object().end_object();
  }
  j.end_array();
  // dt and t_end are the resolved/reached values; what the case asked for is
  // kept alongside (dt_requested = 0 means chosen from the Courant limits).
  j.field("dt", s.dt()).field("dt_requested", c.dt).field("dt_limit", s.dt_limit());
  j.field("courant", c.courant).field("scheme", c.scheme).field("skin_over_l0", c.skin_over_l0);
  j.field("start", c.start).field("settle_time", s.settle_time()).field("settle_damping", s.settle_damping());
  j.field("settle_cache", c.settle_cache).field("relaxed_from_cache", s.relaxed_from_cache());
  j.field("t_end", s.time()).field("t_end_requested", c.t_end);
  j.field("output_interval", c.output_interval).field("gauge_interval", c.gauge_interval);
  j.field("checkpoint_interval", c.checkpoint_interval)
      .field("checkpoint_wall_interval", c.checkpoint_wall_interval);
  j.key("fields").begin_array();
  for (const auto& f : c.fields) j.value(f);
  j.end_array();
  j.key("gauges").begin_array();
  for (const WaveGauge& g : gauges)
    j.begin_object().field("name", g.name()).field("x", g.x()).field("reference", g.reference())
        .end_object();
  j.end_array();

  j.field("sound_speed", s.context().sound_speed);
  j.field("re", s.context().re);
  const Lattice& lat = s.lattice();
  j.key("lattice").begin_object().field("n0", lat.n0).field("lambda", lat.lambda)
      .field("m0", lat.m0).end_object();
  const ParticleCounts n = s.counts();
  j.key("particles").begin_object().field("fluid", n.fluid).field("wall", n.wall)
      .field("dummy", n.dummy).field("msd", n.msd).field("total", n.total).end_object();
  // Scene economy: the water modelled and what the cut saved.
  const Economy& e = s.economy();
  const ParticleCounts& full = s.full_counts();
  j.key("economy").begin_object().field("trim", c.trim).field("trimmed", e.trimmed).field("note", e.note);
  j.key("modelled_x").begin_array().value(e.x0).value(e.x1).end_array();
  j.key("full_x").begin_array().value(e.full_x0).value(e.full_x1).end_array();
  // Freezes made, and the particle-steps computed against the whole scene's
  // (of this process's steps: a resumed run's since its resume).
  j.key("freezes").begin_array();
  for (const Economy::Freeze& f : s.freezes_made())
    j.begin_array().value(f.time).value(f.x0).value(f.x1).end_array();
  j.end_array();
  j.field("signal_speed", e.signal_speed).field("particles_full", full.total)
      .field("particle_steps", s.particle_steps())
      .field("particle_steps_saved", static_cast<double>(full.total) * static_cast<double>(r.steps) - s.particle_steps());
  j.end_object();
  j.field("steps", r.steps);
  j.field("threads", r.threads);
  j.field("wall_seconds", r.wall_seconds);
  j.field("step_seconds", r.step_seconds);
  j.field("us_per_particle_step", r.us_per_particle_step);
  j.field("neighbour_builds", s.neighbour_builds());
  j.field("list_refreshes", s.list_refreshes());
  // Wall seconds in each phase of the step since the relaxation (the
  // benchmark's phases over the whole run).
  const PhaseSeconds& ph = s.phase_seconds();
  j.key("phase_seconds").begin_object().field("neighbours", ph.neighbours).field("bodies", ph.bodies)
      .field("viscosity", ph.viscosity).field("density_surface", ph.density_surface)
      .field("pressure_gradient", ph.pressure_gradient).end_object();
  j.field("max_fluid_speed", s.max_fluid_speed());
  j.field("frames", r.frames);
  // This process's part of the run: steps, frames and wall time count from the resume.
  if (r.resumed_from >= 0) j.field("resumed_from", r.resumed_from);
  j.field("checkpoints", r.checkpoints);
  if (r.checkpoint_time >= 0) j.field("checkpoint_time", r.checkpoint_time);
  j.field("stopped", r.stopped);
  j.field("failed", r.failure.has_value());
  if (r.failure) j.field("error", *r.failure);
  j.end_object();

  write_atomically(file, j.text());  // run.json is the old one or the whole new one
}

}  // namespace

RunSummary run_case(const Case& c, const RunOptions& options) {
  using clock = std::chrono::steady_clock;
  validate(c.monitor);  // before anything runs
  if (options.threads > 0) omp_set_num_threads(options.threads);
  const int threads = omp_get_max_threads();

  // Throws CaseError on bad input, or Stopped if asked to stop while the
  // scene relaxes, before anything is written.
  const auto relax_start = clock::now();
  auto last_relax_report = relax_start;
  const fs::path checkpoint_file = options.out_dir / "checkpoint.bin";
  std::optional<Checkpoint> from;
  if (options.resume) from = read_checkpoint(checkpoint_file);
  auto relaxation_poll = [&](double relaxed, double duration) {
    const auto now = clock::now();
    if (options.progress && now - last_relax_report >= std::chrono::seconds(1)) {
      last_relax_report = now;
      const double wall = std::chrono::duration<double>(now - relax_start).count();
      Progress pr;
      pr.relaxing = true;
      pr.time = relaxed;
      pr.t_end = duration;
      pr.eta_seconds = relaxed > 0 ? wall * (duration - relaxed) / relaxed : 0.0;
      options.progress(pr);
    }
    return !(options.stop && options.stop->load());
  };
  std::string gauge_text;
  for (const GaugeSpec& g : c.gauges) gauge_text += g.name + "@" + to_string(Params::Value(g.x)) + "/" + g.rule + ";";
  if (from && from->gauges != gauge_text)
    throw CaseError("the run in '" + options.out_dir.string() + "' has the gauges '" + from->gauges +
                    "', the case '" + gauge_text + "' (name@x/rule): resume with the gauges it was started with");
  std::unique_ptr<Solver> built = from ? std::make_unique<Solver>(c, *from) : std::make_unique<Solver>(c, relaxation_poll);
  Solver& solver = *built;
  from.reset();  // its arrays are the solver's now
  const Particles& p = solver.particles();
  const std::optional<double> resume_at =
      options.resume ? std::optional<double>(solver.time()) : std::nullopt;

  const std::vector<WaveGauge> gauges = make_gauges(c, solver.gauge_offset());
  std::vector<std::string> names;
  for (const WaveGauge& g : gauges) names.push_back(g.name());

  // Unknown output fields are a CaseError here, still before the directory exists.
  VtkSeries series(options.out_dir, c.fields, resume_at);
  std::unique_ptr<GaugeTable> table;
  std::vector<std::optional<double>> readings(gauges.size());
  auto sample = [&] {
    for (std::size_t i = 0; i < gauges.size(); ++i) readings[i] = gauges[i].elevation(p);
    table->add(solver.time(), readings);
  };
  if (!gauges.empty()) {
    table = std::make_unique<GaugeTable>(options.out_dir / "gauges.csv", names, resume_at);
    if (!resume_at) sample();
  }
  Monitor monitor(solver, c.monitor);
  GaugeTable diagnostics(options.out_dir / "diagnostics.csv", Monitor::columns(), resume_at);
  auto write_frame = [&] {
    series.write(p, solver.time(), solver.frozen());
    monitor.check(solver, true);
    diagnostics.add(solver.time(), monitor.row());
  };
  long last_frame_step = -1;
  if (!resume_at) write_frame();
  // The state after the last step that passed the monitor, for the frame a
  // failed run ends its series with (five arrays copied a step: ~1 % of it).
  Particles last_good = p;
  double last_good_time = solver.time();
  if (series.last_time() && std::abs(*series.last_time() - solver.time()) <= 1e-9 * std::max(1.0, solver.time()))
    last_frame_step = solver.steps();

  const std::size_t total = solver.counts().total;
  RunRecord record;
  record.threads = threads;
  if (resume_at) record.resumed_from = *resume_at;
  Cadence frames{c.output_interval}, samples{c.gauge_interval}, checkpoints{c.checkpoint_interval};
  const double t_start = solver.time();
  if (resume_at)  // where the run that wrote the checkpoint had them
    for (Cadence* k : {&frames, &samples, &checkpoints}) k->due(t_start);
  const auto loop_start = clock::now();
  auto last_report = loop_start, last_checkpoint = loop_start;
  clock::duration in_step{};
  auto save_checkpoint = [&] {
    Checkpoint k = solver.checkpoint();
    k.case_file = options.case_file;
    k.overrides = options.overrides;
    k.gauges = gauge_text;
    write_checkpoint(checkpoint_file, k);
    ++record.checkpoints;
    record.checkpoint_time = solver.time();
    last_checkpoint = clock::now();
  };

  auto finish = [&] {
    record.wall_seconds = std::chrono::duration<double>(clock::now() - loop_start).count();
    record.step_seconds = std::chrono::duration<double>(in_step).count();
    record.us_per_particle_step =
        (record.steps > 0 && total > 0)
            ? record.wall_seconds * threads * 1e6 / (static_cast<double>(total) * record.steps)
            : 0.0;
    record.frames = series.frames();
  };

  try {
    while (solver.time() < c.t_end - 1e-12) {
      const auto t0 = clock::now();
      solver.step();
      const auto t1 = clock::now();
      in_step += t1 - t0;
      ++record.steps;
      const double t = solver.time();
      monitor.check(solver);
      if (auto why = monitor.failure(solver)) {
        monitor.check(solver, true);
        diagnostics.add(t, monitor.row());  // what broke, as the last row
        throw RunError(*why);
      }

      if (table && (c.gauge_interval <= 0 || samples.due(t))) sample();
      if (frames.due(t)) {
        write_frame();
        last_frame_step = solver.steps();
      }
      // After the step's gauges and frame: a resume keeps what is written up to here.
      if (checkpoints.due(t) ||
          (c.checkpoint_wall_interval > 0 &&
           std::chrono::duration<double>(clock::now() - last_checkpoint).count() >= c.checkpoint_wall_interval))
        save_checkpoint();

      if (options.progress && t1 - last_report >= std::chrono::seconds(1)) {
        last_report = t1;
        const double wall = std::chrono::duration<double>(t1 - loop_start).count();
        Progress pr;
        pr.time = t;
        pr.t_end = c.t_end;
        pr.step = solver.steps();
        pr.particle_steps_per_second = static_cast<double>(total) * record.steps / wall;
        const double done = t - t_start;
        pr.eta_seconds = done > 0 ? wall * std::max(0.0, c.t_end - t) / done : 0.0;
        pr.economy = &solver.economy();
        options.progress(pr);
      }
      last_good.position = p.position, last_good.velocity = p.velocity, last_good.pressure = p.pressure;
      last_good.number_density = p.number_density, last_good.free_surface = p.free_surface;
      last_good.kind = p.kind;  // a freeze changes kinds
      last_good_time = t;
      if (options.stop && options.stop->load()) {
        record.stopped = true;
        break;
      }
    }
    // The final state, once (not again if the last step already wrote it),
    // and a checkpoint of it, to continue from (a longer end time, or after a stop).
    if (solver.steps() != last_frame_step) write_frame();
    if (record.checkpoint_time != solver.time()) save_checkpoint();
  } catch (const std::exception& e) {
    // Keep whatever was written and say why the run ended; no frame or
    // checkpoint of a broken state (the last checkpoint stays).
    // The series ends with the last state that passed the monitor.
    try {
      if (!series.last_time() || last_good_time > *series.last_time()) series.write(last_good, last_good_time, solver.frozen());
    } catch (...) {
    }
    finish();
    record.failure = e.what();
    try {
      write_run_json(options.out_dir / "run.json", c, solver, gauges, record);
    } catch (...) {
      // The original error matters more than a failed record of it.
    }
    throw;
  }
  finish();
  write_run_json(options.out_dir / "run.json", c, solver, gauges, record);

  RunSummary summary;
  summary.steps = record.steps;
  summary.dt = solver.dt();
  summary.t_end = solver.time();
  summary.wall_seconds = record.wall_seconds;
  summary.us_per_particle_step = record.us_per_particle_step;
  summary.particles = total;
  summary.full_particles = solver.full_counts().total;
  summary.threads = threads;
  summary.stopped = record.stopped;
  summary.resumed_from = record.resumed_from;
  summary.checkpoints = record.checkpoints;
  return summary;
}

}  // namespace mpe
