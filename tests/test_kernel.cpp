// Kernel values, the lattice constants of method.md §1, EOS, the corrected
// pressure gradient (§4) and the plug-in registries.
#include <catch2/catch.hpp>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "mpe/boundary.hpp"
#include "mpe/kernel.hpp"
#include "mpe/neighbour_search.hpp"
#include "mpe/operators.hpp"
#include "mpe/registry.hpp"
#include "mpe/seabed_motion.hpp"
#include "mpe/bed_shape.hpp"
#include "mpe/stabiliser.hpp"

using namespace mpe;

namespace {
std::unique_ptr<Kernel> make_kernel(const std::string& name, double re) {
  PluginContext c;
  c.l0 = 1.0;
  c.re = re;
  return Registry<Kernel>::instance().create(name, Params("kernel"), c);
}
}  // namespace

TEST_CASE("third-order kernel values", "[kernel]") {
  auto k = make_kernel("third_order", 3.1);
  CHECK(k->w(0.0) == Approx(1.0));
  CHECK(k->w(1.55) == Approx(0.125));
  CHECK(k->w(3.1) == 0.0);
  CHECK(k->w(4.0) == 0.0);
  auto c = make_kernel("classic", 3.1);
  CHECK(c->w(1.0) == Approx(2.1));
  CHECK(c->w(3.1) == 0.0);
  auto w = make_kernel("wendland", 3.1);
  CHECK(w->w(0.0) == Approx(1.0));
  CHECK(w->w(1.55) == Approx(0.1875));               // (1/2)^4 (1 + 2)
  CHECK(w->w(3.1e-3) == Approx(1.0 - 1e-5).epsilon(1e-7));  // flat at 0: 1 - 10 q^2
  CHECK(w->w(3.1) == 0.0);
}

TEST_CASE("the Wendland kernel's lattice sum depends less on the packing's shape", "[kernel]") {
  // Staggered rows sheared at equal area (rows s apart, s^-1 along them),
  // s^2 = 1.5 (a column under a crest of half the depth): the third-order
  // kernel's sum grows by about 1 %, Wendland's by about 0.3 %.
  auto sum = [](const Kernel& k, double s) {
    double n = 0;
    for (int j = -8; j <= 8; ++j)
      for (int i = -12; i <= 12; ++i) {
        const double x = (i + 0.5 * (j & 1)) / s, y = j * s, r = std::hypot(x, y);
        if (r > 0) n += k.w(r);
      }
    return n;
  };
  const double s = std::sqrt(1.5);
  auto cubic = make_kernel("third_order", 3.1), wendland = make_kernel("wendland", 3.1);
  const double grow_cubic = sum(*cubic, s) / sum(*cubic, 1.0) - 1;
  const double grow_wendland = sum(*wendland, s) / sum(*wendland, 1.0) - 1;
  CHECK(grow_cubic == Approx(0.0084).margin(0.001));
  CHECK(std::abs(grow_wendland) < 0.4 * grow_cubic);
}

TEST_CASE("tabulated kernel matches the exact one", "[kernel]") {
  for (const char* name : {"third_order", "classic", "wendland"}) {
    auto k = make_kernel(name, 3.1 * 0.002);
    const double re = k->re();
    CHECK(k->w2(0.25 * re * re) == Approx(k->w(0.5 * re)));  // before tabulate(): exact
    CHECK(k->table().w == nullptr);
    k->tabulate();
    const Kernel::Table table = k->table();
    REQUIRE(table.w != nullptr);
    for (int i = 0; i <= 1000; ++i) {
      const double r = re * (0.3 + 0.7 * i / 1000.0);
      CHECK(k->w2(r * r) == Approx(k->w(r)).margin(1e-6 * k->w(0.3 * re)));
      if (r < re) CHECK(table(r * r) == k->w2(r * r));  // the hot loops' form: the same numbers
    }
    CHECK(table(std::nextafter(re * re, 0.0)) == Approx(0.0).margin(1e-12));  // the last interval's end
    CHECK(k->w2(re * re) == 0.0);
    CHECK(k->w2(2 * re * re) == 0.0);
  }
}

