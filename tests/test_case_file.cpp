// TOML case files: values, defaults, overrides and the error messages.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <variant>
#include <vector>

#include "mpe/case_file.hpp"
#include "mpe/error.hpp"

using Catch::Matchers::Contains;
using mpe::CaseError;
using mpe::parse_case;

namespace {

const char* full_case = R"(
name = "full"
[physics]
rho = 998.0
nu = 1.1e-6
g = 9.8
gamma = 7
sound_speed_factor = 10
[scene]
depth = 0.04
l0 = 0.002
re_over_l0 = 4.0
start = "lattice"
settle_time = 0.5
trim = false
keep = [0.1, 0.4]
[scene.tank]
x0 = 0.0
length = 0.5
wall_height = 0.08
[[scene.fluid]]
x = [1.0, 1.5]
y = [0.0, 0.02]
[[scene.wall]]
x = [0.2, 0.3]
y = [0, 0.01]
[[body]]
x_center = 0.25
[body.shape]
type = "semi_ellipse"
length = 0.049
height = 0.0065
[body.motion]
type = "instantaneous"
speed = 0.633
[[body]]
x_center = 1.2
[body.shape]
type = "gaussian"
amplitude = 0.01
beta = 7.3
[body.motion]
type = "oscillating"
amplitude = 0.05
period = 1
[kernel]
type = "wendland"
[neighbours]
type = "cell_list"
skin = 0.3
bucket = 8
[boundary]
type = "extrapolated"
layers = [2, 3]
[free_surface]
threshold = 0.95
[[stabiliser]]
type = "artificial_viscosity"
alpha = 0.02
all_pairs = true
[[stabiliser]]
type = "shifting"
[time]
end = 1.5
dt = 2e-4
courant = 0.25
scheme = "symplectic"
output_interval = 0.1
gauge_interval = 0.01
[output]
fields = ["pressure", "kind"]
[[gauge]]
name = "a"
x = 0.1
[[gauge]]
x = 1.2
rule = "top"
)";

// The smallest valid case: what the defaults are checked against.
const char* minimal_case = R"(
[scene]
depth = 0.04
l0 = 0.002
[scene.tank]
length = 0.5
[time]
end = 1.0
)";

// Tables go after the minimal case; top-level keys must come before its first table.
std::string with(const std::string& tables) { return std::string(minimal_case) + tables; }
std::string top(const std::string& keys) { return keys + minimal_case; }

}  // namespace

