// Hand-scheduled stores of double kernels whose cost is their stores (SE2's Ad).  GCC 12
// writes them coefficient by coefficient, one scalar store each; the packed form below takes
// half the time on the benchmark machine (docs/benchmarks.md, "Comparison with other
// libraries").  A helper returns false where the instruction set is missing, and the caller
// keeps its scalar form.
// Unaligned loads and stores throughout: the data may be a Map of any double array.
#pragma once

#include <Eigen/Core>
#include <type_traits>

#if defined(__SSE2__) || defined(_M_X64)
#include <immintrin.h>
#endif

namespace liekit::detail {

// X is a contiguous array of doubles in memory (a Coeffs vector or a Map of one).
template <class X>
inline constexpr bool packed_doubles_v = std::is_same_v<typename X::Scalar, double> &&
                                         (int(X::Flags) & Eigen::DirectAccessBit) != 0 &&
                                         int(X::InnerStrideAtCompileTime) == 1;

// The column-major 3x3 Ad of SE2 at (x, y, c, s), [c -s y; s c -x; 0 0 1], in four 16-byte
// stores and one scalar.
inline bool se2_ad_to(const double* x, double* out) {
#if defined(__SSE2__) || defined(_M_X64)
  const __m128d t = _mm_loadu_pd(x), z = _mm_loadu_pd(x + 2);
  const __m128d zero = _mm_setzero_pd(), negate_high = _mm_set_pd(-0.0, 0.0);
  _mm_storeu_pd(out, z);                                                      // c  s
  _mm_storeu_pd(out + 2, _mm_xor_pd(_mm_unpackhi_pd(zero, z), negate_high));  // 0 -s
  _mm_storeu_pd(out + 4, _mm_move_sd(zero, z));                               // c  0
  _mm_storeu_pd(out + 6, _mm_xor_pd(_mm_shuffle_pd(t, t, 1), negate_high));   // y -x
  out[8] = 1.0;
  return true;
#else
  (void)x, (void)out;
  return false;
#endif
}

}  // namespace liekit::detail
