// The elementary functions of the rows (src/maths/elementary.hpp: msun, nothing chosen by the
// processor): within one ulp of the exact value (atan2 1.5), measured against glibc's long double
// functions (64-bit significands, 11 bits beyond a double's); IEEE special values; sincos the
// same bits as sin and cos; log, sincos, atan and atan2 written over the number type
// (msun_log.hpp, msun_sincos.hpp, msun_atan.hpp) the C functions' bits on a double and in lanes;
// the pixels' quantization std::round's. That the rows do not move with glibc's processor-dependent
// code is the ctest regression_digests_sse2 (tests/CMakeLists.txt).
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "maths/elementary.hpp"
#include "maths/msun_atan.hpp"
#include "maths/msun_sincos.hpp"
#include "maths/step_kernel.hpp"
#include "test_util.hpp"

using namespace vsrobust;
using namespace vsrobust::test;

extern "C" double vsrobust_msun_atan(double);  // (s_atan.c: the reference of atan_of)

namespace {

// The error of y against the reference r in units of the last place where r lies: the spacing
// of the doubles below the double nearest r when r lies just under a power of two (the smaller
// of the two spacings around it).
double ulp_error(double y, long double r) {
  const double rd = std::abs(static_cast<double>(r));
  const double ulp = std::min(std::nextafter(rd, kInf) - rd, rd - std::nextafter(rd, 0.0));
  return static_cast<double>(std::abs(static_cast<long double>(y) - r) / ulp);
}

struct Range {
  double lo, hi;
  bool log_uniform;  // magnitudes spread over decades, both signs
};

std::vector<double> samples(const Range& r, int n, std::uint64_t seed) {
  std::mt19937_64 g(seed);
  std::vector<double> x;
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < n; ++i) {
    if (r.log_uniform) {
      const double m = std::exp(std::log(r.lo) + u(g) * (std::log(r.hi) - std::log(r.lo)));
      x.push_back(u(g) < 0.5 ? -m : m);
    } else {
      x.push_back(r.lo + u(g) * (r.hi - r.lo));
    }
  }
  return x;
}

double worst_error(const std::function<double(double)>& f,
                   const std::function<long double(long double)>& ref, const Range& r) {
  double worst = 0;
  for (double x : samples(r, 20000, 7)) {
    const long double e = ref(static_cast<long double>(x));
    if (!std::isfinite(static_cast<double>(e))) continue;
    worst = std::max(worst, ulp_error(f(x), e));
  }
  return worst;
}
}  // namespace

TEST_CASE("msun's sin, cos, tan are within one ulp, from tiny arguments to 1e300 (Payne-Hanek)",
          "[elementary]") {
  for (const Range& r : {Range{-4, 4, false}, Range{1e-300, 1e-5, true}, Range{1, 1e6, true},
                         Range{1e6, 1e22, true}, Range{1e22, 1e300, true}}) {
    INFO("range [" << r.lo << ", " << r.hi << "]");
    CHECK(worst_error(
              elementary::sin, [](long double x) { return std::sin(x); }, r) < 1.0);
    CHECK(worst_error(
              elementary::cos, [](long double x) { return std::cos(x); }, r) < 1.0);
    CHECK(worst_error(
              elementary::tan, [](long double x) { return std::tan(x); }, r) < 1.0);
  }
}

TEST_CASE("msun's sincos gives the bits of its sin and cos", "[elementary]") {
  for (const Range& r : {Range{-10, 10, false}, Range{1e-300, 1e300, true}})
    for (double x : samples(r, 20000, 3)) {
      const auto sc = elementary::sincos(x);
      CHECK(same_bits(sc.s, elementary::sin(x)));
      CHECK(same_bits(sc.c, elementary::cos(x)));
    }
  for (double x : {0.0, -0.0, kInf, -kInf, kNaN, 1e-310}) {
    const auto sc = elementary::sincos(x);
    CHECK((same_bits(sc.s, elementary::sin(x)) || (std::isnan(sc.s) && std::isnan(x + kInf))));
    CHECK((same_bits(sc.c, elementary::cos(x)) || (std::isnan(sc.c) && std::isnan(x + kInf))));
  }
}

