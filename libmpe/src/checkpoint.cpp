// The checkpoint file: magic, then the fields of Checkpoint in order
// (strings and arrays prefixed by their length), then a checksum of
// everything before it.
#include "mpe/checkpoint.hpp"


#include <fstream>
#include <sstream>

#include "hash.hpp"
#include "mpe/error.hpp"
#include "mpe/output.hpp"
#include "mpe/solver.hpp"

namespace mpe {

namespace fs = std::filesystem;

namespace {

constexpr char kMagic[8] = {'M', 'P', 'E', 'C', 'K', 'P', '3', '\0'};

class Writer {
 public:
  void raw(const void* p, std::size_t n) {
    out_.append(static_cast<const char*>(p), n);
  }
  template <class T>
  void value(const T& x) { raw(&x, sizeof x); }
  void text(const std::string& s) {
    value(static_cast<std::uint64_t>(s.size()));
    raw(s.data(), s.size());
  }
  template <class T>
  void array(const std::vector<T>& v) {
    value(static_cast<std::uint64_t>(v.size()));
    raw(v.data(), v.size() * sizeof(T));
  }
  std::string& bytes() { return out_; }

 private:
  std::string out_;
};

class Reader {
 public:
  Reader(const std::string& data, const fs::path& file) : data_(data), file_(file) {}
  void raw(void* p, std::size_t n) {
    if (n > data_.size() - at_) fail("truncated");
    std::copy_n(data_.data() + at_, n, static_cast<char*>(p));
    at_ += n;
  }
  template <class T>
  T value() {
    T x;
    raw(&x, sizeof x);
    return x;
  }
  std::uint64_t length(std::size_t element) {
    const auto n = value<std::uint64_t>();
    if (n > (data_.size() - at_) / element) fail("truncated");
    return n;
  }
  std::string text() {
    std::string s(length(1), '\0');
    raw(s.data(), s.size());
    return s;
  }
  template <class T>
  std::vector<T> array() {
    std::vector<T> v(length(sizeof(T)));
    raw(v.data(), v.size() * sizeof(T));
    return v;
  }
  [[noreturn]] void fail(const std::string& why) const {
    throw CaseError("checkpoint '" + file_.string() + "' cannot be read: " + why);
  }

 private:
  const std::string& data_;
  fs::path file_;
  std::size_t at_ = 0;
};

}  // namespace

void write_checkpoint(const fs::path& file, const Checkpoint& c) {
  Writer w;
  w.raw(kMagic, sizeof kMagic);
  w.text(c.case_file);
  w.value(static_cast<std::uint64_t>(c.overrides.size()));
  for (const auto& o : c.overrides) w.text(o);
  w.text(c.gauges);
  w.value(c.fingerprint);
  w.value(c.time), w.value(c.steps), w.value(c.surface_offset), w.value(c.gauge_offset);
  w.value(c.modelled_x0), w.value(c.modelled_x1);
  w.array(c.position), w.array(c.velocity), w.array(c.pressure), w.array(c.number_density);
  w.array(c.free_surface);
  w.array(c.kind), w.array(c.freezes), w.array(c.frozen_totals);
  Hash h;
  h.bytes(w.bytes().data(), w.bytes().size());
  w.value(h.h);

  write_atomically(file, w.bytes());
}

std::uint64_t Solver::compute_fingerprint() const {
  Hash h;
  const Case& c = case_;
  h.text(c.numerics_key());
  for (double x : {c.rho, c.nu, c.g, c.gamma, c.sound_speed_factor, c.depth, c.l0, context_.sound_speed, dt_})
    h.number(x);
  for (const BodySpec& b : c.bodies) {
    h.text(b.mode);
    h.number(b.x_center);
    for (const auto* spec : {&b.shape, &b.motion}) {
      h.text(spec->type);
      for (const auto& [k, v] : spec->params.values()) h.text(k + "=" + to_string(v));
    }
  }
  const Particles& p = particles_;  // the fill: geometry, l0, the fill's rules and surface offset
  h.array(p.kind), h.array(p.body), h.array(p.volume);
  return h.h;
}

Checkpoint read_checkpoint(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw CaseError("checkpoint '" + file.string() + "' not found (a run writes it at its end, when stopped, "
                          "and at time.checkpoint_interval / time.checkpoint_wall_interval)");
  std::ostringstream buf;
  buf << in.rdbuf();
  const std::string data = buf.str();
  Reader r(data, file);
  char magic[8];
  r.raw(magic, sizeof magic);
  if (std::string(magic, 8) != std::string(kMagic, 8))
    r.fail(std::string(magic, 6) == std::string(kMagic, 6)
               ? "written by an older mpe (its format lacks the frozen water): run the case again"
               : "not an mpe checkpoint");
  if (data.size() < sizeof kMagic + sizeof(std::uint64_t)) r.fail("truncated");
  Hash h;
  h.bytes(data.data(), data.size() - sizeof(std::uint64_t));
  std::uint64_t sum;
  std::copy_n(data.data() + data.size() - sizeof sum, sizeof sum, reinterpret_cast<char*>(&sum));
  if (sum != h.h) r.fail("truncated or corrupt (checksum)");
  Checkpoint c;
  c.case_file = r.text();
  const auto n_over = r.length(sizeof(std::uint64_t));
  for (std::uint64_t i = 0; i < n_over; ++i) c.overrides.push_back(r.text());
  c.gauges = r.text();
  c.fingerprint = r.value<std::uint64_t>();
  c.time = r.value<double>(), c.steps = r.value<long>();
  c.surface_offset = r.value<double>(), c.gauge_offset = r.value<double>();
  c.modelled_x0 = r.value<double>(), c.modelled_x1 = r.value<double>();
  c.position = r.array<Vec2>(), c.velocity = r.array<Vec2>();
  c.pressure = r.array<double>(), c.number_density = r.array<double>();
  c.free_surface = r.array<std::uint8_t>();
  c.kind = r.array<Kind>(), c.freezes = r.array<double>(), c.frozen_totals = r.array<double>();
  const std::size_t n = c.position.size();
  if (c.velocity.size() != n || c.pressure.size() != n || c.number_density.size() != n ||
      c.free_surface.size() != n || c.kind.size() != n || c.freezes.size() % 3 != 0 || c.frozen_totals.size() != 3)
    r.fail("its arrays differ in length");
  for (Kind k : c.kind)
    if (static_cast<int>(k) > static_cast<int>(Kind::msd)) r.fail("a particle of no known kind");
  return c;
}

}  // namespace mpe
