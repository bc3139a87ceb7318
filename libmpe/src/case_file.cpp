// TOML case files.
//
// Schema (every key not listed here is an error naming its dotted path):
//
//   name = "lee_fr101"            # optional, default: the file stem
//
//   [physics]                     # all optional
//   rho = 1000.0                  # kg/m^3, [1, 1e5]
//   nu = 1.0e-6                   # m^2/s, [0, 1]
//   g = 9.81                      # m/s^2, [0, 100]
//   gamma = 7.0                   # Tait exponent, [1, 20]
//   sound_speed_factor = 5.0      # k_c in c = k_c v_c (method.md §3), [5, 100]
//   momentum_density = "local"    # rho in dt/rho grad p: "local" (from the EOS) | "reference"
//   min_pressure_weight = 0.5     # lambda in p_hat = p_i - lambda (p_i - min p_j) (method.md §4), [0, 1]
//   correction_matrix = true      # D_i^-1 in the pressure gradient (method.md §4); false: plain MPS
//
//   [scene]
//   depth = 0.04                  # still-water depth h (m), required, (0, 1e4]
//   l0 = 0.002                    # particle spacing (m), required, (0, depth/4]
//   re_over_l0 = 3.1              # r_e / l0, [2, 5]
//   lattice = "staggered"         # "staggered" | "square" | "hexagonal"
//   start = "hydrostatic"         # "hydrostatic" | "lattice"
//   settle_time = "auto"          # s of damped relaxation before t = 0, [0, 100]; "auto": 20 sqrt(h / g)
//   settle_damping = "auto"       # its damping time (s), (0, 100]; "auto": sqrt(h / g)
//   settle_courant = 0.5          # c dt / l0 of its steps but the last 3 damping times, [0, 1);
//                                 #   0: the run's step (README, "The rest state")
//   settle_cache = true           # read the relaxed state back from the cache when the
//                                 #   same scene was relaxed before (MPE_CACHE_DIR)
//   trim = true                   # with gauges: build only the water that can reach them
//                                 #   by time.end (README, "Scene economy"); false: all of it
//   freeze = true                 # with trim: freeze, as the run goes, the water the gauges
//                                 #   can no longer see (README, "Scene economy")
//   keep = [1.0, 2.0]             # x-range (m) the economy keeps besides the gauges, x1 > x0
//
//   [scene.tank]                  # optional: bed, two end walls and the water
//   x0 = 0.0                      # m, [-1e4, 1e4], default 0
//   length = 0.5                  # m, required, (0, 1e4]
//   wall_height = 0.08            # m, (depth, 1e4], default 2 * depth
//
//   [[scene.fluid]]               # optional extra water rectangles
//   x = [0.0, 0.5]                # [x0, x1] (m), x1 > x0
//   y = [0.0, 0.04]               # [y0, y1] (m), y1 > y0
//   [[scene.wall]]                # optional extra solid rectangles, same form
//
//   [[body]]                      # zero or more seabed-deformation bodies
//   x_center = 0.5                # initial centre (m), required, [-1e4, 1e4]
//   [body.shape]                  # required: bed-shape plug-in
//   type = "semi_ellipse"         # registry name, required
//   length = 0.049                # every other key goes to the plug-in
//   [body.motion]                 # required: seabed-motion plug-in
//   type = "instantaneous"
//   speed = 0.633
//
//   [kernel]        type = "third_order"            (+ plug-in keys)
//   [neighbours]    type = "kdtree", skin = 0.4     skin: list skin / l0, [0, 2]
//   [boundary]      type = "extrapolated"           (+ plug-in keys)
//   [free_surface]  type = "two_criterion"          (+ plug-in keys)
//   [stabiliser]    type = "filtered_viscosity"     (+ plug-in keys); or
//   [[stabiliser]]  one table per stabiliser to combine several (stabiliser = []: none)
//
//   [time]
//   end = 1.0                     # s, required, (0, 1e4]
//   dt = 0.0                      # s, [0, 1e-3); 0 = chosen from the Courant limits
//   courant = 0.3                 # c dt / l0 when dt is chosen, (0, 1)
//   scheme = "predictor_corrector"  # pressure at r* (method.md §7) | "symplectic": at r^k
//   output_interval = 0.05        # s between VTK frames, [0, 1e4]; 0 = first and last only
//   gauge_interval = 0.0          # s between gauge samples, [0, 1e4]; 0 = every step
//   checkpoint_interval = 0.0     # s of flow between checkpoints, [0, 1e4]; 0 = none
//   checkpoint_wall_interval = 600  # s of wall time between checkpoints, [0, 1e6]; 0 = none
//
//   [output]
//   fields = ["velocity", "pressure", "number_density", "kind", "free_surface"]
//
//   [monitor]                     # the stability monitor's limits (monitor.hpp)
//   max_compression = 0.3         # n / n0 - 1 of a fluid particle, (0, 10]
//   min_pair_distance = 0.02      # closest pair / l0, [0, 1)
//
//   [[gauge]]
//   name = "x49h"                 # optional, default "g<index>" (index from 0); unique
//   x = 2.47                      # m, required, inside the x-range of a fluid region
//   rule = "volume"               # or "top": the top particles' centres + l0/2 (gauge.hpp)
//
// Plug-in tables: `type` (a string) picks the registry name; every other key
// becomes a Params entry (integers and floats -> double, booleans -> bool,
// strings -> string, arrays of numbers -> vector<double>) with the dotted
// section as context ("kernel", "body.0.motion", "stabiliser.1", ...). The
// plug-in checks its own keys when the solver builds it.
//
// Overrides "dotted.key=value" are applied to the TOML tree before any check:
// the value is parsed as TOML, else taken as a bare string; a numeric path
// component indexes an array of tables ("body.0.motion.speed=0.7").
#include "mpe/case_file.hpp"