TEST_CASE("case file: a full case gives the expected values", "[case]") {
  const mpe::Case c = parse_case(full_case);
  CHECK(c.name == "full");
  CHECK(c.rho == 998.0);
  CHECK(c.nu == 1.1e-6);
  CHECK(c.g == 9.8);
  CHECK(c.gamma == 7.0);
  CHECK(c.sound_speed_factor == 10.0);
  CHECK(c.depth == 0.04);
  CHECK(c.l0 == 0.002);
  CHECK(c.re_over_l0 == 4.0);
  CHECK(c.start == "lattice");
  CHECK(c.settle_time == 0.5);
  CHECK_FALSE(c.trim);
  CHECK(c.keep == std::vector<double>{0.1, 0.4});

  // The tank gives three walls and one water rectangle, then the extras follow.
  REQUIRE(c.fluid.size() == 2);
  CHECK(c.fluid[0].x0 == 0.0);
  CHECK(c.fluid[0].x1 == 0.5);
  CHECK(c.fluid[0].y0 == 0.0);
  CHECK(c.fluid[0].y1 == 0.04);
  CHECK(c.fluid[1].x0 == 1.0);
  CHECK(c.fluid[1].y1 == 0.02);
  REQUIRE(c.walls.size() == 4);
  const double T = 8 * 0.002;
  CHECK(c.walls[0].x0 == Approx(-T));
  CHECK(c.walls[0].x1 == Approx(0.5 + T));
  CHECK(c.walls[0].y0 == Approx(-T));
  CHECK(c.walls[0].y1 == 0.0);
  CHECK(c.walls[1].x1 == 0.0);
  CHECK(c.walls[1].y1 == 0.08);
  CHECK(c.walls[2].x0 == 0.5);
  CHECK(c.walls[2].x1 == Approx(0.5 + T));
  CHECK(c.walls[3].x0 == 0.2);
  CHECK(c.walls[3].y1 == 0.01);

  REQUIRE(c.bodies.size() == 2);
  CHECK(c.bodies[0].x_center == 0.25);
  CHECK(c.bodies[0].shape.type == "semi_ellipse");
  CHECK(c.bodies[0].shape.params.context() == "body.0.shape");
  CHECK(std::get<double>(c.bodies[0].shape.params.values().at("length")) == 0.049);
  CHECK(c.bodies[0].motion.type == "instantaneous");
  CHECK(c.bodies[0].motion.params.context() == "body.0.motion");
  CHECK(std::get<double>(c.bodies[0].motion.params.values().at("speed")) == 0.633);
  CHECK_FALSE(c.bodies[0].motion.params.has("type"));
  CHECK(c.bodies[1].motion.type == "oscillating");
  CHECK(c.bodies[1].motion.params.context() == "body.1.motion");
  // TOML integers arrive as doubles.
  CHECK(std::get<double>(c.bodies[1].motion.params.values().at("period")) == 1.0);

  CHECK(c.kernel.type == "wendland");
  CHECK(c.kernel.params.context() == "kernel");
  CHECK(c.neighbours.type == "cell_list");
  CHECK(c.skin_over_l0 == 0.3);
  CHECK_FALSE(c.neighbours.params.has("skin"));  // the solver's, not the plug-in's
  CHECK(std::get<double>(c.neighbours.params.values().at("bucket")) == 8.0);
  CHECK(c.boundary.type == "extrapolated");
  CHECK(std::get<std::vector<double>>(c.boundary.params.values().at("layers")) ==
        std::vector<double>{2, 3});
  CHECK(c.free_surface.type == "two_criterion");  // type defaults when the table has none
  CHECK(std::get<double>(c.free_surface.params.values().at("threshold")) == 0.95);
  REQUIRE(c.stabilisers.size() == 2);
  CHECK(c.stabilisers[0].type == "artificial_viscosity");
  CHECK(c.stabilisers[0].params.context() == "stabiliser.0");
  CHECK(std::get<bool>(c.stabilisers[0].params.values().at("all_pairs")));
  CHECK(c.stabilisers[1].type == "shifting");
  CHECK(c.stabilisers[1].params.context() == "stabiliser.1");

  CHECK(c.t_end == 1.5);
  CHECK(c.dt == 2e-4);
  CHECK(c.courant == 0.25);
  CHECK(c.scheme == "symplectic");
  CHECK(c.output_interval == 0.1);
  CHECK(c.gauge_interval == 0.01);
  CHECK(c.fields == std::vector<std::string>{"pressure", "kind"});
  REQUIRE(c.gauges.size() == 2);
  CHECK(c.gauges[0].name == "a");
  CHECK(c.gauges[0].x == 0.1);
  CHECK(c.gauges[1].name == "g1");
  CHECK(c.gauges[1].x == 1.2);
  CHECK(c.gauges[0].rule == "volume");
  CHECK(c.gauges[1].rule == "top");
}

TEST_CASE("case file: defaults are filled", "[case]") {
  const mpe::Case c = parse_case(minimal_case, {}, "some/dir/my_case.toml");
  const mpe::Case d;
  CHECK(c.name == "my_case");  // the stem of the source
  CHECK(c.rho == d.rho);
  CHECK(c.nu == d.nu);
  CHECK(c.g == d.g);
  CHECK(c.gamma == d.gamma);
  CHECK(c.sound_speed_factor == d.sound_speed_factor);
  CHECK(c.re_over_l0 == 3.1);
  CHECK(c.start == "hydrostatic");
  CHECK(c.settle_time < 0);  // auto: 20 sqrt(h / g)
  CHECK(c.trim);
  CHECK(c.keep.empty());
  CHECK(c.lattice == "staggered");
  REQUIRE(c.walls.size() == 3);
  CHECK(c.walls[1].y1 == Approx(0.08));  // wall_height defaults to 2 depth
  CHECK(c.walls[1].x1 == 0.0);           // x0 defaults to 0
  CHECK(c.bodies.empty());
  CHECK(c.kernel.type == "third_order");
  CHECK(c.neighbours.type == "kdtree");
  CHECK(c.skin_over_l0 == 0.4);
  CHECK(c.boundary.type == "extrapolated");
  CHECK(c.free_surface.type == "two_criterion");
  REQUIRE(c.stabilisers.size() == 3);
  CHECK(c.stabilisers[0].type == "filtered_viscosity");
  CHECK(c.stabilisers[1].type == "artificial_viscosity");
  CHECK(std::get<double>(c.stabilisers[1].params.values().at("alpha")) == 0.02);
  CHECK(c.stabilisers[2].type == "pair_repulsion");
  CHECK(std::get<std::string>(c.stabilisers[2].params.values().at("response")) == "inelastic");
  CHECK(c.dt == 0.0);
  CHECK(c.courant == 0.3);
  CHECK(c.scheme == "predictor_corrector");
  CHECK(c.output_interval == 0.05);
  CHECK(c.gauge_interval == 0.0);
  CHECK(c.fields == d.fields);
  CHECK(c.gauges.empty());
  CHECK(parse_case(minimal_case).name == "case");
}

