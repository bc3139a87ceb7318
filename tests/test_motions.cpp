// Seabed motions against their formulas, and bed shapes with their layers.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "mpe/bed_shape.hpp"
#include "mpe/registry.hpp"
#include "mpe/seabed_motion.hpp"

using namespace mpe;

namespace {
std::unique_ptr<SeabedMotion> motion(const std::string& type, Params p, PluginContext c = {}) {
  return Registry<SeabedMotion>::instance().create(type, p, c);
}
std::unique_ptr<BedShape> shape(const std::string& type, Params p, double l0 = 0.002) {
  PluginContext c;
  c.l0 = l0;
  return Registry<BedShape>::instance().create(type, p, c);
}
// u = dX/dt and a = du/dt by central differences, away from kinks.
void check_derivatives(const SeabedMotion& m, double t) {
  const double h = 1e-6;
  CHECK(m.velocity(t) == Approx((m.displacement(t + h) - m.displacement(t - h)) / (2 * h)).margin(1e-6));
  CHECK(m.acceleration(t) == Approx((m.velocity(t + h) - m.velocity(t - h)) / (2 * h)).margin(1e-4));
}
}  // namespace

TEST_CASE("instantaneous motion: u = U H(t), optional stop", "[motion]") {
  auto m = motion("instantaneous", Params("m").set("speed", 0.6327));
  CHECK(m->displacement(-1) == 0.0);
  CHECK(m->velocity(0.0) == 0.0);
  CHECK(m->velocity(1e-9) == 0.6327);
  CHECK(m->displacement(2.0) == Approx(1.2654));
  CHECK(m->peak_speed() == 0.6327);
  auto s = motion("instantaneous", Params("m").set("speed", 0.5).set("distance", 1.0));
  CHECK(s->displacement(1.0) == Approx(0.5));
  CHECK(s->displacement(3.0) == Approx(1.0));
  CHECK(s->velocity(3.0) == 0.0);
}

TEST_CASE("translating motion: ramp, cruise and braking stop", "[motion]") {
  const double U = 1.0, a = 4.0;
  auto m = motion("translating", Params("m").set("speed", U).set("acceleration", a));
  CHECK(m->velocity(0.1) == Approx(0.4));
  CHECK(m->displacement(0.1) == Approx(0.5 * a * 0.01));
  CHECK(m->velocity(1.0) == Approx(U));
  CHECK(m->displacement(1.0) == Approx(U * U / (2 * a) + U * (1.0 - U / a)));
  CHECK(m->acceleration(0.1) == a);
  CHECK(m->acceleration(1.0) == 0.0);
  for (double t : {0.1, 0.2, 0.7, 3.0}) check_derivatives(*m, t);
  // Stops after 2 m: brakes at -a and rests at exactly 2 m.
  auto s = motion("translating", Params("m").set("speed", U).set("acceleration", a).set("distance", 2.0));
  CHECK(s->displacement(100.0) == Approx(2.0));
  CHECK(s->velocity(100.0) == 0.0);
  const double t_stop = 2.0 / U + U / a;  // cruise time + ramp time
  CHECK(s->velocity(t_stop - 0.1) == Approx(a * 0.1));
  for (double t : {0.1, 1.0, t_stop - 0.1}) check_derivatives(*s, t);
  // Too short to reach U: triangular profile, peak sqrt(a d).
  auto tri = motion("translating", Params("m").set("speed", U).set("acceleration", a).set("distance", 0.1));
  CHECK(tri->peak_speed() == Approx(std::sqrt(0.4)));
  CHECK(tri->displacement(10.0) == Approx(0.1));
  // Negative speed moves to -x.
  auto back = motion("translating", Params("m").set("speed", -U).set("acceleration", a));
  CHECK(back->displacement(1.0) == Approx(-m->displacement(1.0)));
}

TEST_CASE("oscillating motion: X0 [sin(omega t + phi) - sin phi]", "[motion]") {
  const double X0 = 0.05, T = 1.0, w = 2 * std::numbers::pi / T, phi = 0.3;
  auto m = motion("oscillating", Params("m").set("amplitude", X0).set("period", T).set("phase", phi));
  for (double t : {0.1, 0.37, 0.8, 2.2}) {
    CHECK(m->displacement(t) == Approx(X0 * (std::sin(w * t + phi) - std::sin(phi))));
    CHECK(m->velocity(t) == Approx(X0 * w * std::cos(w * t + phi)));
    CHECK(m->acceleration(t) == Approx(-X0 * w * w * std::sin(w * t + phi)));
    check_derivatives(*m, t);
  }
  CHECK(m->peak_speed() == Approx(X0 * w));
  auto o = motion("oscillating", Params("m").set("amplitude", X0).set("omega", w));
  CHECK(o->displacement(0.25) == Approx(X0));
  REQUIRE_THROWS_WITH(motion("oscillating", Params("body.0.motion").set("amplitude", X0)),
                      Catch::Contains("exactly one of 'period' and 'omega'"));
}