TEST_CASE("lattice constants n0 and lambda match method.md to 1e-5", "[kernel]") {
  struct Row { double re, n0, lambda; };
  for (Row row : {Row{2.1, 0.71462, 1.19675}, Row{3.1, 2.24141, 1.84408}, Row{4.0, 4.19830, 2.73446}}) {
    auto k = make_kernel("third_order", row.re);
    const Lattice L = lattice_constants(*k, 1.0);
    CHECK(L.n0 == Approx(row.n0).margin(1e-5));
    CHECK(L.lambda == Approx(row.lambda).margin(1e-5));
    // Scaling l0 scales lambda by l0^2 and leaves n0 alone.
    auto k2 = make_kernel("third_order", row.re * 0.002);
    const Lattice L2 = lattice_constants(*k2, 0.002);
    CHECK(L2.n0 == Approx(L.n0).epsilon(1e-12));
    CHECK(L2.lambda / (0.002 * 0.002) == Approx(L.lambda).epsilon(1e-12));
  }
}

TEST_CASE("Tait equation of state", "[operators]") {
  const double rho = 1000, c = 3.0, gamma = 7, n0 = 2.24141;
  CHECK(tait_pressure(n0, n0, rho, c, gamma) == 0.0);
  CHECK(tait_pressure(1.01 * n0, n0, rho, c, gamma) == Approx(rho * c * c / 7 * (std::pow(1.01, 7) - 1)));
  CHECK(tait_pressure(0.96 * n0, n0, rho, c, gamma) == 0.0);  // negative pressure clipped
  // Its inverse, the density the corrector uses.
  const double p = tait_pressure(1.02 * n0, n0, rho, c, gamma);
  CHECK(density_from_pressure(p, rho, c, gamma) == Approx(1.02 * rho).epsilon(1e-12));
  CHECK(density_from_pressure(0.0, rho, c, gamma) == rho);
  // root's Newton steps agree with std::pow to the last bits over the EOS's range, and beyond it is std::pow.
  for (double g : {2.0, 7.0, 16.0})
    for (int i = 1; i <= 1000; ++i) {
      const double x = 1.0 + 0.5 * i / 1000.0;
      CHECK(root(x, g) == Approx(std::pow(x, 1.0 / g)).epsilon(4e-16));
    }
  CHECK(root(1.7, 7.0) == std::pow(1.7, 1.0 / 7.0));
  CHECK(root(1.2, 7.5) == std::pow(1.2, 1.0 / 7.5));
  // Small compressions follow p = rho c^2 (n/n0 - 1).
  CHECK(tait_pressure(1.0001 * n0, n0, rho, c, gamma) == Approx(rho * c * c * 1e-4).epsilon(1e-3));
}

namespace {
// A square patch of lattice particles, x in [0, nx), y in [0, ny) (l0 = 1).
struct Patch {
  std::vector<Vec2> r;
  std::vector<Kind> kind;
  std::vector<double> n;
  NeighbourList nb;
  std::unique_ptr<Kernel> kernel;
  Lattice lattice;
  Patch(int nx, int ny, double re = 3.1) {
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < ny; ++j) r.emplace_back(i, j);
    kind.assign(r.size(), Kind::fluid);
    n.assign(r.size(), 0.0);
    kernel = make_kernel("third_order", re);
    lattice = lattice_constants(*kernel, 1.0);
    PluginContext c;
    auto search = Registry<NeighbourSearch>::instance().create("kdtree", Params("neighbours"), c);
    search->build(r, re, nb);
  }
  Configuration conf() const { return {r, kind, n, nb, *kernel, lattice}; }
  std::size_t at(int i, int j, int ny) const { return static_cast<std::size_t>(i * ny + j); }
};
}  // namespace