TEST_CASE("case file: a single [stabiliser] table and an empty list", "[case]") {
  auto c = parse_case(with("[stabiliser]\ncoefficient = 0.03\n"));
  REQUIRE(c.stabilisers.size() == 1);
  CHECK(c.stabilisers[0].type == "filtered_viscosity");  // the default's type
  CHECK(c.stabilisers[0].params.context() == "stabiliser");
  CHECK(std::get<double>(c.stabilisers[0].params.values().at("coefficient")) == 0.03);
  CHECK(parse_case(top("stabiliser = []\n")).stabilisers.empty());
}

TEST_CASE("case file: overrides", "[case]") {
  const std::string text = full_case;
  SECTION("a number") {
    auto c = parse_case(text, {"time.end=2.5", "physics.rho = 1025"});
    CHECK(c.t_end == 2.5);
    CHECK(c.rho == 1025.0);
  }
  SECTION("a bare word and a quoted string") {
    auto c = parse_case(text, {"scene.start=hydrostatic", "gauge.0.name=\"up\""});
    CHECK(c.start == "hydrostatic");
    CHECK(c.gauges[0].name == "up");
  }
  SECTION("array indices into bodies and gauges") {
    auto c = parse_case(text, {"body.0.motion.speed=0.7", "body.1.x_center=1.3", "gauge.1.x=1.4"});
    CHECK(std::get<double>(c.bodies[0].motion.params.values().at("speed")) == 0.7);
    CHECK(c.bodies[1].x_center == 1.3);
    CHECK(c.gauges[1].x == 1.4);
  }
  SECTION("creating keys and tables") {
    auto c = parse_case(minimal_case, {"time.dt=1e-4", "kernel.type=classic", "stabiliser.coefficient=0.05",
                                       "output.fields=[\"velocity\"]"});
    CHECK(c.dt == 1e-4);
    CHECK(c.kernel.type == "classic");
    CHECK(std::get<double>(c.stabilisers.at(0).params.values().at("coefficient")) == 0.05);
    CHECK(c.fields == std::vector<std::string>{"velocity"});
  }
  SECTION("an element of an array of values") {
    auto c = parse_case(text, {"scene.fluid.0.x.1=1.6"});
    CHECK(c.fluid[1].x1 == 1.6);
  }
  SECTION("overrides are validated like the file") {
    REQUIRE_THROWS_WITH(parse_case(text, {"time.end=-1"}), Contains("time.end") && Contains("(0, 10000]"));
    REQUIRE_THROWS_WITH(parse_case(text, {"physics.nuu=1"}), Contains("unknown key 'physics.nuu'"));
    REQUIRE_THROWS_WITH(parse_case(text, {"time.scheme=\"verlet\""}),
                        Contains("time.scheme") && Contains("predictor_corrector") && Contains("symplectic"));
    REQUIRE_THROWS_WITH(parse_case(text, {"time.checkpoint_interval=-1"}),
                        Contains("time.checkpoint_interval") && Contains("[0, 10000]"));
    REQUIRE_THROWS_WITH(parse_case(text, {"time.checkpoint_wall_interval=\"often\""}),
                        Contains("time.checkpoint_wall_interval"));
  }
  SECTION("checkpoint intervals") {
    CHECK(parse_case(text).checkpoint_wall_interval == 600);  // a long run checkpoints by default
    auto c = parse_case(text, {"time.checkpoint_interval=0.5", "time.checkpoint_wall_interval=0"});
    CHECK(c.checkpoint_interval == 0.5);
    CHECK(c.checkpoint_wall_interval == 0);
  }
}

