#pragma once
// Named parameters of a plug-in or a case section, with checked access.
// Every getter marks its key as used; check_all_used() then reports keys that
// nobody asked for (typos), so that no misspelt option is silently ignored.
#include <map>
#include <set>
#include <string>
#include <variant>
#include <vector>

namespace mpe {

class Params {
 public:
  using Value = std::variant<bool, double, std::string, std::vector<double>>;

  Params() = default;
  // context names the section in error messages, e.g. "body.0.motion".
  explicit Params(std::string context) : context_(std::move(context)) {}

  Params& set(const std::string& key, Value value);
  bool has(const std::string& key) const { return values_.count(key) != 0; }
  void erase(const std::string& key) { values_.erase(key); }

  // A number in [min, max]; the default is used when the key is absent.
  double number(const std::string& key, double fallback, double min, double max) const;
  // A required number in [min, max].
  double number(const std::string& key, double min, double max) const;
  // One of `allowed` (any string when allowed is empty).
  std::string text(const std::string& key, const std::string& fallback,
                   const std::vector<std::string>& allowed = {}) const;
  std::string text(const std::string& key) const;  // required
  bool flag(const std::string& key, bool fallback) const;
  std::vector<double> numbers(const std::string& key) const;  // required

  // Throws CaseError naming every key that no getter asked for, with the
  // keys that were asked for (the accepted ones).
  void check_all_used() const;

  const std::map<std::string, Value>& values() const { return values_; }
  const std::string& context() const { return context_; }
  std::string qualified(const std::string& key) const;  // "context.key"

 private:
  const Value& require(const std::string& key) const;
  std::string context_;
  std::map<std::string, Value> values_;
  mutable std::set<std::string> asked_;
};

// Text of a value as it would appear in a case file.
std::string to_string(const Params::Value& v);

}  // namespace mpe
