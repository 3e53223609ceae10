// msun's sincos (third_party/msun/s_sincos.c with e_rem_pio2.c's reduction up to 2^20 pi/2)
// written once over the number type, like msun_log.hpp: T = double is elementary::sincos, the
// library's sine and cosine of one argument; T = a lane vector of K doubles gives K of them in
// one pass (the pixel noise's Box-Muller, the pose update's closed forms). Each lane is the C
// function's operations in its order, the branches taken by selection, so every lane has the C
// function's bits wherever the result is not NaN (tests/test_elementary.cpp: around the
// multiples of pi/4, the thresholds of the reduction, the tiny and the huge, the special
// values and random bits, the double, two lanes and four). Arguments of 2^20 pi/2 and more
// (Payne-Hanek's reduction, e_rem_pio2.c's large case) are passed lane by lane to the C
// function itself.
//
// The thresholds e_rem_pio2.c tests on the high word of |x| are tested here as comparisons of
// |x| with a double (ix <= H where |x| < the double of high word H + 1), and the quadrant is read
// from the double's bits, so the lanes compare no 64-bit integers (SSE2 has no such comparison).
//
// In an unnamed namespace, calling only the compiler's builtins and msun's sincos by its C name:
// the header is compiled with -mavx2 too (lanes_avx2.cpp; ctest lanes_avx2_internal).
#pragma once

#include "maths/elementary.hpp"
#include "maths/lane_ops.hpp"