TEST_CASE("pressure gradient weights neighbours by volume, as the number density does", "[operators]") {
  // Columns whose rows are closer to the right (spacing s_i, as the fill
  // packs water over a bed that rises), each particle of volume s_i l0^2,
  // in a hydrostatic field p = rho g (H - y). The number density counts
  // volumes, so it is even; the gradient's minimum-pressure term
  // (p_i - p_min) sum_j r_ji w / r^2 must count them too, or it pushes
  // water towards the sparse side, which drained the water over study 1's
  // bump at rest (0.05 l0 in 0.5 s).
  const int nx = 21, ny = 21;
  Patch patch(nx, ny);
  std::vector<double> volume(patch.r.size()), p(patch.r.size());
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      const double s = 1.0 - 0.04 * i / (nx - 1.0);
      const auto k = patch.at(i, j, ny);
      patch.r[k] = Vec2(i, (j - ny / 2) * s);
      volume[k] = s;
      p[k] = 1000.0 * 9.81 * (30.0 - patch.r[k].y());
    }
  PluginContext c;
  auto search = Registry<NeighbourSearch>::instance().create("kdtree", Params("neighbours"), c);
  search->build(patch.r, 3.1, patch.nb);
  const std::size_t mid = patch.at(nx / 2, ny / 2, ny);
  Configuration counted = patch.conf();
  Configuration weighted{patch.r, patch.kind, patch.n, patch.nb, *patch.kernel, patch.lattice, volume};
  const Vec2 g_counted = pressure_gradient(counted, p, mid, 1.0).gradient;
  const Vec2 g_weighted = pressure_gradient(weighted, p, mid, 1.0).gradient;
  const double rho_g = 1000.0 * 9.81;
  INFO("counted " << g_counted.transpose() / rho_g << ", weighted " << g_weighted.transpose() / rho_g);
  CHECK(g_weighted.y() == Approx(-rho_g).epsilon(1e-3));
  // Measured: counted g_x = +0.0055 rho g (a force towards the sparse
  // side), weighted -0.0005 rho g (what is left is second order in the
  // spacing's gradient).
  CHECK(g_counted.x() > 0.004 * rho_g);
  CHECK(std::abs(g_weighted.x()) < 0.15 * std::abs(g_counted.x()));
}

TEST_CASE("the minimum pressure's error on a linear field scales with its weight", "[operators]") {
  // A jittered lattice in a linear field: the correction matrix makes the
  // plain form (weight 0) exact, and the minimum-pressure term adds
  // lambda (p_i - p_min) D^-1 sum_j r_ji w / r^2, which an uneven spacing
  // does not cancel: linear in lambda, the force water at rest over a body
  // has to balance (README, "The rest state").
  const int nx = 15, ny = 15;
  Patch patch(nx, ny);
  unsigned state = 12345;
  auto jitter = [&state] {
    state = state * 1103515245u + 12345u;
    return 0.1 * (static_cast<double>((state >> 8) & 0xffff) / 65535.0 - 0.5);
  };
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) patch.r[patch.at(i, j, ny)] = Vec2(i + jitter(), j + jitter());
  PluginContext c;
  auto search = Registry<NeighbourSearch>::instance().create("kdtree", Params("neighbours"), c);
  search->build(patch.r, 3.1, patch.nb);
  std::vector<double> p(patch.r.size());
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = 100.0 + 7.0 * patch.r[i].x() - 3.0 * patch.r[i].y();
  const Vec2 exact(7.0, -3.0);
  const auto mid = patch.at(7, 7, ny);
  const Vec2 e0 = pressure_gradient(patch.conf(), p, mid, 0.0).gradient - exact;
  const Vec2 e5 = pressure_gradient(patch.conf(), p, mid, 0.5).gradient - exact;
  const Vec2 e1 = pressure_gradient(patch.conf(), p, mid, 1.0).gradient - exact;
  INFO("error at weight 0: " << e0.transpose() << ", 0.5: " << e5.transpose() << ", 1: " << e1.transpose());
  CHECK(e0.norm() < 1e-9);
  CHECK(e1.norm() > 0.05);  // a 5 % jitter: of order 0.1 of |grad p| r_e / l0
  CHECK((e5 - 0.5 * e1).norm() < 1e-9);
}

