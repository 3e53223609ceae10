// The elementary functions of everything that reaches a row: the sampled inputs, the noise,
// the loop and its metrics (docs/determinism.md).
//
// glibc chooses the code of sin, cos, tan, atan, atan2, asin, acos, exp, log and pow at run
// time by the processor's features, and its FMA variants round differently from the others:
// with std:: functions, a rank on a processor without FMA computed other rows than one with it.
// These are FreeBSD's msun (from Sun's fdlibm, via OpenLibm: third_party/msun), compiled
// without FMA contraction: plain IEEE double operations, nothing chosen by the processor
// (tested by simulating a processor without FMA through glibc's tunables). Each is within one
// ulp of the exact value, atan2 within 1.5 ulp (measured against glibc's long double
// functions, and a review's adversarial search: tests/test_elementary.cpp).
#pragma once

#include <cstddef>

extern "C" {
double vsrobust_msun_sin(double);
double vsrobust_msun_cos(double);
void vsrobust_msun_sincos(double, double*, double*);
double vsrobust_msun_tan(double);
double vsrobust_msun_atan2(double, double);
double vsrobust_msun_asin(double);
double vsrobust_msun_exp(double);
double vsrobust_msun_log(double);
}

namespace vsrobust::elementary {
inline double sin(double x) { return vsrobust_msun_sin(x); }
inline double cos(double x) { return vsrobust_msun_cos(x); }
/// sin(x) and cos(x), to the bit those of sin and cos, with one argument reduction: msun's
/// s_sincos.c from its source written over the number type (msun_sincos.hpp, whose lanes the
/// pixel noise and the pose update use), the C function's bits (tests/test_elementary.cpp).
struct SinCos {
  double s, c;
};
SinCos sincos(double x);
inline double tan(double x) { return vsrobust_msun_tan(x); }
/// msun's atan2 (e_atan2.c, s_atan.c) from its source written over the number type
/// (msun_atan.hpp, whose lanes the path metrics and the axis-angle law use): the C function's
/// bits (tests/test_elementary.cpp).
double atan2(double y, double x);
inline double asin(double x) { return vsrobust_msun_asin(x); }
inline double exp(double x) { return vsrobust_msun_exp(x); }
/// msun's log (e_log.c), from its source written over the number type (msun_log.hpp, whose
/// lanes the decay fit uses: log_n): the C function's bits (tests/test_elementary.cpp).
double log(double x);
/// y[i] = log(x[i]) for i < n (x = y allowed), the same bits, four at a time where the processor
/// has AVX2.
void log_n(const double* x, double* y, std::size_t n);
}  // namespace vsrobust::elementary
