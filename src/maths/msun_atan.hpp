// msun's atan2 (third_party/msun/e_atan2.c, with s_atan.c's atan) written once over the number
// type, like msun_log.hpp and msun_sincos.hpp: T = double is elementary::atan2; T = a lane vector
// of K doubles gives K of them in one pass (the rotation travelled's angle between quaternions
// every step, the axis-angle law's theta_hat). Each lane is the C functions' operations in their
// order, the branches taken by selection (atan's four reductions one division: its numerator
// and denominator selected), so every lane has the C function's bits wherever the result is not
// NaN (tests/test_elementary.cpp). The special arguments of e_atan2.c (a NaN, x = 1, a zero or
// an infinity) but y = 0 with x > 0 are passed lane by lane to the C function itself.
//
// The thresholds s_atan.c and e_atan2.c test on high words are tested as comparisons of doubles
// (msun_sincos.hpp), so the lanes compare no 64-bit integers (SSE2 has no such comparison).
//
// In an unnamed namespace, calling only the compiler's builtins and msun's atan2 by its C name:
// the header is compiled with -mavx2 too (lanes_avx2.cpp; ctest lanes_avx2_internal).
#pragma once

#include "maths/elementary.hpp"
#include "maths/lane_ops.hpp"
#include "maths/msun_sincos.hpp"

namespace {

/// atan x, lane by lane, with s_atan.c's bits.
template <class T>
[[gnu::always_inline]] inline T atan_of(const T& x_in) {
  constexpr double atanhi[4] = {4.63647609000806093515e-01, 7.85398163397448278999e-01,
                                9.82793723247329054082e-01, 1.57079632679489655800e+00},
                   atanlo[4] = {2.26987774529616870924e-17, 3.06161699786838301793e-17,
                                1.39033110312309984516e-17, 6.12323399573676603587e-17},
                   aT[11] = {3.33333333333329318027e-01, -1.99999999998764832476e-01,
                             1.42857142725034663711e-01, -1.11111104054623557880e-01,
                             9.09088713343650656196e-02, -7.69187620504482999495e-02,
                             6.66107313738753120669e-02, -5.83357013379057348645e-02,
                             4.97687799461593236017e-02, -3.65315727442169155270e-02,
                             1.62858201153657823623e-02};
  const T ax = lane_abs(x_in);
  // |x| < 0.4375 (ix < 0x3fdc0000): x itself into the polynomial (id -1), below 2^-27 x;
  // else |x| reduced by atan(a) + atan((|x| - a) / (1 + a |x|)), a = 0.5, 1, 1.5, inf (id 0-3)
  const auto reduce = lane_not(ax < high_word_double(0x3fdc0000));
  const auto id0 = ax < high_word_double(0x3fe60000), id1 = ax < high_word_double(0x3ff30000),
             id2 = ax < high_word_double(0x40038000);
  const auto reduced = [&] {
    const T num = id0 ? T(2.0 * ax - 1.0) : (id1 ? T(ax - 1.0) : (id2 ? T(ax - 1.5) : T{} - 1.0));
    const T den = id0 ? T(2.0 + ax) : (id1 ? T(ax + 1.0) : (id2 ? T(1.0 + 1.5 * ax) : ax));
    return num / den;
  };
  const T x = any_lane(reduce) ? T(reduce ? reduced() : x_in) : x_in;
  const T z = x * x, w = z * z;
  const T s1 = z * (aT[0] + w * (aT[2] + w * (aT[4] + w * (aT[6] + w * (aT[8] + w * aT[10])))));
  const T s2 = w * (aT[1] + w * (aT[3] + w * (aT[5] + w * (aT[7] + w * aT[9]))));
  const auto pick = [&](const double(&t)[4]) {
    return id0 ? T{} + t[0] : (id1 ? T{} + t[1] : (id2 ? T{} + t[2] : T{} + t[3]));
  };
  const T zr = pick(atanhi) - ((x * (s1 + s2) - pick(atanlo)) - x);
  const T r = reduce ? (x_in < 0.0 ? T(-zr) : zr) : T(x - x * (s1 + s2));
  // |x| >= 2^66: +-(atanhi[3] + atanlo[3]), a NaN x + x; |x| < 2^-27: x
  const T r_huge = x_in < 0.0 ? T{} + (-atanhi[3] - atanlo[3]) : T{} + (atanhi[3] + atanlo[3]);
  const T r1 = ax < high_word_double(0x44100000) ? r : (ax == ax ? r_huge : T(x_in + x_in));
  return ax < high_word_double(0x3e400000) ? x_in : r1;
}

/// atan2(y, x), lane by lane, with e_atan2.c's bits.
template <class T>
[[gnu::always_inline]] inline T atan2_of(const T& y, const T& x) {
  constexpr double pi_o_2 = 1.5707963267948965580E+00, pi = 3.1415926535897931160E+00,
                   pi_lo = 1.2246467991473531772E-16, shift = 0x1.8p52;
  using U = Bits<T>;
  const T ay = lane_abs(y), ax = lane_abs(x);
  // e_atan2.c's special cases: a NaN, x = 1, y = 0, x = 0, an infinity; but y = +-0 with x > 0
  // (a step that did not turn: the rotation travelled's angle), y itself, is taken here
  const auto zero_y = lane_and(y == 0.0, x > 0.0);
  const auto special = lane_and(lane_or(lane_or(lane_not(ay < kLaneInf), lane_not(ax < kLaneInf)),
                                        lane_or(lane_or(x == 1.0, y == 0.0), x == 0.0)),
                                lane_not(zero_y));
  if constexpr (std::is_arithmetic_v<T>)
    if (special) return vsrobust_msun_atan2(y, x);
  // k = (iy - ix) >> 20 of the high words: k > 60 where iy - ix >= 61 2^20, k < -60 where
  // iy - ix < -60 2^20 (the difference, |d| < 2^31, read as a double from 1.5 2^52 + d's bits)
  const U d = (__builtin_bit_cast(U, ay) >> 32) - (__builtin_bit_cast(U, ax) >> 32);
  const T dk = __builtin_bit_cast(T, d + __builtin_bit_cast(U, T{} + shift)) - shift;
  const auto far_above = dk >= 61.0 * 0x1p20;                     // |y / x| > 2^60
  const auto far_below = lane_and(x < 0.0, dk < -60.0 * 0x1p20);  // 0 > |y| / x > -2^-60
  const T z =
      far_above ? T{} + (pi_o_2 + 0.5 * pi_lo) : (far_below ? T{} : atan_of(T(lane_abs(y / x))));
  // by the signs m = 2 sign(x) + sign(y) (far above: x's sign dropped)
  const auto x_neg = lane_and(x < 0.0, lane_not(far_above)), y_neg = y < 0.0;
  const T r0 = x_neg ? (y_neg ? T((z - pi_lo) - pi) : T(pi - (z - pi_lo))) : (y_neg ? T(-z) : z);
  const T r = zero_y ? y : r0;
  if constexpr (!std::is_arithmetic_v<T>) {
    if (!any_lane(special)) return r;
    T out = r;
    for (int l = 0; l < lanes_of<T>(); ++l)
      if (special[l]) out[l] = vsrobust_msun_atan2(y[l], x[l]);
    return out;
  } else {
    return r;
  }
}

}  // namespace
