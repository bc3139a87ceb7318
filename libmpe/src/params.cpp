#include "mpe/params.hpp"

#include <cmath>
#include <sstream>

#include "mpe/error.hpp"

namespace mpe {

namespace {
std::string fmt(double x) {
  std::ostringstream s;
  s.precision(12);
  s << x;
  return s.str();
}
}  // namespace

std::string to_string(const Params::Value& v) {
  if (auto b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  if (auto d = std::get_if<double>(&v)) return fmt(*d);
  if (auto s = std::get_if<std::string>(&v)) return "\"" + *s + "\"";
  const auto& a = std::get<std::vector<double>>(v);
  std::string out = "[";
  for (size_t i = 0; i < a.size(); ++i) out += (i ? ", " : "") + fmt(a[i]);
  return out + "]";
}

Params& Params::set(const std::string& key, Value value) {
  values_[key] = std::move(value);
  return *this;
}

std::string Params::qualified(const std::string& key) const {
  return context_.empty() ? key : context_ + "." + key;
}

const Params::Value& Params::require(const std::string& key) const {
  asked_.insert(key);
  auto it = values_.find(key);
  if (it == values_.end()) throw CaseError("missing required key '" + qualified(key) + "'");
  return it->second;
}

double Params::number(const std::string& key, double min, double max) const {
  const Value& v = require(key);
  const double* d = std::get_if<double>(&v);
  if (!d)
    throw CaseError("'" + qualified(key) + "' must be a number, got " + to_string(v));
  if (!std::isfinite(*d) || *d < min || *d > max)
    throw CaseError("'" + qualified(key) + "' = " + fmt(*d) + " is out of range [" + fmt(min) +
                    ", " + fmt(max) + "]");
  return *d;
}

double Params::number(const std::string& key, double fallback, double min, double max) const {
  asked_.insert(key);
  if (!has(key)) return fallback;
  return number(key, min, max);
}

std::string Params::text(const std::string& key) const {
  const Value& v = require(key);
  const std::string* s = std::get_if<std::string>(&v);
  if (!s) throw CaseError("'" + qualified(key) + "' must be a string, got " + to_string(v));
  return *s;
}

std::string Params::text(const std::string& key, const std::string& fallback,
                         const std::vector<std::string>& allowed) const {
  asked_.insert(key);
  std::string s = has(key) ? text(key) : fallback;
  if (allowed.empty()) return s;
  for (const auto& a : allowed)
    if (a == s) return s;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  throw CaseError("'" + qualified(key) + "' = \"" + s + "\" is not one of: " + list);
}

bool Params::flag(const std::string& key, bool fallback) const {
  asked_.insert(key);
  if (!has(key)) return fallback;
  const Value& v = values_.at(key);
  const bool* b = std::get_if<bool>(&v);
  if (!b) throw CaseError("'" + qualified(key) + "' must be true or false, got " + to_string(v));
  return *b;
}

std::vector<double> Params::numbers(const std::string& key) const {
  const Value& v = require(key);
  if (auto d = std::get_if<double>(&v)) return {*d};
  const auto* a = std::get_if<std::vector<double>>(&v);
  if (!a) throw CaseError("'" + qualified(key) + "' must be an array of numbers, got " + to_string(v));
  return *a;
}

void Params::check_all_used() const {
  std::string unknown;
  for (const auto& [k, v] : values_)
    if (!asked_.count(k)) unknown += (unknown.empty() ? "'" : ", '") + qualified(k) + "'";
  if (unknown.empty()) return;
  std::string accepted;
  for (const auto& k : asked_) accepted += (accepted.empty() ? "" : ", ") + k;
  throw CaseError("unknown key " + unknown + (accepted.empty() ? "" : " (accepted here: " + accepted + ")"));
}

}  // namespace mpe