TEST_CASE("correction matrix is I in the bulk, with the fallback where it is singular", "[operators]") {
  const int nx = 15, ny = 15;
  Patch patch(nx, ny);
  std::vector<double> p(patch.r.size());
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = 100.0 + 7.0 * patch.r[i].x() + 3.0 * patch.r[i].y();
  const auto bulk = pressure_gradient(patch.conf(), p, patch.at(7, 7, ny), 1.0);
  CHECK(bulk.corrected);
  CHECK((bulk.correction_matrix - Mat2::Identity()).norm() < 1e-12);
  // A linear field is differentiated exactly in the bulk: the minimum-pressure
  // term cancels by symmetry.
  CHECK(bulk.gradient.x() == Approx(7.0).epsilon(1e-12));
  CHECK(bulk.gradient.y() == Approx(3.0).epsilon(1e-12));
  // Flat surface (top row) and corner: det D as method.md quotes.
  const auto top = pressure_gradient(patch.conf(), p, patch.at(7, ny - 1, ny), 1.0);
  CHECK(top.correction_matrix.determinant() == Approx(0.4).margin(0.06));
  const auto corner = pressure_gradient(patch.conf(), p, patch.at(nx - 1, ny - 1, ny), 1.0);
  CHECK(corner.correction_matrix.determinant() == Approx(0.15).margin(0.06));
  // Switched off (physics.correction_matrix = false), the plain MPS gradient:
  // the same in the bulk, where D = I, but at the top row, where D is far
  // from I, the linear field's gradient is no longer exact.
  const auto bulk_plain = pressure_gradient(patch.conf(), p, patch.at(7, 7, ny), 1.0, false);
  CHECK_FALSE(bulk_plain.corrected);
  CHECK((bulk_plain.gradient - bulk.gradient).norm() < 1e-9);
  const auto top_plain = pressure_gradient(patch.conf(), p, patch.at(7, ny - 1, ny), 0.0, false);
  const auto top_corrected = pressure_gradient(patch.conf(), p, patch.at(7, ny - 1, ny), 0.0);
  CHECK((top_corrected.gradient - Vec2(7.0, 3.0)).norm() < 1e-9);
  CHECK((top_plain.gradient - Vec2(7.0, 3.0)).norm() > 1.0);

  // Fewer than 4 neighbours: the standard MPS gradient (D^-1 := I).
  Patch pair(2, 1);
  std::vector<double> q{0.0, 50.0};
  const auto g = pressure_gradient(pair.conf(), q, 0, 1.0);
  CHECK_FALSE(g.corrected);
  const double w = pair.kernel->w(1.0);
  CHECK(g.gradient.x() == Approx(2.0 / pair.lattice.n0 * 50.0 * w));
  CHECK(g.gradient.y() == 0.0);
}

TEST_CASE("every shipped plug-in is registered, and unknown names list the known ones", "[registry]") {
  auto names = [](auto& reg) {
    std::vector<std::string> out;
    for (auto* e : reg.entries()) out.push_back(e->name);
    return out;
  };
  using V = std::vector<std::string>;
  CHECK(names(Registry<Kernel>::instance()) == V{"classic", "third_order", "wendland"});
  CHECK(names(Registry<NeighbourSearch>::instance()) == V{"cell_list", "kdtree"});
  CHECK(names(Registry<Boundary>::instance()) == V{"extrapolated", "wall_particles"});
  CHECK(names(Registry<FreeSurfaceDetector>::instance()) == V{"number_density", "two_criterion"});
  CHECK(names(Registry<SeabedMotion>::instance()) ==
        V{"instantaneous", "oscillating", "tabulated", "translating"});
  CHECK(names(Registry<BedShape>::instance()) == V{"block", "gaussian", "semi_ellipse"});
  CHECK(names(Registry<Stabiliser>::instance()) ==
        V{"artificial_viscosity", "bulk_viscosity", "density_diffusion", "filtered_viscosity", "pair_repulsion",
          "shifting"});
  PluginContext c;
  REQUIRE_THROWS_WITH(Registry<SeabedMotion>::instance().create("osc", Params("body.0.motion"), c),
                      Catch::Contains("unknown seabed motion 'osc'") && Catch::Contains("oscillating") &&
                          Catch::Contains("body.0.motion"));
  Params bad("body.0.motion");
  bad.set("speed", 1.0).set("sped", 2.0);
  REQUIRE_THROWS_WITH(Registry<SeabedMotion>::instance().create("instantaneous", bad, c),
                      Catch::Contains("body.0.motion.sped"));
}