TEST_CASE("msun's asin, exp and log are within one ulp, atan2 within 1.5, over their domains",
          "[elementary]") {
  const auto asin_ref = [](long double x) { return std::asin(x); };
  const auto exp_ref = [](long double x) { return std::exp(x); };
  for (const Range& r : {Range{-1, 1, false}, Range{1e-300, 1, true}}) {
    INFO("asin on [" << r.lo << ", " << r.hi << "]");
    CHECK(worst_error(elementary::asin, asin_ref, r) < 1.0);
  }
  for (const Range& r : {Range{-745, 709, false}, Range{1e-300, 700, true}}) {
    INFO("exp on [" << r.lo << ", " << r.hi << "]");
    CHECK(worst_error(elementary::exp, exp_ref, r) < 1.0);
  }
  CHECK(worst_error([](double x) { return elementary::log(std::abs(x)); },
                    [](long double x) { return std::log(std::abs(x)); },
                    Range{1e-320, 1e308, true}) < 1.0);
  CHECK(worst_error([](double x) { return elementary::log(x); },
                    [](long double x) { return std::log(x); }, Range{0.5, 2, false}) < 1.0);
  // atan2 over angles all round and magnitudes far apart.
  std::mt19937_64 g(5);
  std::uniform_real_distribution<double> u(-1, 1), e(-300, 300);
  double worst = 0;
  for (int i = 0; i < 20000; ++i) {
    const double y_mantissa = u(g), y = y_mantissa * std::pow(10.0, e(g) / 10);
    const double x_mantissa = u(g), x = x_mantissa * std::pow(10.0, e(g) / 10);
    worst = std::max(
        worst, ulp_error(elementary::atan2(y, x),
                         std::atan2(static_cast<long double>(y), static_cast<long double>(x))));
  }
  // msun's atan2 claims no bound. Where y/x lies just above a power of two and the result just
  // below one, the rounding of y/x adds about an ulp to atan's own error: 1.48 ulp at the
  // worst argument a review's adversarial search found (with 300-bit references; glibc's
  // atan2 is correctly rounded there). 1.5 is the bound tested, on random arguments and on it.
  CHECK(worst < 1.5);
  const double hy = -0x1.004383fe931bcp-3, hx = 0x1.fffcc8497a936p+0;
  const double hard =
      ulp_error(elementary::atan2(hy, hx),
                std::atan2(static_cast<long double>(hy), static_cast<long double>(hx)));
  CHECK(hard > 1.0);  // (the case is the hard one: above an ulp)
  CHECK(hard < 1.5);
}

