// e^x of a whole block of values at once, with the same bits on every vector width: SLEEF's
// deterministic ("cinz") exponential (Shibata and Petrogalli, IEEE TPDS 31, 2020), accurate to
// 1.0 ulp, computed without fused multiply-adds so that its SSE2 (two lanes) and AVX (four lanes)
// builds round alike. A libm call per value would cost the wet pair kernel more than the rest of
// a stretched bridge's force.
#pragma once

#include <sleef.h>

#if defined(__x86_64__)
#include <immintrin.h>
// sleef.h declares its AVX functions only where __AVX__ is defined, and the build targets the
// x86-64 baseline: the one the AVX2 path calls is declared here, as libsleef exports it.
extern "C" [[gnu::target("avx")]] __m256d Sleef_cinz_expd4_u10avx(__m256d);
#endif

namespace dem {

// Replaces values[0, count) by their exponentials; count rounded up to the lane width must fit the
// array (the lanes beyond count compute a value nobody reads).
inline void exp_in_place_baseline(double* values, int count) {
#if defined(__x86_64__)
  for (int t = 0; t < count; t += 2) {
    _mm_storeu_pd(values + t, Sleef_cinz_expd2_u10sse2(_mm_loadu_pd(values + t)));
  }
#else
  for (int t = 0; t < count; ++t) values[t] = Sleef_cinz_expd1_u10purec(values[t]);
#endif
}

#if defined(__x86_64__)
[[gnu::target("avx2")]] inline void exp_in_place_avx2(double* values, int count) {
  for (int t = 0; t < count; t += 4) {
    _mm256_storeu_pd(values + t, Sleef_cinz_expd4_u10avx(_mm256_loadu_pd(values + t)));
  }
}
#endif

}  // namespace dem