namespace {

/// The double whose high word is h and low word zero.
constexpr double high_word_double(unsigned long h) { return __builtin_bit_cast(double, h << 32); }

/// s = sin x, c = cos x, lane by lane, with msun's bits.
template <class T>
[[gnu::always_inline]] inline void sincos_of(const T& x, T& s, T& c) {
  using U = Bits<T>;
  constexpr double half = 5.00000000000000000000e-01,
                   S1 = -1.66666666666666324348e-01,  // 0xBFC55555, 0x55555549
      S2 = 8.33333333332248946124e-03,                // 0x3F811111, 0x1110F8A6
      S3 = -1.98412698298579493134e-04,               // 0xBF2A01A0, 0x19C161D5
      S4 = 2.75573137070700676789e-06,                // 0x3EC71DE3, 0x57B1FE7D
      S5 = -2.50507602534068634195e-08,               // 0xBE5AE5E6, 0x8A2B9CEB
      S6 = 1.58969099521155010221e-10,                // 0x3DE5D93A, 0x5ACFD57C
      C1 = 4.16666666666666019037e-02,                // 0x3FA55555, 0x5555554C
      C2 = -1.38888888888741095749e-03,               // 0xBF56C16C, 0x16C15177
      C3 = 2.48015872894767294178e-05,                // 0x3EFA01A0, 0x19CB1590
      C4 = -2.75573143513906633035e-07,               // 0xBE927E4F, 0x809C52AD
      C5 = 2.08757232129817482790e-09,                // 0x3E21EE9E, 0xBDB4B1C4
      C6 = -1.13596475577881948265e-11,               // 0xBDA8FAE9, 0xBE8838D4
      invpio2 = 6.36619772367581382433e-01,           // 0x3FE45F30, 0x6DC9C883
      pio2_1 = 1.57079632673412561417e+00,            // 0x3FF921FB, 0x54400000
      pio2_1t = 6.07710050650619224932e-11,           // 0x3DD0B461, 0x1A626331
      pio2_2 = 6.07710050630396597660e-11,            // 0x3DD0B461, 0x1A600000
      pio2_2t = 2.02226624879595063154e-21,           // 0x3BA3198A, 0x2E037073
      pio2_3 = 2.02226624871116645580e-21,            // 0x3BA3198A, 0x2E000000
      pio2_3t = 8.47842766036889956997e-32,           // 0x397B839A, 0x252049C1
      shift = 0x1.8p52;                               // rint by 1.5 2^52 (round to nearest)
  const T ax = lane_abs(x);
  // __kernel_sincos(x, y, iy): the cosine the same for iy 0 and 1, the sine by iy
  const auto kernel = [](const T& x, const T& y, bool iy, T& ks, T& kc) {
    const T z = x * x, w = z * z;
    T r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    const T hz = 0.5 * z;
    T v = 1.0 - hz;
    kc = v + (((1.0 - v) - hz) + (z * r - x * y));
    r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    v = z * x;
    ks = iy ? T(x - ((z * (half * y - v * r) - y) - v * S1)) : T(x + v * (S1 + z * r));
  };
  // |x| ~< pi/4 (ix <= 0x3fe921fb): the kernel on x, or below 2^-27 (ix < 0x3e46a09e) x and 1
  const auto small = ax < high_word_double(0x3fe921fc);
  const auto reduced = [&](T& rs, T& rc) {
    // e_rem_pio2.c: n and y0 + y1 = x - n pi/2. Up to 9 pi/4 (ix <= 0x401c463b) n is set by
    // the thresholds and one round of pi/2 = pio2_1 + pio2_1t suffices, except near pi/2, pi,
    // 3 pi/2 and 2 pi (the high words 0x3ff921fb, 0x400921fb, 0x4012d97c, 0x401921fb), which
    // take the medium case as the rest: n = rint(x 2 / pi), a second and a third round where
    // y0 lost 16 and 49 bits. (The n of the first case times pio2_1 and pio2_1t, as e_rem_pio2.c
    // writes 2 * pio2_1 and 3 * pio2_1t, and the medium case's fn * pio2_1, are the same
    // operations: the first case is the medium one's first round with that n.)
    const auto near_multiple = [&ax](unsigned long h) {
      return lane_and(ax >= high_word_double(h), ax < high_word_double(h + 1));
    };
    const auto medium =
        lane_or(lane_or(lane_or(near_multiple(0x3ff921fb), near_multiple(0x400921fb)),
                        lane_or(near_multiple(0x4012d97c), near_multiple(0x401921fb))),
                ax >= high_word_double(0x401c463c));
    const T n_first = ax < high_word_double(0x4002d97d)
                          ? T{} + 1.0
                          : (ax < high_word_double(0x400f6a7b)
                                 ? T{} + 2.0
                                 : (ax < high_word_double(0x4015fdbd) ? T{} + 3.0 : T{} + 4.0));
    const T fn_medium = (x * invpio2 + shift) - shift;
    const T fn = medium ? fn_medium : (x > 0.0 ? n_first : T(-n_first));
    T r = x - fn * pio2_1, w = fn * pio2_1t;
    T y0 = r - w;
    // i = j - (the exponent of y0) > 16, j the exponent of x: |y0| < 2^(j - 16) (biased)
    const U j = __builtin_bit_cast(U, ax) >> 52;
    const auto lost = [&j](const T& y, int bits) {
      return lane_abs(y) < __builtin_bit_cast(T, (j - bits) << 52);
    };
    const auto second = lane_and(medium, lost(y0, 16));
    if (any_lane(second)) {
      T t = r;
      const T w2 = fn * pio2_2, r2 = t - w2;
      const T ww2 = fn * pio2_2t - ((t - r2) - w2);
      const T y02 = r2 - ww2;
      const auto third = lane_and(second, lost(y02, 49));
      const T w3 = fn * pio2_3, r3 = r2 - w3;
      const T ww3 = fn * pio2_3t - ((r2 - r3) - w3);
      const T y03 = r3 - ww3;
      r = third ? r3 : (second ? r2 : r);
      w = third ? ww3 : (second ? ww2 : w);
      y0 = third ? y03 : (second ? y02 : y0);
    }
    const T y1 = (r - y0) - w;
    T ks, kc;
    kernel(y0, y1, true, ks, kc);
    // n & 3 (n = (int) fn, two's complement for a negative n) from fn + 1.5 2^52's low bits
    const T q = __builtin_bit_cast(T, (__builtin_bit_cast(U, fn + shift) & 3) |
                                          __builtin_bit_cast(U, T{} + shift)) -
                shift;
    const auto odd = lane_or(q == 1.0, q == 3.0);
    rs = odd ? kc : ks;
    rc = odd ? ks : kc;
    rs = q >= 2.0 ? T(-rs) : rs;
    rc = lane_or(q == 1.0, q == 2.0) ? T(-rc) : rc;
  };
  const auto at_most_pio4 = [&](T& rs, T& rc) {
    kernel(x, T{}, false, rs, rc);
    const auto tiny = ax < high_word_double(0x3e46a09e);
    rs = tiny ? x : rs;
    rc = tiny ? T{} + 1.0 : rc;
  };
  // The branches as lambdas: a double takes the one it needs, as s_sincos.c does, lanes compute
  // what some lane needs and select.
  if constexpr (std::is_arithmetic_v<T>) {
    if (small) return at_most_pio4(s, c);
    if (!(ax < kLaneInf)) {  // Inf or NaN: NaN
      s = c = x - x;
      return;
    }
    if (!(ax < high_word_double(0x413921fb))) return vsrobust_msun_sincos(x, &s, &c);
    return reduced(s, c);
  } else {
    T s1{}, c1{}, s2{}, c2{};
    if (any_lane(small)) at_most_pio4(s1, c1);
    const auto finite = ax < kLaneInf;
    const auto large = and_not(finite, ax < high_word_double(0x413921fb));
    if (!all_lanes(small)) reduced(s2, c2);
    s = small ? s1 : s2;
    c = small ? c1 : c2;
    s = finite ? s : T(x - x);
    c = finite ? c : T(x - x);
    if (any_lane(large))
      for (int l = 0; l < lanes_of<T>(); ++l)
        if (large[l]) {
          double sl, cl;
          vsrobust_msun_sincos(x[l], &sl, &cl);
          s[l] = sl, c[l] = cl;
        }
  }
}

}  // namespace