TEST_CASE("msun's functions keep IEEE 754's special values", "[elementary]") {
  const double pi = 3.141592653589793, half_pi = 1.5707963267948966;
  CHECK(same_bits(elementary::sin(0.0), 0.0));
  CHECK(same_bits(elementary::sin(-0.0), -0.0));
  CHECK(elementary::cos(0.0) == 1.0);
  CHECK(same_bits(elementary::tan(-0.0), -0.0));
  CHECK(std::isnan(elementary::sin(kInf)));
  CHECK(std::isnan(elementary::cos(-kInf)));
  CHECK(std::isnan(elementary::sin(kNaN)));
  CHECK(same_bits(elementary::atan2(0.0, 1.0), 0.0));
  CHECK(same_bits(elementary::atan2(-0.0, 1.0), -0.0));
  CHECK(elementary::atan2(0.0, -0.0) == pi);
  CHECK(elementary::atan2(-0.0, -1.0) == -pi);
  CHECK(elementary::atan2(1.0, 0.0) == half_pi);
  CHECK(elementary::atan2(kInf, kInf) == 0.7853981633974483);
  CHECK(std::isnan(elementary::atan2(kNaN, 1.0)));
  CHECK(elementary::asin(1.0) == half_pi);
  CHECK(same_bits(elementary::asin(-0.0), -0.0));
  CHECK(std::isnan(elementary::asin(1.0000000000000002)));
  CHECK(elementary::exp(0.0) == 1.0);
  CHECK(elementary::exp(kInf) == kInf);
  CHECK(same_bits(elementary::exp(-kInf), 0.0));
  CHECK(elementary::exp(710.0) == kInf);
  CHECK(elementary::exp(-746.0) == 0.0);
  CHECK(std::isnan(elementary::exp(kNaN)));
  CHECK(elementary::log(1.0) == 0.0);
  CHECK(elementary::log(0.0) == -kInf);
  CHECK(elementary::log(-0.0) == -kInf);
  CHECK(std::isnan(elementary::log(-1.0)));
  CHECK(elementary::log(kInf) == kInf);
  CHECK(elementary::log(std::exp(1.0)) == 1.0);
}

TEST_CASE(
    "msun's log written over the number type: the C function's bits, on a double and in lanes",
    "[elementary]") {
  // elementary::log (the template on a double) and log_n (four lanes with AVX2, else the
  // double) against e_log.c's vsrobust_msun_log, bit for bit (NaN where it is
  // NaN), on the arguments where its branches change: subnormals, 1 and its neighbours, the
  // edges of |f| < 2^-20, of the normalisation at sqrt(2)/2 and of the polynomial's two
  // forms, huge arguments, IEEE's special values, and random bit patterns.
  std::vector<double> x = {0.0,
                           -0.0,
                           -1.0,
                           kInf,
                           -kInf,
                           kNaN,
                           -kNaN,
                           1.0,
                           2.0,
                           0.5,
                           std::numeric_limits<double>::denorm_min(),
                           std::numeric_limits<double>::min(),
                           std::nextafter(std::numeric_limits<double>::min(), 0.0),
                           std::numeric_limits<double>::max(),
                           1e-300,
                           1e300};
  const auto around = [&x](double c, int n) {
    double lo = c, hi = c;
    for (int j = 0; j < n; ++j) {
      x.push_back(lo = std::nextafter(lo, 0.0));
      x.push_back(hi = std::nextafter(hi, kInf));
    }
  };
  around(1.0, 2000);
  for (const double c : {1 + 0x1p-20, 1 - 0x1p-20, 1 + 0x1p-21, 1 - 0x1p-21, std::sqrt(0.5),
                         std::sqrt(2.0), 2 * std::sqrt(2.0), 0x1p-1022 * std::sqrt(2.0)})
    around(c, 200);
  for (int j = -64; j <= 64; ++j) x.push_back(1 + j * 0x1p-24);
  std::mt19937_64 g(31);
  const auto from_bits = [](std::uint64_t b) {
    double d;
    std::memcpy(&d, &b, sizeof d);
    return d;
  };
  // the polynomial's two forms change at high words 0x6147a and 0x6b851 of the mantissa
  for (const std::uint64_t hi : {0x6147aull, 0x6b851ull})
    for (std::uint64_t d = hi - 3; d <= hi + 3; ++d)
      for (const std::uint64_t e : {0x3feull, 0x3ffull, 0x400ull, 0x001ull, 0x7feull})
        x.push_back(from_bits((e << 52) | (d << 32) | (g() & 0xffffffffull)));
  for (int i = 0; i < 20000; ++i) x.push_back(from_bits(g() & 0x800fffffffffffffull));  // subnormal
  for (int i = 0; i < 200000; ++i) x.push_back(from_bits(g()));
  std::uniform_real_distribution<double> open_unit(0, 1);  // Box-Muller's arguments
  for (int i = 0; i < 20000; ++i) x.push_back(open_unit(g));
  std::vector<double> y(x.size());
  elementary::log_n(x.data(), y.data(), x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double r = vsrobust_msun_log(x[i]);
    INFO("x = " << x[i] << " (" << std::hexfloat << x[i] << ")");
    REQUIRE(test::same_bits_or_nan(elementary::log(x[i]), r));
    REQUIRE(test::same_bits_or_nan(y[i], r));
  }
  // in place, and every remainder of four
  for (std::size_t n = 0; n < 9; ++n) {
    std::vector<double> z(x.begin() + 20, x.begin() + 20 + static_cast<std::ptrdiff_t>(n));
    elementary::log_n(z.data(), z.data(), n);
    for (std::size_t i = 0; i < n; ++i)
      REQUIRE(test::same_bits_or_nan(z[i], vsrobust_msun_log(x[20 + i])));
  }
}