TEST_CASE("the cell list and the kd-tree list the same pairs, and a query finds exactly the points in reach", "[neighbours]") {
  // Scattered points, a dense row and one thrown far away (the grid must
  // widen its cells rather than hold millions of empty ones).
  unsigned state = 7u;
  auto uniform = [&state] {
    state = state * 1103515245u + 12345u;
    return static_cast<double>((state >> 8) & 0xffff) / 65535.0;
  };
  std::vector<Vec2> r;
  for (int k = 0; k < 3000; ++k) r.emplace_back(2.0 * uniform(), 0.05 * uniform());
  for (int k = 0; k < 200; ++k) r.emplace_back(0.5 + 0.0005 * k, 0.02);
  r.emplace_back(50.0, 3.0);
  PluginContext c;
  c.l0 = 0.002;
  c.re = 3.1 * c.l0;
  const double radius = 3.5 * c.l0;
  auto tree = Registry<NeighbourSearch>::instance().create("kdtree", Params("neighbours"), c);
  auto cells = Registry<NeighbourSearch>::instance().create("cell_list", Params("neighbours"), c);
  NeighbourList a, b;
  tree->build(r, radius, a);
  cells->build(r, radius, b);
  long pairs = 0, differ = 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    const auto x = a.of(i), y = b.of(i);
    pairs += static_cast<long>(x.size());
    differ += !std::equal(x.begin(), x.end(), y.begin(), y.end());
  }
  CHECK(pairs > 15000);  // measured 20,166: the test has pairs to get wrong
  CHECK(differ == 0);
  // Queries against brute force, including ones reaching past the grid.
  cells->index(r);
  for (const Vec2 q : {Vec2(0.55, 0.02), Vec2(-0.003, 0.0), Vec2(2.004, 0.051), Vec2(49.99, 3.0), Vec2(10.0, 1.0)})
    for (double rad : {0.001, 0.007, 0.03}) {
      std::vector<int> found, expected;
      cells->query(q, rad, found);
      for (std::size_t j = 0; j < r.size(); ++j)
        if ((r[j] - q).squaredNorm() < rad * rad) expected.push_back(static_cast<int>(j));
      std::sort(found.begin(), found.end());
      CHECK(found == expected);
    }
  Params bad("neighbours");
  bad.set("cell", 5.0);
  REQUIRE_THROWS_WITH(Registry<NeighbourSearch>::instance().create("cell_list", bad, c),
                      Catch::Contains("neighbours.cell"));
}

TEST_CASE("pair repulsion parts a close pair to the threshold and leaves the lattice alone", "[operators]") {
  Patch patch(5, 5);
  const std::size_t a = patch.at(2, 2, 5), b = patch.at(3, 2, 5);
  patch.r[a] = Vec2(2.6, 2.0);  // 0.4 l0 from b
  PluginContext c;
  Registry<NeighbourSearch>::instance().create("kdtree", Params("neighbours"), c)->build(patch.r, 3.1, patch.nb);
  Params p("stabiliser.0");
  p.set("threshold", 0.8);
  auto repulsion = Registry<Stabiliser>::instance().create("pair_repulsion", p, c);
  REQUIRE(repulsion->corrects_velocity());
  const double dt = 0.01;
  std::vector<Vec2> v(patch.r.size(), Vec2::Zero()), dv(patch.r.size(), Vec2::Zero());
  repulsion->correct_velocity(patch.conf(), v, dt, dv);
  // Equal and opposite (momentum conserved), along the pair, parting it to
  // 0.8 l0 in one step.
  CHECK((dv[a] + dv[b]).norm() < 1e-12);
  CHECK(dv[a].y() == 0.0);
  CHECK(((patch.r[b] + dt * dv[b]) - (patch.r[a] + dt * dv[a])).norm() == Approx(0.8).epsilon(1e-12));
  for (std::size_t i = 0; i < dv.size(); ++i)
    if (i != a && i != b) CHECK(dv[i].norm() == 0.0);
}

