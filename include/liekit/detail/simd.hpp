// Hand-scheduled stores of a few double kernels whose cost is their loads, shuffles and stores
// (SO2's inverse, SE2's Ad).  GCC 12 writes them coefficient by coefficient, one scalar store
// each, or with a lane-crossing vpermpd; the packed forms below take half the time on the
// benchmark machine (docs/benchmarks.md, "Comparison with other libraries").  Each helper
// returns false where the instruction set is missing, and the caller keeps its scalar form.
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

// out = the transpose of the column-major 2x2 matrix in (x0, x1, x2, x3): (x0, x2, x1, x3).
inline bool transpose2_to(const double* x, double* out) {
#if defined(__AVX__)
  const __m256d a = _mm256_loadu_pd(x);
  const __m256d swapped_halves = _mm256_permute2f128_pd(a, a, 1);      // x2 x3 x0 x1
  const __m256d reversed = _mm256_permute_pd(swapped_halves, 0b0101);  // x3 x2 x1 x0
  _mm256_storeu_pd(out, _mm256_blend_pd(a, reversed, 0b0110));
  return true;
#else
  (void)x, (void)out;
  return false;
#endif
}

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