TEST_CASE("case file: errors name the key and the accepted range", "[case]") {
  SECTION("unknown top-level section") {
    REQUIRE_THROWS_AS(parse_case(with("[phisics]\nrho = 1000\n")), CaseError);
    REQUIRE_THROWS_WITH(parse_case(with("[phisics]\nrho = 1000\n")),
                        Contains("unknown key 'phisics'") && Contains("physics"));
  }
  SECTION("unknown key inside physics") {
    REQUIRE_THROWS_WITH(parse_case(with("[physics]\nnuu = 1e-6\n")),
                        Contains("unknown key 'physics.nuu'") && Contains("accepted: rho, nu, g"));
  }
  SECTION("unknown keys deeper down") {
    REQUIRE_THROWS_WITH(parse_case(with("[[gauge]]\nx = 0.1\nnmae = \"a\"\n")),
                        Contains("unknown key 'gauge.0.nmae'"));
    REQUIRE_THROWS_WITH(parse_case(minimal_case, {"time.ends=1"}),
                        Contains("unknown key 'time.ends'") && Contains("accepted: end, dt"));
    REQUIRE_THROWS_WITH(parse_case(std::string(minimal_case) + "[[body]]\nx_center = 0.2\nxcenter = 1\n"),
                        Contains("unknown key 'body.0.xcenter'"));
  }
  SECTION("out-of-range values") {
    REQUIRE_THROWS_WITH(parse_case(with("[physics]\nsound_speed_factor = 2\n")),
                        Contains("physics.sound_speed_factor") && Contains("2") &&
                            Contains("[5, 100]"));
    REQUIRE_THROWS_WITH(parse_case(minimal_case, {"physics.min_pressure_weight=1.5"}),
                        Contains("physics.min_pressure_weight") && Contains("1.5") && Contains("[0, 1]"));
    REQUIRE_THROWS_WITH(parse_case(minimal_case, {"scene.l0=0.02"}),
                        Contains("scene.l0") && Contains("(0, 0.01]"));
    REQUIRE_THROWS_WITH(parse_case(minimal_case, {"time.dt=1e-3"}),
                        Contains("time.dt") && Contains("[0, 0.001)"));
    REQUIRE_THROWS_WITH(parse_case(minimal_case, {"scene.tank.wall_height=0.04"}),
                        Contains("scene.tank.wall_height") && Contains("(0.04, 10000]"));
    REQUIRE_THROWS_WITH(parse_case(minimal_case, {"time.output_interval=-0.1"}),
                        Contains("time.output_interval"));
    REQUIRE_THROWS_WITH(parse_case(minimal_case, {"scene.re_over_l0=6"}),
                        Contains("scene.re_over_l0") && Contains("[2, 5]"));
    REQUIRE_THROWS_WITH(parse_case(minimal_case, {"scene.keep=[0.3, 0.1]"}),
                        Contains("scene.keep") && Contains("[x0, x1]"));
    REQUIRE_THROWS_WITH(parse_case(minimal_case, {"scene.keep=[0.3]"}), Contains("scene.keep"));
  }
  SECTION("wrong types") {
    REQUIRE_THROWS_WITH(parse_case(minimal_case, {"scene.depth=\"deep\""}),
                        Contains("'scene.depth' must be a number") && Contains("deep"));
    REQUIRE_THROWS_WITH(parse_case(minimal_case, {"scene.start=3"}),
                        Contains("'scene.start' must be a string"));
    REQUIRE_THROWS_WITH(parse_case(with("[kernel]\ntype = 3\n")), Contains("'kernel.type'"));
    REQUIRE_THROWS_WITH(parse_case(with("[[gauge]]\nx = {a = 1}\n")), Contains("'gauge.0.x'"));
    REQUIRE_THROWS_WITH(parse_case(with("[[gauge]]\nx = 0.1\nrule = \"mass\"\n")),
                        Contains("gauge.0.rule") && Contains("volume") && Contains("top"));
    REQUIRE_THROWS_WITH(parse_case(top("physics = 3\n")), Contains("'physics'"));
    REQUIRE_THROWS_WITH(parse_case(with("[gauge]\nx = 0.1\n")),
                        Contains("'gauge' must be an array of tables"));
  }
  SECTION("bad start and rectangles") {
    REQUIRE_THROWS_WITH(parse_case(minimal_case, {"scene.start=settled"}),
                        Contains("scene.start") && Contains("hydrostatic, lattice"));
    REQUIRE_THROWS_WITH(parse_case(with("[[scene.fluid]]\nx = [1.0, 0.5]\ny = [0, 0.04]\n")),
                        Contains("scene.fluid.0.x"));
    REQUIRE_THROWS_WITH(parse_case(with("[[scene.wall]]\nx = [1.0, 1.5]\ny = [0, 0.04, 1]\n")),
                        Contains("scene.wall.0.y"));
  }
  SECTION("missing required keys") {
    const char* no_depth = "[scene]\nl0 = 0.002\n[scene.tank]\nlength = 0.5\n[time]\nend = 1\n";
    REQUIRE_THROWS_WITH(parse_case(no_depth), Contains("missing required key 'scene.depth'"));
    REQUIRE_THROWS_WITH(parse_case("[scene]\ndepth = 0.04\nl0 = 0.002\n[scene.tank]\nlength = 0.5\n"),
                        Contains("'time.end'"));
    REQUIRE_THROWS_WITH(parse_case(with("[[body]]\nx_center = 0.2\n[body.shape]\ntype = \"gaussian\"\n")),
                        Contains("body.0.motion"));
    REQUIRE_THROWS_WITH(parse_case(with("[[body]]\nx_center = 0.2\n[body.shape]\nlength = 1\n"
                                        "[body.motion]\ntype = \"instantaneous\"\n")),
                        Contains("body.0.shape.type"));
    REQUIRE_THROWS_WITH(parse_case("[scene]\ndepth = 0.04\nl0 = 0.002\n[time]\nend = 1\n"),
                        Contains("no water"));
  }
  SECTION("bad override paths") {
    const std::string text = full_case;
    REQUIRE_THROWS_WITH(parse_case(text, {"body.5.x_center=1"}),
                        Contains("body.5.x_center=1") && Contains("out of range"));
    REQUIRE_THROWS_WITH(parse_case(text, {"gauge.x=1"}), Contains("gauge.x=1"));
    REQUIRE_THROWS_WITH(parse_case(text, {"time.end.value=1"}),
                        Contains("time.end.value=1") && Contains("not a table"));
    REQUIRE_THROWS_WITH(parse_case(minimal_case, {"body.0.x_center=1"}), Contains("body.0.x_center=1"));
    REQUIRE_THROWS_WITH(parse_case(minimal_case, {"time.end"}), Contains("dotted.key=value"));
    REQUIRE_THROWS_WITH(parse_case(minimal_case, {"time..end=1"}), Contains("empty component"));
  }
  SECTION("bad output field") {
    REQUIRE_THROWS_WITH(parse_case(with("[output]\nfields = [\"velocity\", \"vorticity\"]\n")),
                        Contains("vorticity") && Contains("known: velocity"));
    REQUIRE_THROWS_WITH(parse_case(with("[output]\nfields = [1]\n")),
                        Contains("'output.fields' must be an array of strings"));
  }
  SECTION("TOML syntax error") {
    REQUIRE_THROWS_AS(parse_case("[scene]\ndepth = 0.04\nl0 = = 2\n", {}, "bad.toml"), CaseError);
    REQUIRE_THROWS_WITH(parse_case("[scene]\ndepth = 0.04\nl0 = = 2\n", {}, "bad.toml"),
                        Contains("bad.toml:3:") && Contains("TOML syntax error"));
  }
  SECTION("missing file") {
    REQUIRE_THROWS_WITH(mpe::load_case("/nonexistent/dir/nothing.toml"),
                        Contains("/nonexistent/dir/nothing.toml"));
    REQUIRE_THROWS_AS(mpe::load_case(MPE_SOURCE_DIR "/cases"), CaseError);
  }
}

TEST_CASE("case file: load_case uses the file stem and applies overrides", "[case]") {
  const auto dir = std::filesystem::temp_directory_path() / "mpe_test_case_file";
  std::filesystem::create_directories(dir);
  const auto file = dir / "stem_name.toml";
  std::ofstream(file) << minimal_case;
  const auto c = mpe::load_case(file, {"time.end=0.25"});
  CHECK(c.name == "stem_name");
  CHECK(c.t_end == 0.25);
  std::filesystem::remove_all(dir);
}

TEST_CASE("case file: every file in cases/ parses", "[case]") {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(MPE_SOURCE_DIR "/cases")) {
    if (entry.path().extension() != ".toml") continue;
    INFO(entry.path().string());
    mpe::Case c;
    REQUIRE_NOTHROW(c = mpe::load_case(entry.path()));
    CHECK(c.name == entry.path().stem().string());
    CHECK_FALSE(c.fluid.empty());
    CHECK(c.t_end > 0);
    ++count;
  }
  CHECK(count >= 10);
}
