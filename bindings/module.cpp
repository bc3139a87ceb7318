// mpe._core: the C++ core as a Python module (pybind11). Thin: Python sees the
// same Case, the solver as Simulation with numpy views of the particle state,
// the registries, and a SeabedMotion it can subclass.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <omp.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <optional>
#include <span>

#include "mpe/boundary.hpp"
#include "mpe/case_file.hpp"
#include "mpe/economy.hpp"
#include "mpe/gauge.hpp"
#include "mpe/monitor.hpp"
#include "mpe/registry.hpp"
#include "mpe/runner.hpp"
#include "mpe/solver.hpp"

namespace py = pybind11;
using namespace mpe;
using namespace pybind11::literals;

namespace {

// A Python subclass of SeabedMotion; each call takes the GIL's holder path.
class PySeabedMotion : public SeabedMotion {
 public:
  double displacement(double t) const override {
    PYBIND11_OVERRIDE_PURE(double, SeabedMotion, displacement, t);
  }
  double velocity(double t) const override { PYBIND11_OVERRIDE_PURE(double, SeabedMotion, velocity, t); }
  double acceleration(double t) const override {
    PYBIND11_OVERRIDE_PURE(double, SeabedMotion, acceleration, t);
  }
  double peak_speed() const override { PYBIND11_OVERRIDE_PURE(double, SeabedMotion, peak_speed, ); }
  std::vector<double> breaks() const override { PYBIND11_OVERRIDE(std::vector<double>, SeabedMotion, breaks, ); }
};

// Plug-in parameters from a Python dict: bool, number, str, list of numbers.
Params to_params(const py::dict& d, const std::string& context) {
  Params p(context);
  for (auto [k, v] : d) {
    const std::string key = py::str(k);
    if (py::isinstance<py::bool_>(v))
      p.set(key, v.cast<bool>());
    else if (py::isinstance<py::int_>(v) || py::isinstance<py::float_>(v))
      p.set(key, v.cast<double>());
    else if (py::isinstance<py::str>(v))
      p.set(key, v.cast<std::string>());
    else if (py::isinstance<py::sequence>(v))
      p.set(key, v.cast<std::vector<double>>());
    else
      throw CaseError("'" + p.qualified(key) + "' must be a bool, number, string or list of numbers");
  }
  return p;
}

py::dict from_params(const Params& p) {
  py::dict d;
  for (const auto& [k, v] : p.values())
    std::visit([&](const auto& x) { d[py::str(k)] = x; }, v);
  return d;
}

// The C++ side holds the Python object alive as long as it holds the motion.
std::shared_ptr<SeabedMotion> keep_alive(py::object motion) {
  auto* raw = motion.cast<SeabedMotion*>();
  return std::shared_ptr<SeabedMotion>(raw, [held = std::move(motion)](SeabedMotion*) mutable {
    py::gil_scoped_acquire gil;
    held = py::none();
  });
}

PluginSpec plugin(const std::string& type, const py::dict& params, const std::string& context) {
  return {type, to_params(params, context)};
}

template <class I>
py::list entries() {
  py::list out;
  for (const auto* e : Registry<I>::instance().entries()) {
    py::list params;
    for (const auto& d : e->params) params.append(py::dict("name"_a = d.name, "default"_a = d.fallback,
                                                           "description"_a = d.description));
    out.append(py::dict("name"_a = e->name, "summary"_a = e->summary, "params"_a = params));
  }
  return out;
}

// A read-only numpy view of a particle array; `owner` keeps the memory alive.
template <class T>
py::array view(std::span<const T> v, py::handle owner) {
  py::array a(py::dtype::of<T>(), {static_cast<py::ssize_t>(v.size())}, {sizeof(T)}, v.data(), owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}
template <class T>
py::array view(const std::vector<T>& v, py::handle owner) {
  return view(std::span<const T>(v), owner);
}
py::array view(const std::vector<Vec2>& v, py::handle owner) {
  py::array a(py::dtype::of<double>(), {static_cast<py::ssize_t>(v.size()), py::ssize_t{2}},
              {sizeof(Vec2), sizeof(double)}, v.empty() ? nullptr : v.front().data(), owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

// The solver with the case's gauges, referenced and sampled as the runner
// does it, so a scripted run records the series gauges.csv would hold, and
// the stability monitor checking every step as a run's does. Its long calls
// (the relaxation, the steps, a whole run) let go of the GIL, so that other
// Python threads run meanwhile (a Dask worker's heartbeat, a notebook);
// they take it back to check for Ctrl-C, to report progress and to call a
// motion law written in Python (its trampoline takes it itself).
struct Simulation {
  // Ctrl-C while the scene relaxes raises KeyboardInterrupt from the constructor.
  explicit Simulation(const Case& c)
      : solver(c, [](double, double) {
          py::gil_scoped_acquire gil;
          return check_signals(), true;
        }),
        monitor(solver, c.monitor),
        gauges(make_gauges(c, solver.gauge_offset())),
        cadence{c.gauge_interval} {
    sample();
  }
  // A step past a monitor limit raises RunError naming the step, time,
  // particle and cause; the state stays as that step left it, to inspect.
  void step() {
    solver.step();
    monitor.check(solver);
    if (auto why = monitor.failure(solver)) throw RunError(*why);
    if (!gauges.empty() && (cadence.interval <= 0 || cadence.due(solver.time()))) sample();
  }
  void sample() {
    if (gauges.empty()) return;
    times.push_back(solver.time());
    for (const WaveGauge& g : gauges) {
      const auto e = g.elevation(solver.particles());
      elevations.push_back(e ? *e : std::numeric_limits<double>::quiet_NaN());
    }
  }
  // Ctrl-C in a scripted loop stops between steps with KeyboardInterrupt.
  static void check_signals() {
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
  }

  Solver solver;
  Monitor monitor;
  std::vector<WaveGauge> gauges;
  Cadence cadence;
  std::vector<double> times, elevations;  // elevations: row per sample, NaN = no reading
};

py::dict economy_dict(const Economy& e) {
  py::list freezes;
  for (const Economy::Freeze& f : e.freezes) freezes.append(py::make_tuple(f.time, f.x0, f.x1));
  return py::dict("trimmed"_a = e.trimmed, "note"_a = e.note, "modelled_x"_a = py::make_tuple(e.x0, e.x1),
                  "full_x"_a = py::make_tuple(e.full_x0, e.full_x1), "signal_speed"_a = e.signal_speed,
                  "freezes"_a = freezes);
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "mpe core: cases, the MPE solver, registries";
  py::register_exception<CaseError>(m, "CaseError", PyExc_ValueError);
  py::register_exception<RunError>(m, "RunError", PyExc_RuntimeError);

  py::class_<SeabedMotion, PySeabedMotion, std::shared_ptr<SeabedMotion>>(
      m, "SeabedMotion", "Horizontal bed motion: subclass and define displacement, velocity, "
                         "acceleration (of t, s) and peak_speed() (m/s); X(t <= 0) = 0. "
                         "breaks() (optional) lists the times where u jumps or has a kink.")
      .def(py::init<>())
      .def("displacement", &SeabedMotion::displacement, "t"_a)
      .def("velocity", &SeabedMotion::velocity, "t"_a)
      .def("acceleration", &SeabedMotion::acceleration, "t"_a)
      .def("peak_speed", &SeabedMotion::peak_speed)
      .def("breaks", &SeabedMotion::breaks);

  py::class_<Case>(m, "Case", "A scene with its physics, numerics, time and output (SI units).")
      .def(py::init<>())
      .def_readwrite("name", &Case::name)
      .def_readwrite("base_dir", &Case::base_dir, "directory relative data files are read from")
      .def_readwrite("rho", &Case::rho)
      .def_readwrite("nu", &Case::nu)
      .def_readwrite("g", &Case::g)
      .def_readwrite("gamma", &Case::gamma)
      .def_readwrite("sound_speed_factor", &Case::sound_speed_factor)
      .def_readwrite("momentum_density", &Case::momentum_density)
      .def_readwrite("min_pressure_weight", &Case::min_pressure_weight)
      .def_readwrite("correction_matrix", &Case::correction_matrix)
      .def_readwrite("depth", &Case::depth)
      .def_readwrite("l0", &Case::l0)
      .def_readwrite("re_over_l0", &Case::re_over_l0)
      .def_readwrite("dt", &Case::dt)
      .def_readwrite("courant", &Case::courant)
      .def_readwrite("scheme", &Case::scheme)
      .def_readwrite("skin_over_l0", &Case::skin_over_l0)
      .def_readwrite("lattice", &Case::lattice)
      .def_readwrite("start", &Case::start)
      .def_readwrite("settle_time", &Case::settle_time)
      .def_readwrite("settle_damping", &Case::settle_damping)
      .def_readwrite("settle_courant", &Case::settle_courant,
                     "c dt / l0 of the relaxation's steps but its last 3 damping times (default 0.5); 0: the run's step")
      .def_readwrite("settle_cache", &Case::settle_cache)
      .def_readwrite("trim", &Case::trim)
      .def_readwrite("freeze", &Case::freeze)
      .def_readwrite("keep", &Case::keep)
      .def_readwrite("t_end", &Case::t_end)
      .def_readwrite("output_interval", &Case::output_interval)
      .def_readwrite("gauge_interval", &Case::gauge_interval)
      .def_readwrite("checkpoint_interval", &Case::checkpoint_interval)
      .def_readwrite("checkpoint_wall_interval", &Case::checkpoint_wall_interval)
      .def_property("monitor_max_compression", [](const Case& c) { return c.monitor.max_compression; },
                    [](Case& c, double x) { c.monitor.max_compression = x; })
      .def_property("monitor_min_pair_distance", [](const Case& c) { return c.monitor.min_pair_distance; },
                    [](Case& c, double x) { c.monitor.min_pair_distance = x; })
      .def_readwrite("fields", &Case::fields)
      .def("add_tank", &Case::add_tank, "x0"_a, "length"_a, "wall_height"_a,
           "Bed, two end walls and water of the case's depth (set depth and l0 first).")
      .def("add_fluid", [](Case& c, double x0, double x1, double y0, double y1) {
             c.fluid.push_back({x0, x1, y0, y1});
           }, "x0"_a, "x1"_a, "y0"_a, "y1"_a)
      .def("add_wall", [](Case& c, double x0, double x1, double y0, double y1) {
             c.walls.push_back({x0, x1, y0, y1});
           }, "x0"_a, "x1"_a, "y0"_a, "y1"_a)
      .def("add_body",
           [](Case& c, double x_center, const std::string& shape, const py::dict& shape_params,
              py::object motion, const py::dict& motion_params, const std::string& mode) {
             const std::string ctx = "body." + std::to_string(c.bodies.size());
             if (mode != "rigid" && mode != "deforming")
               throw CaseError("'" + ctx + ".mode' = \"" + mode + "\" is not one of: rigid, deforming");
             BodySpec b;
             b.x_center = x_center;
             b.mode = mode;
             b.shape = plugin(shape, shape_params, ctx + ".shape");
             if (py::isinstance<py::str>(motion)) {
               b.motion = plugin(motion.cast<std::string>(), motion_params, ctx + ".motion");
             } else {
               b.motion = {"python:" + std::string(py::str(motion.get_type().attr("__name__"))),
                           Params(ctx + ".motion")};
               b.motion_object = keep_alive(motion);
             }
             c.bodies.push_back(std::move(b));
           },
           "x_center"_a, "shape"_a, "shape_params"_a = py::dict(), "motion"_a,
           "motion_params"_a = py::dict(), "mode"_a = "rigid",
           "A body: shape by registry name, motion by name (with params) or a SeabedMotion object; "
           "mode \"rigid\" (a solid sliding on the bed) or \"deforming\" (the bed deforms).")
      .def("set_plugin",
           [](Case& c, const std::string& what, const std::string& type, const py::dict& params) {
             PluginSpec spec = plugin(type, params, what);
             if (what == "kernel") c.kernel = spec;
             else if (what == "neighbours") c.neighbours = spec;
             else if (what == "boundary") c.boundary = spec;
             else if (what == "free_surface") c.free_surface = spec;
             else if (what == "stabiliser") c.stabilisers = {spec};
             else throw CaseError("unknown concept '" + what +
                                  "' (known: kernel, neighbours, boundary, free_surface, stabiliser)");
           }, "concept"_a, "type"_a, "params"_a = py::dict())
      .def("add_gauge",
           [](Case& c, const std::string& name, double x, const std::string& rule) {
             // Checked as the case file checks it, with the same message.
             Params p("gauge." + std::to_string(c.gauges.size()));
             p.set("rule", std::string(rule));
             c.gauges.push_back({name, x, p.text("rule", "volume", gauge_rules)});
           },
           "name"_a, "x"_a, "rule"_a = "volume")
      .def_property_readonly("fluid", [](const Case& c) {
        py::list out;
        for (const auto& r : c.fluid) out.append(py::make_tuple(r.x0, r.x1, r.y0, r.y1));
        return out;
      }, "water rectangles (x0, x1, y0, y1), m")
      .def_property_readonly("gauges", [](const Case& c) {
        py::list out;
        for (const auto& g : c.gauges) out.append(py::make_tuple(g.name, g.x));
        return out;
      })
      .def_property_readonly("bodies", [](const Case& c) {
        py::list out;
        for (const auto& b : c.bodies)
          out.append(py::dict("x_center"_a = b.x_center, "mode"_a = b.mode, "shape"_a = b.shape.type,
                              "shape_params"_a = from_params(b.shape.params), "motion"_a = b.motion.type,
                              "motion_params"_a = from_params(b.motion.params)));
        return out;
      })
      .def_property_readonly("stabilisers", [](const Case& c) {
        py::list out;
        for (const auto& s : c.stabilisers) out.append(py::make_tuple(s.type, from_params(s.params)));
        return out;
      });

  m.def("load_case", &load_case, "file"_a, "overrides"_a = std::vector<std::string>{},
        "Load a TOML case; overrides are 'dotted.key=value' strings.");
  m.def("parse_case", &parse_case, "text"_a, "overrides"_a = std::vector<std::string>{},
        "source"_a = "case");
  m.def("plan_economy", [](const Case& c) { return economy_dict(plan_economy(c)); }, "case"_a,
        "What the scene economy (scene.trim) would model of the case, without building it: trimmed, "
        "note, modelled_x and full_x (m), signal_speed (m/s).");

  py::class_<Simulation>(m, "Simulation", "The MPE solver on a case's scene (built on construction), "
                                          "with the case's gauges sampled as a run samples them.")
      .def(py::init([](const Case& c) {
             py::gil_scoped_release nogil;
             return std::make_unique<Simulation>(c);
           }), "case"_a)
      .def("step", [](Simulation& s, long n) {
             for (long k = 0; k < n; ++k) {
               {
                 py::gil_scoped_release nogil;
                 s.step();
               }
               Simulation::check_signals();
             }
           }, "n"_a = 1, "Advance n time steps; RunError when a step breaks a monitor limit (case.monitor_*).")
      .def("advance", [](Simulation& s, double duration) {
             const double end = s.solver.time() + duration;
             while (s.solver.time() < end - 1e-12) {
               {
                 py::gil_scoped_release nogil;
                 s.step();
               }
               Simulation::check_signals();
             }
           }, "duration"_a, "Advance by at least `duration` seconds (whole steps).")
      .def("health", [](Simulation& s) {
             const Health& h = s.monitor.check(s.solver, true);
             py::dict d;
             d["kinetic_energy"] = h.kinetic_energy, d["potential_energy"] = h.potential_energy;
             d["internal_energy"] = h.internal_energy;
             d["volume"] = h.volume, d["max_compression"] = h.max_compression;
             d["min_pair_distance"] = h.min_pair_distance, d["max_speed"] = h.max_speed;
             d["outside"] = h.outside, d["non_finite"] = h.non_finite, d["surface"] = h.surface;
             return d;
           }, "The stability monitor's figures for the present state, as diagnostics.csv records them: "
              "energies (J/m: kinetic, potential, internal = the EOS's elastic), volume (m^2), "
              "worst n/n0 - 1, closest pair / l0, largest speed (m/s), "
              "counts of fluid particles outside the domain, non-finite, on the free surface.")
      .def_property_readonly("time", [](const Simulation& s) { return s.solver.time(); })
      .def_property_readonly("steps", [](const Simulation& s) { return s.solver.steps(); })
      .def_property_readonly("dt", [](const Simulation& s) { return s.solver.dt(); })
      .def_property_readonly("dt_limit", [](const Simulation& s) { return s.solver.dt_limit(); })
      .def_property_readonly("relaxed_from_cache", [](const Simulation& s) { return s.solver.relaxed_from_cache(); },
                             "Whether the relaxed state before t = 0 was read from the cache (scene.settle_cache).")
      .def_property_readonly("sound_speed", [](const Simulation& s) { return s.solver.context().sound_speed; })
      .def_property_readonly("profile", [](const Simulation& s) {
             const PhaseSeconds& ph = s.solver.phase_seconds();
             py::dict d;
             d["neighbours"] = ph.neighbours, d["bodies"] = ph.bodies, d["viscosity"] = ph.viscosity;
             d["density_surface"] = ph.density_surface, d["pressure_gradient"] = ph.pressure_gradient;
             d["neighbour_builds"] = s.solver.neighbour_builds(), d["list_refreshes"] = s.solver.list_refreshes();
             return d;
           }, "Wall seconds in each phase of the step since the relaxation, and the neighbour-list "
              "rebuilds and movers' refreshes so far (as mpe bench reports them).")
      .def_property_readonly("positions", [](py::object self) {
        return view(self.cast<const Simulation&>().solver.particles().position, self);
      }, "(N, 2) float64 view, m")
      .def_property_readonly("velocities", [](py::object self) {
        return view(self.cast<const Simulation&>().solver.particles().velocity, self);
      }, "(N, 2) float64 view, m/s")
      .def_property_readonly("pressure", [](py::object self) {
        return view(self.cast<const Simulation&>().solver.particles().pressure, self);
      }, "(N,) float64 view, Pa")
      .def_property_readonly("number_density", [](py::object self) {
        return view(self.cast<const Simulation&>().solver.particles().number_density, self);
      })
      .def_property_readonly("volumes", [](py::object self) {
        return view(self.cast<const Simulation&>().solver.particles().volume, self);
      }, "(N,) float64 view, m^2 per unit width at zero pressure (l0^2 on the lattice; a column "
         "fitted to its depth has slightly larger or smaller ones)")
      .def_property_readonly("kind", [](py::object self) {
        const auto& k = self.cast<const Simulation&>().solver.particles().kind;
        static_assert(sizeof(Kind) == 1);
        const auto& bytes = reinterpret_cast<const std::vector<std::uint8_t>&>(k);
        return view(bytes, self);
      }, "(N,) uint8 view: 0 fluid, 1 wall, 2 dummy, 3 msd (frozen water: the wall or dummy it acts as)")
      .def_property_readonly("frozen", [](py::object self) {
        return view(self.cast<const Simulation&>().solver.frozen(), self);
      }, "(N,) uint8 view, 1 for water the scene economy froze (scene.freeze); frames write it as kind 4")
      .def_property_readonly("free_surface", [](py::object self) {
        return view(self.cast<const Simulation&>().solver.particles().free_surface, self);
      }, "(N,) uint8 view, 1 on the free surface")
      .def("place_fluid", [](Simulation& s, py::array_t<double, py::array::c_style | py::array::forcecast> r,
                             py::array_t<double, py::array::c_style | py::array::forcecast> v) {
        auto rows = [](const py::array_t<double, py::array::c_style | py::array::forcecast>& a, const char* name) {
          if (a.ndim() != 2 || a.shape(1) != 2)
            throw CaseError(std::string("place_fluid: '") + name + "' must be an (N, 2) array");
          std::vector<Vec2> out(static_cast<std::size_t>(a.shape(0)));
          for (std::size_t k = 0; k < out.size(); ++k) out[k] = Vec2(a.at(k, 0), a.at(k, 1));
          return out;
        };
        s.solver.place_fluid(rows(r, "positions"), rows(v, "velocities"));
        s.times.clear(), s.elevations.clear();
        s.sample();
      }, "positions"_a, "velocities"_a,
         "Scripted initial conditions: put the fluid particles (in the order of kind == 0) at "
         "positions (N, 2, m) with velocities (N, 2, m/s). The gauges' series restart from this state.")
      .def_property_readonly("counts", [](const Simulation& s) {
        const auto c = s.solver.counts();
        return py::dict("fluid"_a = c.fluid, "wall"_a = c.wall, "dummy"_a = c.dummy, "msd"_a = c.msd,
                        "total"_a = c.total);
      })
      .def_property_readonly("economy", [](const Simulation& s) {
        py::dict d = economy_dict(s.solver.economy());
        d["particles_full"] = s.solver.full_counts().total;
        py::list made;
        for (const Economy::Freeze& f : s.solver.freezes_made()) made.append(py::make_tuple(f.time, f.x0, f.x1));
        d["freezes_made"] = made;
        d["particle_steps"] = s.solver.particle_steps();
        return d;
      }, "Scene economy (scene.trim, scene.freeze): whether the scene was cut, the water's x-range modelled "
         "and the whole scene's (m), the signal speed bound (m/s), the freezes planned and made so far "
         "((t, x0, x1): from t the water outside [x0, x1] is frozen), the whole scene's particle count and "
         "the particle-steps computed so far (a freeze's dormant particles not counted).")
      .def_property_readonly("lattice", [](const Simulation& s) {
        const Lattice& l = s.solver.lattice();
        return py::dict("n0"_a = l.n0, "lambda"_a = l.lambda, "m0"_a = l.m0);
      })
      .def("surface_levels", [](const Simulation& s, const std::vector<double>& xs) {
             // The gauge reading (method.md §9) at each x: surface height y (m), NaN if none.
             const std::vector<double> y =
                 WaveGauge::levels(s.solver.particles(), xs, s.solver.context().l0, s.solver.gauge_offset());
             return py::array_t<double>(std::vector<py::ssize_t>{static_cast<py::ssize_t>(y.size())},
                                        y.data());
           }, "x"_a, "Surface height y (m) at each x by the gauge rule; NaN where it cannot read.")
      .def_property_readonly("gauge_offset", [](const Simulation& s) { return s.solver.gauge_offset(); },
                             "What the gauge rule reads above the relaxed surface at rest (m); the case's "
                             "gauges subtract it")
      .def_property_readonly("gauge_names", [](const Simulation& s) {
        std::vector<std::string> names;
        for (const WaveGauge& g : s.gauges) names.push_back(g.name());
        return names;
      })
      .def_property_readonly("_gauge_times", [](const Simulation& s) {
        return py::array_t<double>(std::vector<py::ssize_t>{static_cast<py::ssize_t>(s.times.size())}, s.times.data());
      })
      .def_property_readonly("_gauge_elevations", [](const Simulation& s) {
        const auto rows = static_cast<py::ssize_t>(s.times.size());
        const auto cols = static_cast<py::ssize_t>(s.gauges.size());
        return py::array_t<double>({rows, cols}, s.elevations.data());
      });

  py::class_<WaveGauge>(m, "WaveGauge", "Surface elevation at x (method.md §9); None: no valid reading.")
      .def(py::init<std::string, double, double, double, bool>(), "name"_a, "x"_a, "l0"_a, "offset"_a = 0.0,
           "top"_a = false,
           "offset: what the rule reads above water at rest (m), Simulation.gauge_offset for a case's "
           "gauges; top: the paper's rule, the top particles' centres + l0/2")
      .def("level", [](const WaveGauge& g, const Simulation& s) { return g.level(s.solver.particles()); })
      .def("elevation", [](const WaveGauge& g, const Simulation& s) {
             return g.elevation(s.solver.particles());
           })
      .def("set_reference", &WaveGauge::set_reference)
      .def_property_readonly("reference", &WaveGauge::reference)
      .def_property_readonly("name", &WaveGauge::name)
      .def_property_readonly("x", &WaveGauge::x);

  m.def("set_threads", [](int n) {
    if (n < 1) throw CaseError("threads must be >= 1, got " + std::to_string(n));
    omp_set_num_threads(n);
  }, "n"_a, "OpenMP threads for Simulation stepping (mpe.run takes its own threads=).");
  m.def("make_motion", [](const std::string& type, const py::dict& params, const std::string& base_dir) {
    PluginContext context;
    context.base_dir = base_dir;
    return std::shared_ptr<SeabedMotion>(
        Registry<SeabedMotion>::instance().create(type, to_params(params, "motion"), context));
  }, "type"_a, "params"_a = py::dict(), "base_dir"_a = ".",
        "A built-in seabed motion by registry name, to evaluate X(t), u(t); relative data files "
        "(a tabulated history) are read from base_dir.");

  m.def("registries", [] {
    return py::dict("kernel"_a = entries<Kernel>(), "neighbour_search"_a = entries<NeighbourSearch>(),
                    "boundary"_a = entries<Boundary>(), "free_surface"_a = entries<FreeSurfaceDetector>(),
                    "seabed_motion"_a = entries<SeabedMotion>(), "bed_shape"_a = entries<BedShape>(),
                    "stabiliser"_a = entries<Stabiliser>());
  }, "Every registered plug-in by concept, with its parameters.");

  m.def("_run",
        [](const Case& c, const std::filesystem::path& out, int threads,
           std::function<void(py::dict)> progress, bool resume) {
          std::atomic<bool> stop{false};
          std::optional<py::error_already_set> interrupted;
          RunOptions o;
          o.out_dir = out;
          o.threads = threads;
          o.stop = &stop;
          o.resume = resume;
          // Called about once a second: the place to notice Ctrl-C and stop cleanly.
          o.progress = [&](const Progress& p) {
            py::gil_scoped_acquire gil;
            if (PyErr_CheckSignals() != 0) {
              interrupted.emplace();  // takes the pending KeyboardInterrupt off the stack
              stop = true;
              return;
            }
            if (progress)
              progress(py::dict("relaxing"_a = p.relaxing, "time"_a = p.time, "t_end"_a = p.t_end, "step"_a = p.step,
                                "particle_steps_per_second"_a = p.particle_steps_per_second,
                                "eta_seconds"_a = p.eta_seconds));
          };
          RunSummary r;
          try {
            py::gil_scoped_release nogil;  // the progress callback takes it back
            r = run_case(c, o);
          } catch (const Stopped&) {
            if (interrupted) throw *interrupted;  // KeyboardInterrupt while relaxing: nothing written
            throw;
          }
          if (interrupted) throw *interrupted;  // KeyboardInterrupt, after a clean stop
          return py::dict("steps"_a = r.steps, "dt"_a = r.dt, "t_end"_a = r.t_end,
                          "wall_seconds"_a = r.wall_seconds,
                          "us_per_particle_step"_a = r.us_per_particle_step, "particles"_a = r.particles,
                          "full_particles"_a = r.full_particles,
                          "threads"_a = r.threads, "stopped"_a = r.stopped,
                          "resumed_from"_a = r.resumed_from >= 0 ? py::object(py::float_(r.resumed_from)) : py::none(),
                          "checkpoints"_a = r.checkpoints);
        },
        "case"_a, "out"_a, "threads"_a = 0, "progress"_a = nullptr, "resume"_a = false,
        "Run a case to its end, writing the VTK series, gauges.csv and run.json into `out`.");
}
