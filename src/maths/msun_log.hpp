// msun's natural logarithm (third_party/msun/e_log.c, __ieee754_log) written once over the number
// type, like the step's stages (step_kernel.hpp): T = double is elementary::log, the library's
// log for one argument; T = a lane vector of K doubles gives K logarithms in one pass (the decay
// fit's ln V, the pixel noise's Box-Muller). Each lane is the C function's operations in its
// order, the branches taken by selection, so every lane has the C function's bits wherever the
// result is not NaN (tests/test_elementary.cpp: on subnormals, 1 and its neighbours, the range
// |f| < 2^-20 and its edges, huge arguments, the special values and random bits, the double,
// two lanes and AVX2's four).
//
// In an unnamed namespace, calling only the compiler's builtins: the header is compiled with
// -mavx2 too (lanes_avx2.cpp; ctest lanes_avx2_internal).
#pragma once

#include "maths/lane_ops.hpp"

namespace {

/// ln x, lane by lane, with msun's bits (e_log.c: x = 2^k (1 + f), sqrt(2)/2 < 1 + f < sqrt(2),
/// ln(1 + f) by its Remez polynomial in s = f / (2 + f), k ln 2 in two parts).
template <class T>
[[gnu::always_inline]] inline T log_of(const T& x_in) {
  using U = Bits<T>;  // 64-bit integers: the high word is bits >> 32, signed (EXTRACT_WORDS)
  constexpr double ln2_hi = 6.93147180369123816490e-01,  // 3fe62e42 fee00000
      ln2_lo = 1.90821492927058770002e-10,               // 3dea39ef 35793c76
      two54 = 1.80143985094819840000e+16,                // 43500000 00000000
      Lg1 = 6.666666666666735130e-01,                    // 3FE55555 55555593
      Lg2 = 3.999999999940941908e-01,                    // 3FD99999 9997FA04
      Lg3 = 2.857142874366239149e-01,                    // 3FD24924 94229359
      Lg4 = 2.222219843214978396e-01,                    // 3FCC71C5 1D8E78AF
      Lg5 = 1.818357216161805012e-01,                    // 3FC74664 96CB03DE
      Lg6 = 1.531383769920937332e-01,                    // 3FC39A09 D078C69F
      Lg7 = 1.479819860511658591e-01;                    // 3FC2F112 DF3E5244
  const U bits_in = __builtin_bit_cast(U, x_in);
  const U hx_in = bits_in >> 32;
  // x < 2^-1022: +-0 (-inf), negative (NaN), else subnormal: scaled up by 2^54
  const auto zero = ((hx_in & 0x7fffffff) | (bits_in & 0xffffffffl)) == 0;
  const auto negative = hx_in < 0;
  const auto subnormal = lane_and(lane_and(hx_in < 0x00100000, lane_not(zero)), lane_not(negative));
  const T x = subnormal ? T(x_in * two54) : x_in;
  const U bits = __builtin_bit_cast(U, x);
  U hx = bits >> 32;
  const auto inf_or_nan = hx >= 0x7ff00000;  // x + x
  U k = subnormal ? U(U{} - 54) : U{};
  k = k + ((hx >> 20) - 1023);
  hx = hx & 0x000fffff;
  const U i = (hx + 0x95f64) & 0x100000;
  // normalise x or x / 2 (SET_HIGH_WORD)
  const T xn = __builtin_bit_cast(T, ((hx | (i ^ 0x3ff00000)) << 32) | (bits & 0xffffffffl));
  k = k + (i >> 20);
  const T f = xn - 1.0;
  // (double) k, exactly (|k| < 2^51): the bits of 1.5 2^52 + k, less 1.5 2^52
  const T dk = __builtin_bit_cast(T, k + 0x4338000000000000l) - 6755399441055744.0;
  const auto k0 = k == 0;
  // The branches as lambdas under ?: a double evaluates the one it takes, as e_log.c does, lanes
  // evaluate both and select.
  const auto near = [&] {  // -2^-20 <= f < 2^-20
    const auto at_one = [&] { return k0 ? T{} : T(dk * ln2_hi + dk * ln2_lo); };
    const auto off_one = [&] {
      const T R = f * f * (0.5 - 0.33333333333333333 * f);
      return k0 ? T(f - R) : T(dk * ln2_hi - ((R - dk * ln2_lo) - f));
    };
    return f == 0.0 ? at_one() : off_one();
  };
  const auto far = [&] {
    const T s = f / (2.0 + f);
    const T z = s * s;
    const U ij = (hx - 0x6147a) | (0x6b851 - hx);
    const T w = z * z;
    const T t1 = w * (Lg2 + w * (Lg4 + w * Lg6));
    const T t2 = z * (Lg1 + w * (Lg3 + w * (Lg5 + w * Lg7)));
    const T R = t2 + t1;
    const auto wide = [&] {
      const T hfsq = 0.5 * f * f;
      return k0 ? T(f - (hfsq - s * (hfsq + R)))
                : T(dk * ln2_hi - ((hfsq - (s * (hfsq + R) + dk * ln2_lo)) - f));
    };
    const auto narrow = [&] {
      return k0 ? T(f - s * (f - R)) : T(dk * ln2_hi - ((s * (f - R) - dk * ln2_lo) - f));
    };
    return ij > 0 ? wide() : narrow();
  };
  const auto finite = [&] { return ((2 + hx) & 0x000fffff) < 3 ? near() : far(); };
  const T r = inf_or_nan ? T(x + x) : finite();
  const auto nan = [&] { return (x_in - x_in) / T{}; };  // (x - x) / 0
  const T rn = any_lane(negative) ? T(negative ? nan() : r) : r;
  return zero ? T{} - kLaneInf : rn;  // -two54 / 0
}

}  // namespace
