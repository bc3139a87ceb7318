#pragma once
// Four pairs at a time: the pair loops' vector type. A particle's pair
// loop spends about 60 scalar instructions a pair (measured at 25 cycles a
// pair in the viscosity pass, neither the kernel table nor the registers'
// spills the limit), so the loops take their neighbours four at a time in
// one 4-wide vector of doubles, and the last (count mod 4) one at a time by
// the same expressions. The sums' order is fixed: results are
// deterministic, and differ from a one-at-a-time loop only by round-off.
// GCC and Clang vector extensions; the loads use AVX where compiled for it
// (two adjacent doubles of four particles in six instructions, cheaper
// than gathers), plain element loads otherwise.
#include <cstdint>

#include "mpe/kernel.hpp"

#if defined(__AVX__)
#include <immintrin.h>
#endif

// The helpers are always inlined and local to each file: a file compiled
// without AVX (a test, the bindings) passes a d4 differently, so no call
// may cross between such files, and GCC's note on that ABI is switched off
// for the files that include this one (it is given where a template is
// emitted, after any pop).
#pragma GCC diagnostic ignored "-Wpsabi"
#define MPE_PACK [[gnu::always_inline]] static inline

namespace mpe::pack {

using d4 = double __attribute__((vector_size(32)));
using i4 = std::int32_t __attribute__((vector_size(16)));

MPE_PACK d4 splat(double x) { return d4{x, x, x, x}; }
MPE_PACK double sum(d4 a) { return (a[0] + a[1]) + (a[2] + a[3]); }

// The first and second of the two doubles at a, b, c, d, as two vectors
// (the x and y of four Vec2, or a table's w[k] and w[k + 1]).
MPE_PACK void load2(const double* a, const double* b, const double* c, const double* d, d4& first, d4& second) {
#if defined(__AVX__)
  const __m256d ac = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(a)), _mm_loadu_pd(c), 1);
  const __m256d bd = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(b)), _mm_loadu_pd(d), 1);
  first = _mm256_unpacklo_pd(ac, bd);
  second = _mm256_unpackhi_pd(ac, bd);
#else
  first = d4{a[0], b[0], c[0], d[0]};
  second = d4{a[1], b[1], c[1], d[1]};
#endif
}

// Kernel::Table's interpolation, four squared distances at once.
MPE_PACK d4 weight(const Kernel::Table& t, d4 r2) {
  const d4 x = r2 * t.inv_step;
  const i4 k = __builtin_convertvector(x, i4);
  d4 w0, w1;
  load2(t.w + k[0], t.w + k[1], t.w + k[2], t.w + k[3], w0, w1);
  const d4 f = x - __builtin_convertvector(k, d4);
  return w0 + f * (w1 - w0);
}

// 1 where the condition holds, else 0, for four values.
template <class Pred>
MPE_PACK d4 where(Pred pred, int a, int b, int c, int d) {
  return d4{pred(a) ? 1.0 : 0.0, pred(b) ? 1.0 : 0.0, pred(c) ? 1.0 : 0.0, pred(d) ? 1.0 : 0.0};
}

MPE_PACK d4 min(d4 a, d4 b) { return a < b ? a : b; }
MPE_PACK double min(double a, double b) { return a < b ? a : b; }

}  // namespace mpe::pack

#undef MPE_PACK
