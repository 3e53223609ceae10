#include "vsrobust/random.hpp"

#include <Random123/philox.h>

#include <cmath>

#include "maths/elementary.hpp"
#include "maths/noise_kernel.hpp"

namespace vsrobust {

namespace {
double to_open_unit(std::uint64_t x) {
  return (static_cast<double>(x >> 11) + 0.5) * 0x1.0p-53;  // (0, 1), never 0 or 1
}
}  // namespace

std::array<double, 4> uniform4(std::uint64_t seed, std::uint64_t trial, Stream stream,
                               std::uint64_t counter) {
  r123::Philox4x64 g;
  r123::Philox4x64::key_type k = {{seed, trial}};
  r123::Philox4x64::ctr_type c = {{counter, static_cast<std::uint64_t>(stream), 0, 0}};
  const auto r = g(c, k);
  return {to_open_unit(r[0]), to_open_unit(r[1]), to_open_unit(r[2]), to_open_unit(r[3])};
}

std::array<double, 4> normal4(std::uint64_t seed, std::uint64_t trial, Stream stream,
                              std::uint64_t counter) {
  double n[4];
  normal4_of<double>(  // (noise_kernel.hpp: the lanes' normals too)
      true,
      [&](int, double(&u)[4]) {
        const auto draw = uniform4(seed, trial, stream, counter);
        for (int c = 0; c < 4; ++c) u[c] = draw[c];
      },
      n);
  return {n[0], n[1], n[2], n[3]};
}

double CounterRng::uniform() {
  if (left_ == 0) {
    buf_ = uniform4(seed_, trial_, stream_, counter_++);
    left_ = 4;
  }
  return buf_[4 - left_--];
}

double CounterRng::normal() { return normal_quantile(uniform()); }

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

double normal_quantile(double p) {
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,  -2.759285104469687e+02,
                             1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01, -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  if (!(p > 0.0)) return -INFINITY;
  if (!(p < 1.0)) return INFINITY;
  const double plow = 0.02425;
  double x;
  if (p < plow) {
    const double q = std::sqrt(-2 * elementary::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  } else if (p <= 1 - plow) {
    const double q = p - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
  } else {
    const double q = std::sqrt(-2 * elementary::log(1 - p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  // One Halley step on the exact CDF.
  const double e = 0.5 * std::erfc(-x / std::sqrt(2.0)) - p;
  const double u = e * std::sqrt(2 * 3.14159265358979323846) * elementary::exp(x * x / 2);
  return x - u / (1 + x * u / 2);
}

}  // namespace vsrobust