TEST_CASE("the wall repulsion pushes fluid from solids only, and skipping far particles changes nothing",
          "[operators]") {
  // partners = "solid" (the wall repulsion): a fluid particle 0.3 l0 from a wall
  // particle is pushed out to 0.5 l0; a fluid pair as close is left alone.
  Patch patch(6, 5);
  const std::size_t wall = patch.at(1, 2, 5), a = patch.at(2, 2, 5), f = patch.at(4, 2, 5), g = patch.at(5, 2, 5);
  patch.kind[wall] = Kind::wall;
  patch.r[a] = Vec2(1.3, 2.0);  // 0.3 l0 from the wall particle
  patch.r[g] = Vec2(4.3, 2.0);  // 0.3 l0 from fluid f
  PluginContext c;
  Registry<NeighbourSearch>::instance().create("kdtree", Params("neighbours"), c)->build(patch.r, 3.1, patch.nb);
  Params p("stabiliser.2");
  p.set("threshold", 0.5);
  p.set("partners", std::string("solid"));
  auto repulsion = Registry<Stabiliser>::instance().create("pair_repulsion", p, c);
  const double dt = 0.01;
  std::vector<Vec2> v(patch.r.size(), Vec2::Zero()), full(patch.r.size(), Vec2::Zero()), skipping = full;
  repulsion->correct_velocity(patch.conf(), v, dt, full);
  CHECK((patch.r[a] + dt * full[a] - patch.r[wall]).norm() == Approx(0.5).epsilon(1e-12));
  for (std::size_t i = 0; i < full.size(); ++i)
    if (i != a) CHECK(full[i].norm() == 0.0);
  // The solver hands it each particle's closest neighbour (at r*, here r):
  // particles whose closest is beyond 0.75 l0 are skipped, with the same result.
  std::vector<double> closest2(patch.r.size(), 1e9);
  for (std::size_t i = 0; i < patch.r.size(); ++i)
    for (int j : patch.nb.of(static_cast<long>(i)))
      closest2[i] = std::min(closest2[i], (patch.r[j] - patch.r[i]).squaredNorm());
  Configuration conf = patch.conf();
  conf.closest_neighbour2 = closest2;
  repulsion->correct_velocity(conf, v, dt, skipping);
  for (std::size_t i = 0; i < full.size(); ++i) CHECK(skipping[i] == full[i]);
}

TEST_CASE("the wall stop removes the velocity that closes a wall pair and adds none", "[operators]") {
  // response = "inelastic": a fluid particle 0.3 l0 from a wall particle,
  // moving into it obliquely, keeps its velocity along the wall and loses
  // the part into it; the same particle moving away keeps all of it.
  Patch patch(6, 5);
  const std::size_t wall = patch.at(1, 2, 5), a = patch.at(2, 2, 5), b = patch.at(4, 2, 5);
  patch.kind[wall] = Kind::wall;
  patch.r[a] = Vec2(1.3, 2.0);  // 0.3 l0 to the right of the wall particle
  patch.r[b] = Vec2(3.3, 2.0);  // 0.3 l0 from a fluid particle: not a solid pair
  PluginContext c;
  Registry<NeighbourSearch>::instance().create("kdtree", Params("neighbours"), c)->build(patch.r, 3.1, patch.nb);
  Params p("stabiliser.2");
  p.set("threshold", 0.5);
  p.set("partners", std::string("solid"));
  p.set("response", std::string("inelastic"));
  auto stop = Registry<Stabiliser>::instance().create("pair_repulsion", p, c);
  std::vector<Vec2> v(patch.r.size(), Vec2::Zero()), dv(patch.r.size(), Vec2::Zero());
  v[a] = Vec2(-2.0, 0.7);  // into the wall, and along it
  v[b] = Vec2(-2.0, 0.0);
  stop->correct_velocity(patch.conf(), v, 0.01, dv);
  CHECK((v[a] + dv[a] - Vec2(0.0, 0.7)).norm() < 1e-12);
  for (std::size_t i = 0; i < dv.size(); ++i)
    if (i != a) CHECK(dv[i].norm() == 0.0);
  v[a] = Vec2(2.0, 0.7);  // away from the wall: left alone
  std::fill(dv.begin(), dv.end(), Vec2::Zero());
  stop->correct_velocity(patch.conf(), v, 0.01, dv);
  CHECK(dv[a].norm() == 0.0);
  p.set("response", std::string("bounce"));
  REQUIRE_THROWS_WITH(Registry<Stabiliser>::instance().create("pair_repulsion", p, c),
                      Catch::Contains("stabiliser.2.response"));
}