#include <algorithm>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>

#include <toml++/toml.h>

#include "mpe/error.hpp"
#include "mpe/output.hpp"

namespace mpe {

namespace {

using Names = std::vector<std::string>;

constexpr double kBig = 1e4;  // generous bound on lengths and times (m, s)

std::string fmt(double x) {
  std::ostringstream s;
  s.precision(12);
  s << x;
  return s.str();
}

std::string join(const Names& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

bool contains(const Names& names, const std::string& n) {
  return std::find(names.begin(), names.end(), n) != names.end();
}

std::string dotted(const std::string& context, const std::string& key) {
  return context.empty() ? key : context + "." + key;
}

// A value as the user wrote it, for error messages.
std::string describe(const toml::node& n) {
  if (n.is_table()) return "a table";
  if (n.is_array_of_tables()) return "an array of tables";
  std::ostringstream s;
  n.visit([&](auto&& v) { s << v; });
  return s.str();
}

// The TOML value as a Params value, or nothing when Params cannot hold it.
std::optional<Params::Value> plain_value(const toml::node& n) {
  if (auto i = n.as_integer()) return static_cast<double>(i->get());
  if (auto f = n.as_floating_point()) return f->get();
  if (auto b = n.as_boolean()) return b->get();
  if (auto s = n.as_string()) return s->get();
  if (auto a = n.as_array()) {
    std::vector<double> out;
    for (const auto& e : *a) {
      if (auto i = e.as_integer()) out.push_back(static_cast<double>(i->get()));
      else if (auto f = e.as_floating_point()) out.push_back(f->get());
      else return std::nullopt;
    }
    return out;
  }
  return std::nullopt;
}

// A fixed section: unknown keys are rejected here with the full accepted list,
// the plain keys become a Params whose getters check types and ranges, and the
// nested tables named in `subs` are left for the caller.
Params fixed_section(const toml::table& t, const std::string& context, const Names& keys,
                     const Names& subs = {}) {
  Params p(context);
  for (auto&& [k, v] : t) {
    const std::string key(k.str());
    if (contains(subs, key)) continue;
    if (!contains(keys, key)) {
      Names all = keys;
      all.insert(all.end(), subs.begin(), subs.end());
      throw CaseError("unknown key '" + dotted(context, key) + "' (accepted: " + join(all) + ")");
    }
    auto value = plain_value(v);
    if (!value)
      throw CaseError("'" + dotted(context, key) + "' must be a number or a string, got " +
                      describe(v));
    p.set(key, std::move(*value));
  }
  return p;
}

// An optional nested table; absent gives an empty one.
const toml::table& sub_table(const toml::table& t, const std::string& context,
                             const std::string& key) {
  static const toml::table empty;
  const toml::node* n = t.get(key);
  if (!n) return empty;
  if (!n->is_table())
    throw CaseError("'" + dotted(context, key) + "' must be a table ([" + dotted(context, key) +
                    "]), got " + describe(*n));
  return *n->as_table();
}

// An optional array of tables ([[key]]); `single_ok` also accepts one table.
std::vector<const toml::table*> table_list(const toml::table& t, const std::string& context,
                                           const std::string& key, bool single_ok = false) {
  std::vector<const toml::table*> out;
  const toml::node* n = t.get(key);
  if (!n) return out;
  if (single_ok && n->is_table()) return {n->as_table()};
  const toml::array* a = n->as_array();
  bool ok = a != nullptr;
  if (a)
    for (const auto& e : *a) ok = ok && e.is_table();
  if (!ok)
    throw CaseError("'" + dotted(context, key) + "' must be an array of tables ([[" +
                    dotted(context, key) + "]]" + (single_ok ? " or one [table]" : "") +
                    "), got " + describe(*n));
  for (const auto& e : *a) out.push_back(e.as_table());
  return out;
}

// Params::number checks closed ranges; this adds the open ends the schema
// needs ("> 0", "< 1e-3") with the message in interval notation.
double ranged(const Params& p, const std::string& key, std::optional<double> fallback, double lo,
              double hi, bool lo_open, bool hi_open) {
  if (!lo_open && !hi_open) return fallback ? p.number(key, *fallback, lo, hi) : p.number(key, lo, hi);
  constexpr double any = std::numeric_limits<double>::max();  // type and finiteness only
  const double v = fallback ? p.number(key, *fallback, -any, any) : p.number(key, -any, any);
  if (fallback && !p.has(key)) return v;
  const bool ok = (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  if (!ok)
    throw CaseError("'" + p.qualified(key) + "' = " + fmt(v) + " is out of range " +
                    (lo_open ? "(" : "[") + fmt(lo) + ", " + fmt(hi) + (hi_open ? ")" : "]"));
  return v;
}

// A plug-in table: `type` names it, everything else (except `skip`) is handed
// over unchecked, since only the plug-in knows its keys.
PluginSpec plugin(const toml::table& t, const std::string& context, const std::string& fallback,
                  const Names& skip = {}) {
  PluginSpec spec{fallback, Params(context)};
  for (auto&& [k, v] : t) {
    const std::string key(k.str());
    if (contains(skip, key)) continue;
    if (key == "type") {
      if (!v.is_string() || v.as_string()->get().empty())
        throw CaseError("'" + dotted(context, "type") +
                        "' must be a plug-in name (a non-empty string), got " + describe(v));
      spec.type = v.as_string()->get();
      continue;
    }
    auto value = plain_value(v);
    if (!value)
      throw CaseError("'" + dotted(context, key) +
                      "' must be a number, boolean, string or array of numbers, got " +
                      describe(v));
    spec.params.set(key, std::move(*value));
  }
  if (spec.type.empty()) throw CaseError("missing required key '" + dotted(context, "type") + "'");
  return spec;
}

Rect read_rect(const toml::table& t, const std::string& context) {
  Params p = fixed_section(t, context, {"x", "y"});
  auto pair = [&](const std::string& key, const char* names) {
    const auto v = p.numbers(key);
    if (v.size() != 2)
      throw CaseError("'" + p.qualified(key) + "' must be " + names + ", got " +
                      to_string(Params::Value(v)));
    if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !(v[1] > v[0]))
      throw CaseError("'" + p.qualified(key) + "' = " + to_string(Params::Value(v)) + " must be " +
                      names + " with the second > the first");
    return v;
  };
  const auto x = pair("x", "[x0, x1]");
  const auto y = pair("y", "[y0, y1]");
  p.check_all_used();
  return {x[0], x[1], y[0], y[1]};
}

void read_physics(const toml::table& t, Case& c) {
  Params p = fixed_section(t, "physics",
                           {"rho", "nu", "g", "gamma", "sound_speed_factor", "momentum_density",
                            "min_pressure_weight", "correction_matrix"});
  c.rho = p.number("rho", c.rho, 1, 1e5);
  c.nu = p.number("nu", c.nu, 0, 1);
  c.g = p.number("g", c.g, 0, 100);
  c.gamma = p.number("gamma", c.gamma, 1, 20);
  // method.md §3: below k_c = 5 the density error of weak compressibility exceeds ~4 %.
  c.sound_speed_factor = p.number("sound_speed_factor", c.sound_speed_factor, 5, 100);
  c.min_pressure_weight = p.number("min_pressure_weight", c.min_pressure_weight, 0, 1);
  c.momentum_density = p.text("momentum_density", c.momentum_density, {"local", "reference"});
  c.correction_matrix = p.flag("correction_matrix", c.correction_matrix);
  p.check_all_used();
}

void read_scene(const toml::table& t, Case& c) {
  Params p = fixed_section(t, "scene",
                           {"depth", "l0", "re_over_l0", "lattice", "start", "settle_time", "settle_damping",
                            "settle_courant", "settle_cache", "trim", "freeze", "keep"},
                           {"tank", "fluid", "wall"});
  c.depth = ranged(p, "depth", std::nullopt, 0, kBig, true, false);
  // At least four particles over the depth, or there is no interior at all.
  c.l0 = ranged(p, "l0", std::nullopt, 0, c.depth / 4, true, false);
  c.re_over_l0 = p.number("re_over_l0", c.re_over_l0, 2.0, 5.0);
  c.lattice = p.text("lattice", c.lattice, {"staggered", "square", "hexagonal"});
  c.start = p.text("start", c.start, {"hydrostatic", "lattice"});
  // "auto" is the default, said aloud.
  auto automatic = [&](const char* key) {
    if (!p.has(key) || !std::holds_alternative<std::string>(p.values().at(key))) return false;
    p.text(key, "auto", {"auto"});  // any other word is an error naming the key
    return true;
  };
  if (!automatic("settle_time")) c.settle_time = p.number("settle_time", c.settle_time, 0, 100);
  if (!automatic("settle_damping") && p.has("settle_damping"))
    c.settle_damping = ranged(p, "settle_damping", std::nullopt, 0, 100, true, false);
  c.settle_courant = ranged(p, "settle_courant", c.settle_courant, 0, 1, false, true);
  c.settle_cache = p.flag("settle_cache", c.settle_cache);
  c.trim = p.flag("trim", c.trim);
  c.freeze = p.flag("freeze", c.freeze);
  if (p.has("keep")) {
    c.keep = p.numbers("keep");
    if (c.keep.size() != 2 || !std::isfinite(c.keep[0]) || !std::isfinite(c.keep[1]) || !(c.keep[1] > c.keep[0]))
      throw CaseError("'scene.keep' = " + to_string(Params::Value(c.keep)) +
                      " must be [x0, x1] (m) with the second > the first");
  }
  p.check_all_used();

  const toml::table& tank = sub_table(t, "scene", "tank");
  if (t.contains("tank")) {
    Params q = fixed_section(tank, "scene.tank", {"x0", "length", "wall_height"});
    const double x0 = q.number("x0", 0.0, -kBig, kBig);
    const double length = ranged(q, "length", std::nullopt, 0, kBig, true, false);
    const double wall = ranged(q, "wall_height", 2 * c.depth, c.depth, kBig, true, false);
    q.check_all_used();
    c.add_tank(x0, length, wall);
  }
  const auto fluids = table_list(t, "scene", "fluid");
  for (std::size_t i = 0; i < fluids.size(); ++i)
    c.fluid.push_back(read_rect(*fluids[i], "scene.fluid." + std::to_string(i)));
  const auto walls = table_list(t, "scene", "wall");
  for (std::size_t i = 0; i < walls.size(); ++i)
    c.walls.push_back(read_rect(*walls[i], "scene.wall." + std::to_string(i)));
  if (c.fluid.empty())
    throw CaseError("the case has no water: add [scene.tank] or at least one [[scene.fluid]]");
}

void read_bodies(const toml::table& root, Case& c) {
  const auto bodies = table_list(root, "", "body");
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const std::string context = "body." + std::to_string(i);
    const toml::table& t = *bodies[i];
    Params p = fixed_section(t, context, {"x_center", "mode"}, {"shape", "motion"});
    BodySpec b;
    b.x_center = p.number("x_center", -kBig, kBig);
    b.mode = p.text("mode", "rigid", {"rigid", "deforming"});
    p.check_all_used();
    // Neither part has a sensible default: a body must say what it is and how it moves.
    for (const char* part : {"shape", "motion"})
      if (!t.contains(part))
        throw CaseError("missing required table '" + dotted(context, part) + "' ([body." + part +
                        "] with a type)");
    b.shape = plugin(sub_table(t, context, "shape"), context + ".shape", "");
    b.motion = plugin(sub_table(t, context, "motion"), context + ".motion", "");
    c.bodies.push_back(std::move(b));
  }
}

void read_numerics(const toml::table& root, Case& c) {
  if (root.contains("kernel")) c.kernel = plugin(sub_table(root, "", "kernel"), "kernel", c.kernel.type);
  if (root.contains("neighbours")) {
    const toml::table& t = sub_table(root, "", "neighbours");
    // The skin belongs to the solver (when to rebuild lists), not to the search.
    Params p("neighbours");
    if (const toml::node* s = t.get("skin")) {
      auto value = plain_value(*s);
      p.set("skin", value ? *value : Params::Value(describe(*s)));
    }
    c.skin_over_l0 = p.number("skin", c.skin_over_l0, 0, 2);
    c.neighbours = plugin(t, "neighbours", c.neighbours.type, {"skin"});
  }
  if (root.contains("boundary"))
    c.boundary = plugin(sub_table(root, "", "boundary"), "boundary", c.boundary.type);
  if (root.contains("free_surface"))
    c.free_surface = plugin(sub_table(root, "", "free_surface"), "free_surface", c.free_surface.type);
  if (root.contains("stabiliser")) {
    const std::string fallback =
        c.stabilisers.empty() ? "filtered_viscosity" : c.stabilisers.front().type;
    const toml::node* n = root.get("stabiliser");
    const auto tables = table_list(root, "", "stabiliser", true);
    c.stabilisers.clear();  // an empty array switches every stabiliser off
    // A single [stabiliser] keeps the plain context, so that error messages
    // name the same path an override would use.
    if (n->is_table()) {
      c.stabilisers.push_back(plugin(*tables[0], "stabiliser", fallback));
    } else {
      for (std::size_t i = 0; i < tables.size(); ++i)
        c.stabilisers.push_back(plugin(*tables[i], "stabiliser." + std::to_string(i), fallback));
    }
  }
}

void read_time(const toml::table& t, Case& c) {
  Params p = fixed_section(t, "time", {"end", "dt", "courant", "scheme", "output_interval", "gauge_interval",
                                             "checkpoint_interval", "checkpoint_wall_interval"});
  c.t_end = ranged(p, "end", std::nullopt, 0, kBig, true, false);
  c.dt = ranged(p, "dt", c.dt, 0, 1e-3, false, true);  // method.md §7: dt < 1e-3 s
  c.courant = ranged(p, "courant", c.courant, 0, 1, true, true);
  c.scheme = p.text("scheme", c.scheme, {"predictor_corrector", "symplectic"});
  c.output_interval = p.number("output_interval", c.output_interval, 0, kBig);
  c.gauge_interval = p.number("gauge_interval", c.gauge_interval, 0, kBig);
  c.checkpoint_interval = p.number("checkpoint_interval", c.checkpoint_interval, 0, kBig);
  c.checkpoint_wall_interval = p.number("checkpoint_wall_interval", c.checkpoint_wall_interval, 0, 1e6);
  p.check_all_used();
}

void read_monitor(const toml::table& t, Case& c) {
  Params p = fixed_section(t, "monitor", {"max_compression", "min_pair_distance"});
  c.monitor.max_compression = ranged(p, "max_compression", c.monitor.max_compression, 0, 10, true, false);
  c.monitor.min_pair_distance = ranged(p, "min_pair_distance", c.monitor.min_pair_distance, 0, 1, false, true);
  p.check_all_used();
}

void read_output(const toml::table& t, Case& c) {
  fixed_section(t, "output", {}, {"fields"}).check_all_used();
  const toml::node* n = t.get("fields");
  if (!n) return;
  const toml::array* a = n->as_array();
  bool ok = a != nullptr;
  if (a)
    for (const auto& e : *a) ok = ok && e.is_string();
  if (!ok) throw CaseError("'output.fields' must be an array of strings, got " + describe(*n));
  const auto& known = output_fields();
  c.fields.clear();
  for (const auto& e : *a) {
    const std::string f = e.as_string()->get();
    if (!contains(known, f))
      throw CaseError("unknown output field '" + f + "' in 'output.fields' (known: " + join(known) +
                      ")");
    if (!contains(c.fields, f)) c.fields.push_back(f);
  }
}

void read_gauges(const toml::table& root, Case& c) {
  const auto gauges = table_list(root, "", "gauge");
  for (std::size_t i = 0; i < gauges.size(); ++i) {
    Params p = fixed_section(*gauges[i], "gauge." + std::to_string(i), {"name", "x", "rule"});
    GaugeSpec g;
    g.name = p.text("name", "g" + std::to_string(i));
    g.x = p.number("x", -kBig, kBig);
    g.rule = p.text("rule", g.rule, gauge_rules);
    p.check_all_used();
    if (g.name.empty()) throw CaseError("'" + p.qualified("name") + "' must not be empty");
    for (const auto& other : c.gauges)
      if (other.name == g.name)  // names head the columns of gauges.csv
        throw CaseError("'" + p.qualified("name") + "' = \"" + g.name + "\" is used twice");
    // A gauge outside the water: the solver's check_scene (scene.cpp).
    c.gauges.push_back(std::move(g));
  }
}

Case build_case(const toml::table& root, const std::string& default_name) {
  Case c;
  Params top = fixed_section(root, "", {"name"},
                             {"physics", "scene", "body", "kernel", "neighbours", "boundary",
                              "free_surface", "stabiliser", "time", "output", "monitor", "gauge"});
  c.name = top.text("name", default_name.empty() ? c.name : default_name);
  top.check_all_used();
  if (c.name.empty()) throw CaseError("'name' must not be empty");

  read_physics(sub_table(root, "", "physics"), c);
  read_scene(sub_table(root, "", "scene"), c);
  read_bodies(root, c);
  read_numerics(root, c);
  read_time(sub_table(root, "", "time"), c);
  read_output(sub_table(root, "", "output"), c);
  read_monitor(sub_table(root, "", "monitor"), c);
  read_gauges(root, c);  // after the scene: gauges are checked against the water
  return c;
}

bool is_index(const std::string& s) {
  return !s.empty() && s.size() < 10 && std::all_of(s.begin(), s.end(), [](char ch) {
    return ch >= '0' && ch <= '9';
  });
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

void apply_override(toml::table& root, const std::string& text) {
  auto fail = [&](const std::string& why) {
    throw CaseError("override '" + text + "': " + why);
  };
  const auto eq = text.find('=');
  if (eq == std::string::npos) fail("expected dotted.key=value");
  const std::string path = trim(text.substr(0, eq));
  const std::string value_text = trim(text.substr(eq + 1));

  std::vector<std::string> parts;
  for (std::size_t start = 0;;) {
    const auto dot = path.find('.', start);
    parts.push_back(path.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  for (const auto& part : parts)
    if (part.empty()) fail("empty component in the key '" + path + "'");

  // TOML first, so that 0.7, true, [1, 2] and "quoted" keep their types; a bare
  // word such as `lattice` is not valid TOML and is meant as a string.
  toml::table holder;
  try {
    holder = toml::parse("v = " + value_text, std::string_view{"override"});
    if (holder.size() != 1 || !holder.contains("v")) throw std::runtime_error("not one value");
  } catch (const std::exception&) {
    holder = toml::table{};
    holder.insert("v", value_text);
  }
  toml::node& value = *holder.get("v");

  toml::node* cur = &root;
  std::string walked;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const std::string& part = parts[i];
    const bool last = i + 1 == parts.size();
    const std::string here = walked.empty() ? "the case" : "'" + walked + "'";
    if (toml::table* t = cur->as_table()) {
      if (last) {
        t->insert_or_assign(part, std::move(value));
        return;
      }
      toml::node* next = t->get(part);
      if (!next) {
        if (is_index(part))
          fail(here + " is a single table, not an array of tables: there is no entry " + part);
        if (is_index(parts[i + 1]))
          fail("'" + dotted(walked, part) + "' does not exist, so index " + parts[i + 1] +
               " is out of range");
        t->insert(part, toml::table{});  // "time.end=1" works without a [time]
        next = t->get(part);
      }
      cur = next;
    } else if (toml::array* a = cur->as_array()) {
      if (!is_index(part)) fail(here + " is an array: '" + part + "' must be an index");
      const std::size_t k = std::stoul(part);
      if (k >= a->size())
        fail("index " + part + " is out of range: " + here + " has " + std::to_string(a->size()) +
             (a->size() == 1 ? " entry" : " entries"));
      if (last) {
        a->replace(a->cbegin() + static_cast<std::ptrdiff_t>(k), std::move(value));
        return;
      }
      cur = a->get(k);
    } else {
      fail(here + " is " + describe(*cur) + ", not a table: it has no key '" + part + "'");
    }
    walked = dotted(walked, part);
  }
}

Case parse_impl(const std::string& text, const std::vector<std::string>& overrides,
                const std::string& source, const std::string& default_name) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    const auto& where = e.source();
    throw CaseError((where.path ? *where.path : source) + ":" + std::to_string(where.begin.line) +
                    ":" + std::to_string(where.begin.column) +
                    ": TOML syntax error: " + std::string(e.description()));
  }
  for (const auto& o : overrides) apply_override(root, o);
  try {
    return build_case(root, default_name);
  } catch (const CaseError& e) {
    // Name the file: the CLI may load several cases.
    throw CaseError(source + ": " + e.what());
  }
}

}  // namespace

Case parse_case(const std::string& toml_text, const std::vector<std::string>& overrides,
                const std::string& source) {
  return parse_impl(toml_text, overrides, source, std::filesystem::path(source).stem().string());
}

Case load_case(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec))
    throw CaseError("case file '" + file.string() + "' does not exist");
  if (std::filesystem::is_directory(file, ec))
    throw CaseError("case file '" + file.string() + "' is a directory");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw CaseError("cannot open case file '" + file.string() + "'");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw CaseError("cannot read case file '" + file.string() + "'");
  Case c = parse_impl(text.str(), overrides, file.string(), file.stem().string());
  c.base_dir = file.parent_path().empty() ? "." : file.parent_path().string();
  return c;
}

}  // namespace mpe
