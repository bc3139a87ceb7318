#pragma once
// FNV-1a, 64 bits, for the relaxation cache's key and the checkpoints'
// fingerprints and checksums: a check against mistakes, not against forgery.
#include <cstdint>
#include <string>
#include <vector>

namespace mpe {

struct Hash {
  std::uint64_t h = 14695981039346656037ull;
  void bytes(const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ c[i]) * 1099511628211ull;
  }
  void text(const std::string& s) { bytes(s.data(), s.size() + 1); }  // with its terminator
  void number(double x) { bytes(&x, sizeof x); }
  template <class T>
  void array(const std::vector<T>& v) {
    const std::uint64_t n = v.size();
    bytes(&n, sizeof n);
    bytes(v.data(), v.size() * sizeof(T));
  }
};

}  // namespace mpe