TEST_CASE("tabulated motion interpolates a recorded history", "[motion]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "mpe_test_tabulated";
  fs::create_directories(dir);
  {
    // A smooth co-seismic-like ramp X = D (1 - cos(pi t / T)) / 2 for t <= T, in ms and cm.
    std::ofstream f(dir / "history.csv");
    f << "t_ms,X_cm\n";
    for (int i = 0; i <= 200; ++i) {
      const double t = 0.01 * i;
      const double x = t < 1.0 ? 5.0 * (1 - std::cos(std::numbers::pi * t)) / 2 : 5.0;
      f << t * 1000 << "," << x << "\n";
    }
  }
  PluginContext c;
  c.base_dir = dir.string();
  auto m = motion("tabulated", Params("m").set("file", std::string("history.csv")).set("time_scale", 1e-3).set("scale", 0.01), c);
  for (double t : {0.123, 0.5, 0.77}) {
    CHECK(m->displacement(t) == Approx(0.05 * (1 - std::cos(std::numbers::pi * t)) / 2).margin(2e-6));
    CHECK(m->velocity(t) == Approx(0.05 * std::numbers::pi / 2 * std::sin(std::numbers::pi * t)).margin(2e-4));
  }
  CHECK(m->displacement(5.0) == Approx(0.05));
  CHECK(m->velocity(5.0) == 0.0);
  CHECK(m->peak_speed() == Approx(0.05 * std::numbers::pi / 2).epsilon(0.01));
  const auto knots = m->breaks();  // every row after the first, from the first row's time
  REQUIRE(knots.size() == 200);
  CHECK(knots.front() == Approx(0.01));
  CHECK(knots.back() == Approx(2.0));
  {
    std::ofstream f(dir / "bad.csv");
    f << "0 0\n1 1\n0.5 2\n";
  }
  REQUIRE_THROWS_WITH(motion("tabulated", Params("m").set("file", std::string("bad.csv")), c),
                      Catch::Contains("times must increase"));
  REQUIRE_THROWS_WITH(motion("tabulated", Params("m").set("file", std::string("none.csv")), c),
                      Catch::Contains("cannot read"));
}

TEST_CASE("breaks: where u jumps or kinks, and nowhere else", "[motion]") {
  // Across each break u or a jumps; between breaks the central differences hold.
  const double U = 1.0, a = 4.0, e = 1e-7;
  auto jumps = [&](const SeabedMotion& m, double t) {
    return std::abs(m.velocity(t + e) - m.velocity(t - e)) > 1e-3 ||
           std::abs(m.acceleration(t + e) - m.acceleration(t - e)) > 1e-3;
  };
  auto ramp = motion("translating", Params("m").set("speed", U).set("acceleration", a));
  CHECK(ramp->breaks() == std::vector<double>{U / a});
  auto stop = motion("translating", Params("m").set("speed", U).set("acceleration", a).set("distance", 2.0));
  const auto b = stop->breaks();
  REQUIRE(b.size() == 3);
  CHECK(b[0] == Approx(U / a));
  CHECK(b[1] == Approx(2.0 / U));
  CHECK(b[2] == Approx(2.0 / U + U / a));
  for (double t : b) CHECK(jumps(*stop, t));
  for (double t : {0.5 * b[0], 0.5 * (b[0] + b[1]), 0.5 * (b[1] + b[2])}) {
    CHECK_FALSE(jumps(*stop, t));
    check_derivatives(*stop, t);
  }
  auto inst = motion("instantaneous", Params("m").set("speed", -0.5).set("distance", 1.0));
  CHECK(inst->breaks() == std::vector<double>{2.0});
  CHECK(jumps(*inst, 2.0));
  CHECK(motion("instantaneous", Params("m").set("speed", 0.5))->breaks().empty());
  CHECK(motion("oscillating", Params("m").set("amplitude", 0.05).set("period", 1.0))->breaks().empty());
}

TEST_CASE("bed shapes: heights and body-fitted layers", "[shape]") {
  const double l0 = 0.002;
  auto e = shape("semi_ellipse", Params("s").set("length", 0.049).set("height", 0.0065));
  CHECK(e->height(0.0) == Approx(0.0065));
  CHECK(e->height(0.01225) == Approx(0.0065 * std::sqrt(0.75)));
  CHECK(e->height(0.03) == 0.0);
  auto g = shape("gaussian", Params("s").set("amplitude", 0.045).set("beta", 7.3), 0.005);
  CHECK(g->height(0.2) == Approx(0.045 * std::exp(-7.3 * 0.04)));
  CHECK(g->height(g->half_width() - 1e-9) == Approx(0.00375).epsilon(1e-3));  // truncated at 3/4 l0
  CHECK(g->height(g->half_width() + 1e-6) == 0.0);
  auto b = shape("block", Params("s").set("length", 0.02).set("height", 0.01));
  CHECK(b->height(0.0099) == 0.01);
  CHECK(b->height(0.0101) == 0.0);

  for (auto* s : {e.get(), b.get()}) {
    const auto surface = s->layer(0, l0);
    REQUIRE(surface.size() > 5);
    for (std::size_t i = 1; i < surface.size(); ++i) {
      const double gap = (surface[i] - surface[i - 1]).norm();
      CHECK(gap == Approx(l0).epsilon(0.2));  // arc-length spacing close to l0
    }
  }
  // Layer k lies (k + 1/2) l0 inside the surface along the normal (no
  // staircase): the fluid then meets the body at its true surface.
  auto distance_to = [](const BedShape& s, const Vec2& p) {
    double best = 1e9;
    const double w = s.half_width();
    for (double x = -w; x <= w; x += w * 1e-5) best = std::min(best, std::hypot(p.x() - x, p.y() - s.height(x)));
    return best;
  };
  for (const Vec2& p : e->layer(0, l0)) {
    CHECK(p.y() > 0);
    CHECK(distance_to(*e, p) == Approx(0.5 * l0).epsilon(0.02));
  }
  for (const Vec2& p : g->layer(1, 0.005)) CHECK(distance_to(*g, p) == Approx(1.5 * 0.005).epsilon(0.02));
  // Block layers keep their corners.
  const auto inner = b->layer(1, l0);
  CHECK(inner.front().x() == Approx(-0.01 + 1.5 * l0));
  bool corner = false;
  for (const Vec2& p : inner) corner |= std::abs(p.x() + 0.007) < 1e-12 && std::abs(p.y() - 0.007) < 1e-12;
  CHECK(corner);
}