TEST_CASE("the filtered viscosity's interior switch leaves one-sided supports alone", "[operators]") {
  // A quadratic velocity field on a patch whose edges have one-sided
  // supports: in the bulk the pair's mean gradient removes it exactly; at
  // an edge the gradient cannot, and the residue accelerates the particle.
  // interior = 0.95 drops every particle below 0.95 n0 and its pairs.
  Patch patch(11, 11);
  for (std::size_t i = 0; i < patch.r.size(); ++i)
    for (int j : patch.nb.of(static_cast<long>(i))) patch.n[i] += patch.kernel->w((patch.r[j] - patch.r[i]).norm());
  std::vector<Vec2> v(patch.r.size());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = Vec2(0.01 * patch.r[i].y() * patch.r[i].y(), 0.0);
  PluginContext c;
  c.sound_speed = 1.0;
  c.re = 3.1;
  auto accel = [&](double interior) {
    Params p("stabiliser.0");
    if (interior > 0) p.set("interior", interior);
    auto s = Registry<Stabiliser>::instance().create("filtered_viscosity", p, c);
    std::vector<Vec2> a(v.size(), Vec2::Zero());
    s->add_acceleration(patch.conf(), v, a);
    return a;
  };
  const auto everywhere = accel(0.0), inside = accel(0.95);
  const double n0 = patch.lattice.n0;
  double edge = 0, total = 0;
  Vec2 sum = Vec2::Zero();
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (patch.n[i] < 0.95 * n0) {
      edge = std::max(edge, everywhere[i].norm());
      CHECK(inside[i].norm() == 0.0);
    }
    total = std::max(total, inside[i].norm());
    sum += inside[i];
  }
  CHECK(edge > 1e-4);                 // what the switch removes
  CHECK(total > 1e-6);                // it still acts where the support is whole
  CHECK(sum.norm() < 1e-12 * v.size());  // pair terms stay antisymmetric: momentum
}

TEST_CASE("shifting with a stretch threshold leaves an even arrangement alone and shifts a stretched one",
          "[stabiliser]") {
  // A patch whose columns close up to the right (a concentration gradient
  // that shifting acts on), once with square cells and once stretched 1.5
  // : 1/1.5 at the same area. With `stretch` = 1.2 (D's eigenvalue ratio where
  // shifting starts, full at 1.4) the centre particle is not shifted in the
  // first and shifted as by plain shifting in the second.
  auto centre_shift = [](double sx, double sy, double stretch) {
    const int nx = 11, ny = 11;
    std::vector<Vec2> r;
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < ny; ++j) r.emplace_back(sx * (i - 0.01 * i * i), sy * j);
    std::vector<Kind> kind(r.size(), Kind::fluid);
    std::vector<double> n(r.size(), 0.0);
    std::vector<std::uint8_t> surface(r.size(), 0);
    auto kernel = make_kernel("third_order", 3.1);
    const Lattice lattice = lattice_constants(*kernel, 1.0);
    PluginContext c;
    NeighbourList nb;
    Registry<NeighbourSearch>::instance().create("kdtree", Params("neighbours"), c)->build(r, 3.1, nb);
    const Configuration conf{r, kind, n, nb, *kernel, lattice};
    Params p("stabiliser");
    p.set("coefficient", 0.01);
    if (stretch > 0) p.set("stretch", stretch);
    auto shifting = Registry<Stabiliser>::instance().create("shifting", p, c);
    std::vector<Vec2> v(r.size(), Vec2::Zero()), dr(r.size(), Vec2::Zero());
    shifting->shift(conf, v, surface, 1e-4, dr);
    return dr[static_cast<std::size_t>(5 * ny + 5)];
  };
  const Vec2 even = centre_shift(1.0, 1.0, 0.0), stretched = centre_shift(1.5, 1 / 1.5, 0.0);
  REQUIRE(even.norm() > 1e-5);  // the gradient is there to act on
  REQUIRE(stretched.norm() > 1e-5);
  CHECK(centre_shift(1.0, 1.0, 1.2).norm() == 0.0);
  CHECK((centre_shift(1.5, 1 / 1.5, 1.2) - stretched).norm() < 1e-12);
  PluginContext c;
  Params bad("stabiliser.3");
  bad.set("stretch", 0.8);
  REQUIRE_THROWS_WITH(Registry<Stabiliser>::instance().create("shifting", bad, c),
                      Catch::Contains("stabiliser.3.stretch") && Catch::Contains("(1, 10]"));
}