TEST_CASE(
    "msun's sincos written over the number type: the C function's bits, on a double and in lanes",
    "[elementary]") {
  // elementary::sincos (sincos_of on a double) and sincos_of on two and four lanes against
  // s_sincos.c's vsrobust_msun_sincos, bit for bit (NaN where it is NaN): around the multiples
  // of pi/4 (the reduction's quadrants), at the high words where e_rem_pio2.c's cases change
  // (pi/4, 3 pi/4, 5 pi/4, 7 pi/4, 9 pi/4, the multiples of pi/2 it sends to the medium case,
  // 2^20 pi/2 where Payne-Hanek's reduction starts, 2^-27), the special values, Box-Muller's
  // arguments 2 pi u, the pose update's small angles, and random bit patterns.
  std::vector<double> x = {0.0,
                           -0.0,
                           1e-310,
                           -1e-310,
                           kInf,
                           -kInf,
                           kNaN,
                           -kNaN,
                           1e300,
                           -1e300,
                           1.6e6,
                           1.7e6,
                           std::numeric_limits<double>::max()};
  for (int k = -40; k <= 40; ++k) {
    double lo = k * 0.78539816339744830962, hi = lo;
    for (int j = 0; j < 300; ++j) {
      x.push_back(lo = std::nextafter(lo, -kInf));
      x.push_back(hi = std::nextafter(hi, kInf));
    }
  }
  std::mt19937_64 g(37);
  const auto from_bits = [](std::uint64_t b) {
    double d;
    std::memcpy(&d, &b, sizeof d);
    return d;
  };
  for (const std::uint64_t h :
       {0x3fe921fbull, 0x3fe921fcull, 0x3e46a09eull, 0x3e46a09dull, 0x4002d97cull, 0x4002d97dull,
        0x400f6a7aull, 0x400f6a7bull, 0x4015fdbcull, 0x4015fdbdull, 0x401c463bull, 0x401c463cull,
        0x3ff921fbull, 0x400921fbull, 0x4012d97cull, 0x401921fbull, 0x413921faull, 0x413921fbull})
    for (int i = 0; i < 1000; ++i) {
      const double d = from_bits((h << 32) | (g() & 0xffffffffull));
      x.push_back(d);
      x.push_back(-d);
    }
  // the doubles nearest n pi/2 up to 2^20 pi/2, where the reduction loses the most bits (its
  // second and third rounds)
  std::uniform_int_distribution<int> multiple(1, 1 << 20);
  const long double pio2 = 1.570796326794896619231321691639751442L;
  for (int i = 0; i < 20000; ++i) {
    const double d = static_cast<double>(static_cast<long double>(multiple(g)) * pio2);
    for (const double e : {d, std::nextafter(d, kInf), std::nextafter(d, 0.0)}) {
      x.push_back(e);
      x.push_back(-e);
    }
  }
  std::uniform_real_distribution<double> unit(0, 1), wide(-2e6, 2e6), turn(-20, 20);
  for (int i = 0; i < 50000; ++i) {
    x.push_back(6.283185307179586476925 * unit(g));
    x.push_back(wide(g));
    x.push_back(turn(g));
    x.push_back(1e-5 * turn(g));
  }
  for (int i = 0; i < 100000; ++i) x.push_back(from_bits(g()));
  while (x.size() % 4 != 0) x.push_back(1.0);
  for (std::size_t i = 0; i < x.size(); i += 4) {
    const Lane<4> x4{x[i], x[i + 1], x[i + 2], x[i + 3]};
    const Lane<2> x2{x[i], x[i + 1]};
    Lane<4> s4, c4;
    Lane<2> s2, c2;
    sincos_of(x4, s4, c4);
    sincos_of(x2, s2, c2);
    for (int l = 0; l < 4; ++l) {
      double s, c;
      vsrobust_msun_sincos(x[i + l], &s, &c);
      const auto d = elementary::sincos(x[i + l]);
      INFO("x = " << x[i + l] << " (" << std::hexfloat << x[i + l] << ")");
      REQUIRE(test::same_bits_or_nan(d.s, s));
      REQUIRE(test::same_bits_or_nan(d.c, c));
      REQUIRE(test::same_bits_or_nan(s4[l], s));
      REQUIRE(test::same_bits_or_nan(c4[l], c));
      if (l < 2) {
        REQUIRE(test::same_bits_or_nan(s2[l], s));
        REQUIRE(test::same_bits_or_nan(c2[l], c));
      }
    }
  }
}

