// Tabulated MSD: a displacement history X(t) from a CSV file (two columns t, X;
// a header line and '#' comments allowed), e.g. a recorded co-seismic motion.
// Interpolated by monotone cubic Hermite (PCHIP): a monotone record stays
// monotone and u, a are continuous within the table. The first X is taken as
// the origin; before the first time the body is at rest, after the last it
// holds its final position.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "mpe/registry.hpp"
#include "mpe/seabed_motion.hpp"

namespace mpe {
namespace {

class Tabulated final : public SeabedMotion {
 public:
  Tabulated(std::vector<double> t, std::vector<double> x) : t_(std::move(t)), x_(std::move(x)) {
    const std::size_t n = t_.size();
    for (double& v : x_) v -= x_.front();
    std::vector<double> h(n - 1), delta(n - 1);
    for (std::size_t i = 0; i + 1 < n; ++i) {
      h[i] = t_[i + 1] - t_[i];
      delta[i] = (x_[i + 1] - x_[i]) / h[i];
    }
    d_.assign(n, 0.0);
    // Fritsch-Carlson slopes; one-sided three-point ends.
    for (std::size_t i = 1; i + 1 < n; ++i) {
      if (delta[i - 1] * delta[i] <= 0) continue;
      const double w1 = 2 * h[i] + h[i - 1], w2 = h[i] + 2 * h[i - 1];
      d_[i] = (w1 + w2) / (w1 / delta[i - 1] + w2 / delta[i]);
    }
    auto end_slope = [](double h0, double h1, double d0, double d1) {
      double d = ((2 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
      if (d * d0 <= 0) return 0.0;
      if (d0 * d1 <= 0 && std::abs(d) > 3 * std::abs(d0)) return 3 * d0;
      return d;
    };
    if (n == 2) {
      d_[0] = d_[1] = delta[0];
    } else {
      d_[0] = end_slope(h[0], h[1], delta[0], delta[1]);
      d_[n - 1] = end_slope(h[n - 2], h[n - 3], delta[n - 2], delta[n - 3]);
    }
    for (std::size_t i = 0; i + 1 < n; ++i) peak_ = std::max({peak_, std::abs(d_[i]), std::abs(delta[i])});
    peak_ = std::max(peak_, std::abs(d_[n - 1]));
  }

  double displacement(double t) const override { return eval(t, 0); }
  double velocity(double t) const override { return eval(t, 1); }
  double acceleration(double t) const override { return eval(t, 2); }
  double peak_speed() const override { return peak_; }
  std::vector<double> breaks() const override {  // knots: a (so u's slope) jumps there
    std::vector<double> b;
    for (std::size_t i = 1; i < t_.size(); ++i) b.push_back(t_[i] - t_.front());
    return b;
  }

 private:
  // Derivative `order` of the Hermite interpolant at time t (relative to the first row).
  double eval(double t, int order) const {
    t += t_.front();
    if (t <= t_.front()) return 0.0;
    if (t >= t_.back()) return order == 0 ? x_.back() : 0.0;
    const std::size_t i = std::upper_bound(t_.begin(), t_.end(), t) - t_.begin() - 1;
    const double h = t_[i + 1] - t_[i], s = (t - t_[i]) / h;
    const double y0 = x_[i], y1 = x_[i + 1], m0 = d_[i] * h, m1 = d_[i + 1] * h;
    if (order == 0)
      return (2 * s * s * s - 3 * s * s + 1) * y0 + (s * s * s - 2 * s * s + s) * m0 +
             (-2 * s * s * s + 3 * s * s) * y1 + (s * s * s - s * s) * m1;
    if (order == 1)
      return ((6 * s * s - 6 * s) * y0 + (3 * s * s - 4 * s + 1) * m0 + (-6 * s * s + 6 * s) * y1 +
              (3 * s * s - 2 * s) * m1) / h;
    return ((12 * s - 6) * y0 + (6 * s - 4) * m0 + (-12 * s + 6) * y1 + (6 * s - 2) * m1) / (h * h);
  }

  std::vector<double> t_, x_, d_;
  double peak_ = 0;
};

std::unique_ptr<SeabedMotion> load(const Params& p, const PluginContext& c) {
  std::filesystem::path file = p.text("file");
  if (file.is_relative() && !c.base_dir.empty()) file = std::filesystem::path(c.base_dir) / file;
  const double time_scale = p.number("time_scale", 1.0, 1e-9, 1e9);
  const double scale = p.number("scale", 1.0, -1e9, 1e9);
  std::ifstream in(file);
  if (!in) throw CaseError("'" + p.qualified("file") + "': cannot read '" + file.string() + "'");
  std::vector<double> t, x;
  std::string line;
  int row = 0;
  while (std::getline(in, line)) {
    ++row;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream s(line);
    double a, b;
    if (!(s >> a)) continue;  // blank or header line
    if (!(s >> b)) throw CaseError("'" + file.string() + "' line " + std::to_string(row) + ": expected two columns t, X");
    if (!t.empty() && a * time_scale <= t.back())
      throw CaseError("'" + file.string() + "' line " + std::to_string(row) + ": times must increase");
    t.push_back(a * time_scale);
    x.push_back(b * scale);
  }
  if (t.size() < 2) throw CaseError("'" + file.string() + "' needs at least two rows of t, X");
  return std::make_unique<Tabulated>(std::move(t), std::move(x));
}

}  // namespace
}  // namespace mpe

MPE_PLUGIN(SeabedMotion, tabulated, "X(t) from a CSV file (t, X), PCHIP-interpolated",
           {{"file", "required", "CSV path, relative to the case file"},
            {"time_scale", "1", "multiplies the t column (e.g. 1e-3 for ms)"},
            {"scale", "1", "multiplies the X column (e.g. 1e-2 for cm)"}},
           mpe::load)
