#include "maths/elementary.hpp"

#include "maths/msun_atan.hpp"
#include "maths/msun_log.hpp"
#include "maths/msun_sincos.hpp"
#ifdef VSROBUST_LANES_AVX2
#include "loop/lanes_avx2.hpp"
#include "loop/simulate_lanes.hpp"
#endif

namespace vsrobust::elementary {

double log(double x) { return log_of(x); }

double atan2(double y, double x) { return atan2_of(y, x); }

SinCos sincos(double x) {
  SinCos r;
  sincos_of(x, r.s, r.c);
  return r;
}

void log_n(const double* x, double* y, std::size_t n) {
#ifdef VSROBUST_LANES_AVX2
  // Four lanes where the processor has AVX2, in the lanes' AVX2 object (lanes_avx2.cpp), with
  // GCC and Clang alike; the same bits (tests/test_elementary.cpp).
  static const bool avx2 = detail::lanes_avx2();
  if (avx2) return log_n4_avx2(x, y, n);
#endif
  for (std::size_t i = 0; i < n; ++i) y[i] = log_of(x[i]);
}

}  // namespace vsrobust::elementary