TEST_CASE("quantized: std::round's bits (halfway away from zero), on a double and in lanes",
          "[elementary]") {
  std::vector<double> x = {0.0,
                           -0.0,
                           0.5,
                           -0.5,
                           1.5,
                           -1.5,
                           2.5,
                           -2.5,
                           0.49999999999999994,
                           -0.49999999999999994,
                           4503599627370495.5,
                           -4503599627370495.5,
                           0x1p52,
                           0x1p52 + 1,
                           0x1p53,
                           kInf,
                           -kInf,
                           kNaN,
                           1e300,
                           1e-310};
  std::mt19937_64 g(41);
  std::uniform_real_distribution<double> pixels(-2000, 2000);
  for (int i = 0; i < 100000; ++i) x.push_back(pixels(g));
  for (int i = -4000; i <= 4000; ++i) {  // the halves and their neighbours
    const double h = 0.5 * i;
    x.push_back(h);
    x.push_back(std::nextafter(h, kInf));
    x.push_back(std::nextafter(h, -kInf));
  }
  for (int i = 0; i < 100000; ++i) {
    const std::uint64_t b = g();
    double d;
    std::memcpy(&d, &b, sizeof d);
    x.push_back(d);
  }
  while (x.size() % 4 != 0) x.push_back(0.0);
  for (std::size_t i = 0; i < x.size(); i += 4) {
    const Lane<4> q4 = quantized(Lane<4>{x[i], x[i + 1], x[i + 2], x[i + 3]});
    for (int l = 0; l < 4; ++l) {
      INFO("x = " << std::hexfloat << x[i + l]);
      REQUIRE(test::same_bits_or_nan(quantized(x[i + l]), std::round(x[i + l])));
      REQUIRE(test::same_bits_or_nan(q4[l], std::round(x[i + l])));
    }
  }
}

TEST_CASE(
    "msun's atan and atan2 written over the number type: the C functions' bits, on a double and "
    "in lanes",
    "[elementary]") {
  // atan_of and atan2_of (elementary::atan2 on a double) on a double, two and four lanes against
  // s_atan.c's and e_atan2.c's functions, bit for bit (NaN where it is NaN): atan at the high
  // words where its reductions change (7/16, 11/16, 19/16, 39/16, 2^66, 2^-27) and on random
  // bits; atan2 on pairs whose ratio crosses 2^60 and 2^-60 (its k thresholds, on both signs of
  // x), the special values (NaN, x = 1, zeros, infinities), the rotation travelled's norms
  // (y >= 0 small, x near 2) and random pairs.
  std::mt19937_64 g(43);
  const auto from_bits = [](std::uint64_t b) {
    double d;
    std::memcpy(&d, &b, sizeof d);
    return d;
  };
  std::vector<double> a = {0.0, -0.0, 1e-310, -1e-310, kInf, -kInf, kNaN, 1.0, -1.0, 1e300};
  for (const std::uint64_t h :
       {0x3fdc0000ull, 0x3fe60000ull, 0x3ff30000ull, 0x40038000ull, 0x44100000ull, 0x3e400000ull})
    for (int i = 0; i < 1000; ++i)
      for (const std::uint64_t w : {h, h - 1}) {
        const double d = from_bits((w << 32) | (g() & 0xffffffffull));
        a.push_back(d);
        a.push_back(-d);
      }
  for (int i = 0; i < 100000; ++i) a.push_back(from_bits(g()));
  std::uniform_real_distribution<double> wide(-5, 5), unit(0, 1);
  for (int i = 0; i < 100000; ++i) a.push_back(wide(g));
  while (a.size() % 4 != 0) a.push_back(0.5);
  for (std::size_t i = 0; i < a.size(); i += 4) {
    const Lane<4> r4 = atan_of(Lane<4>{a[i], a[i + 1], a[i + 2], a[i + 3]});
    for (int l = 0; l < 4; ++l) {
      INFO("atan x = " << std::hexfloat << a[i + l]);
      REQUIRE(test::same_bits_or_nan(atan_of(a[i + l]), vsrobust_msun_atan(a[i + l])));
      REQUIRE(test::same_bits_or_nan(r4[l], vsrobust_msun_atan(a[i + l])));
    }
  }
  std::vector<double> y, x;
  const auto pair = [&](double yi, double xi) { y.push_back(yi), x.push_back(xi); };
  for (const double s : {0.0, -0.0, 1.0, -1.0, 1e-310, kInf, -kInf, kNaN})
    for (const double t : {0.0, -0.0, 1.0, -1.0, 2.0, -3.0, 1e-310, kInf, -kInf, kNaN}) pair(s, t);
  for (int i = 0; i < 20000; ++i) {
    const double xi = wide(g), e = std::ldexp(1.0 + unit(g), (i % 9) - 4);
    for (const int k : {59, 60, 61, 62, -59, -60, -61, -62}) {  // the ratio about 2^k
      pair(std::ldexp(e, k) * (i % 2 ? 1 : -1), xi);
      pair(std::ldexp(std::abs(xi), k), -e);
    }
    pair(1e-3 * unit(g), 2.0 - 1e-6 * unit(g));  // the rotation travelled's norms
    pair(wide(g), wide(g));
    pair(wide(g), 1.0);
    pair(from_bits(g()), from_bits(g()));
  }
  while (x.size() % 4 != 0) pair(1.0, 2.0);
  for (std::size_t i = 0; i < x.size(); i += 4) {
    const Lane<4> r4 = atan2_of(Lane<4>{y[i], y[i + 1], y[i + 2], y[i + 3]},
                                Lane<4>{x[i], x[i + 1], x[i + 2], x[i + 3]});
    const Lane<2> r2 = atan2_of(Lane<2>{y[i], y[i + 1]}, Lane<2>{x[i], x[i + 1]});
    for (int l = 0; l < 4; ++l) {
      const double r = vsrobust_msun_atan2(y[i + l], x[i + l]);
      INFO("atan2 y = " << std::hexfloat << y[i + l] << ", x = " << x[i + l]);
      REQUIRE(test::same_bits_or_nan(elementary::atan2(y[i + l], x[i + l]), r));
      REQUIRE(test::same_bits_or_nan(r4[l], r));
      if (l < 2) REQUIRE(test::same_bits_or_nan(r2[l], r));
    }
  }
}
