// The loop step's stages written once, over a lane type (docs/performance.md, "The whole step
// in lanes"): the scalar loop (src/maths/homography.cpp, src/loop/estimator.cpp) runs them on the
// lanes of one trial, the sweep's lanes (lanes.hpp, lanes_step.hpp) on K trials at once, and both
// are the same source, so the same IEEE operations in the same written order: a lane's result is
// the scalar one's bits wherever it is not NaN (tests/test_lanes.cpp, tests/test_lanes_step.cpp
// and the regression digests on every path check it).
//
// The number types and their operations are lane_ops.hpp's.
//
// Everything is in an unnamed namespace and calls only the compiler's builtins: the header is
// compiled for the build's baseline and, through lanes_avx2.cpp, with -mavx2, and each
// translation unit must keep its own code (an inline function with external linkage would be
// a weak symbol the linker may pick for the other instruction set's callers: ctest
// lanes_avx2_internal checks the AVX2 object's symbols).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <utility>

#include "maths/elementary.hpp"
#include "maths/lane_ops.hpp"
#include "maths/msun_atan.hpp"
#include "maths/msun_sincos.hpp"
#include "vsrobust/random.hpp"

namespace {

// ---------------------------------------------------------------------------------------------
// 3x3 products, row-major, in one written order: Eigen 3.4's for a fixed 3x3 product with SSE2
// packets (rows 0 and 1: (a + b) + c; row 2: a + (b + c)), the order the scalar loop has always
// had. The operands are numbers of type T or constants (double) shared by every lane.

/// Entry k (row-major) of a 3x3 matrix: of an array of 9, or (the scalar callers') of an Eigen
/// matrix, read in place.
template <class M>
inline decltype(auto) entry(const M& m, int k) {
  if constexpr (std::is_array_v<M>)
    return m[k];
  else
    return m(k / 3, k % 3);
}

/// r = M x.
template <class TM, class TX, class T>
inline void mat_vec(const TM& M, const TX& x0, const TX& x1, const TX& x2, T (&r)[3]) {
  const auto m = [&M](int k) -> decltype(auto) { return entry(M, k); };
  r[0] = (m(0) * x0 + m(1) * x1) + m(2) * x2;
  r[1] = (m(3) * x0 + m(4) * x1) + m(5) * x2;
  r[2] = m(6) * x0 + (m(7) * x1 + m(8) * x2);
}
/// C = A B.
template <class TA, class TB, class T>
inline void mat_mat(const TA& A, const TB& B, T (&C)[9]) {
  for (int j = 0; j < 3; ++j) {
    T c[3];
    mat_vec(A, entry(B, j), entry(B, 3 + j), entry(B, 6 + j), c);
    C[j] = c[0], C[3 + j] = c[1], C[6 + j] = c[2];
  }
}
/// adj(A): the transposed cofactor matrix, A adj(A) = det(A) I.
template <class T>
inline void adjugate_of(const T (&A)[9], T (&C)[9]) {
  C[0] = A[4] * A[8] - A[5] * A[7];
  C[1] = A[2] * A[7] - A[1] * A[8];
  C[2] = A[1] * A[5] - A[2] * A[4];
  C[3] = A[5] * A[6] - A[3] * A[8];
  C[4] = A[0] * A[8] - A[2] * A[6];
  C[5] = A[2] * A[3] - A[0] * A[5];
  C[6] = A[3] * A[7] - A[4] * A[6];
  C[7] = A[1] * A[6] - A[0] * A[7];
  C[8] = A[0] * A[4] - A[1] * A[3];
}

// ---------------------------------------------------------------------------------------------
// The step's constants, written once for both codes.

/// Below this |det[u, x, (R_hat - I) x]| the branch of u_hat is not resolvable (theta near 0 or
/// pi): it is not counted as a flip, and the sign policy's continuity does not follow it.
constexpr double kSignResolvable = 1e-6;
/// A vanishing point whose image has |w| below this (relative) lies at infinity in the image.
constexpr double kAtInfinity = 1e-12;
/// A similarity defect of R_hat above this is not rounding: a noisy R_hat (estimate_quaternion).
constexpr double kSimilarRounding = 1e-9;
/// The SE(3) exponential's coefficients by their Taylor series below theta^2 < this, where the
/// closed forms lose digits to cancellation.
constexpr double kExpSeriesBelow = 1e-6;

/// x^(-1/3) (inverse_cbrt_of, below):
/// the polynomial in t = m - 1.5 of the mantissa m in [1, 2), in Estrin's form,
/// (c0 + c1 t) + t^2 ((c2 + c3 t) + t^2 (c4 + c5 t)), and 2^(-r/3) for the exponent's
/// remainder r = 0, 1, 2.
constexpr double kInvCbrtPoly[6] = {0.8735853022243518,   -0.19413388848724228,
                                    0.08593456726489894,  -0.0444972432053736,
                                    0.028417109432053726, -0.016615782503933904};
constexpr double kInvCbrtOf2ToR[3] = {1.0, 0.79370052598409973738, 0.62996052494743658238};

/// |w_z| <= kAtInfinity ||w||: the vanishing point whose image is w lies at infinity (a mask, or
/// for doubles 0 or 1). Where |w_z| > 2 kAtInfinity (|w_x| + |w_y| + |w_z|) it is not, whatever
/// the rounding (||w|| is at most the 1-norm, and the factor 2 covers the few roundings of both
/// sides) as long as ||w||^2 does not overflow (the 1-norm below 1e150): the square root of
/// ||w|| is taken only where some lane is near infinity (or for a zero, huge, infinite or NaN
/// w, where the certificate fails as well), the same decision as the test itself.
template <class T>
inline auto at_infinity_of(const T& wx, const T& wy, const T& wz) {
  const T az = lane_abs(wz), l1 = (lane_abs(wx) + lane_abs(wy)) + az;
  const auto certain = (l1 < 1e150) & (az > (2.0 * kAtInfinity) * l1);
  if (all_lanes(certain)) return and_not(certain, certain);  // (none at infinity)
  T n;
  lane_sqrt((wx * wx + wy * wy) + wz * wz, n);
  return neither(certain, az > kAtInfinity * n);
}

// ---------------------------------------------------------------------------------------------
// The projection of the target and vanishing points (src/loop/simulator.cpp, observe).

/// The true images of n_p target points x_i = R x_i* + x_f and of n_v vanishing directions
/// R m_v_i (R row-major; N of each at most): h_i = A x_i (the third entry of A x is the depth z
/// of x, A's last row being e3'), w_i = A R m_v_i, and the pixels (6) h / h_z, w / w_z, whose
/// third coordinate z / z is 1 for a finite nonzero z and NaN otherwise.
template <class T, int N>
struct ProjectedPoints {
  T hz[N], pu[N], pv[N], pz[N];                // target points: depths, pixels
  T wx[N], wy[N], wz[N], vu[N], vv[N], vz[N];  // vanishing points: images, pixels
};
template <class T, int N, class TA, class TR, class TX, class TP, class TD>
inline void project_points_of(const TA& A, const TR& R, const TX& xf, const TP& x_star, int n_p,
                              const TD& m_v_star, int n_v, ProjectedPoints<T, N>& P) {
  T AR[9], Axf[3];
  mat_mat(A, R, AR);
  mat_vec(A, xf[0], xf[1], xf[2], Axf);
  const auto unit = [](const T& z) {
    return ((z != 0.0) & (lane_abs(z) <= __DBL_MAX__)) ? T{} + 1.0 : T{} + __builtin_nan("");
  };
  // (a target and a vanishing point an iteration: their divisions overlap; the noise-free
  // sweep, a frame every step, was ~2 % slower with a loop for each)
  for (int i = 0, n = n_p > n_v ? n_p : n_v; i < n; ++i) {
    if (i < n_p) {
      T h[3];
      const auto& x = x_star[i];
      mat_vec(AR, x[0], x[1], x[2], h);
      const T hx = Axf[0] + h[0], hy = Axf[1] + h[1];
      P.hz[i] = Axf[2] + h[2];
      P.pu[i] = hx / P.hz[i], P.pv[i] = hy / P.hz[i];
      P.pz[i] = unit(P.hz[i]);
    }
    if (i < n_v) {
      T w[3];
      const auto& m = m_v_star[i];
      mat_vec(AR, m[0], m[1], m[2], w);
      P.wx[i] = w[0], P.wy[i] = w[1], P.wz[i] = w[2];
      P.vu[i] = w[0] / w[2], P.vv[i] = w[1] / w[2];
      P.vz[i] = unit(w[2]);
    }
  }
}

/// Whether a pixel (u, v) lies in the image [0, width] x [0, height] (& rather than &&: four
/// comparisons without a branch between them).
template <class T>
inline auto in_image_of(const T& u, const T& v, double width, double height) {
  return (u >= 0.0) & (u <= width) & (v >= 0.0) & (v <= height);
}

/// |x|^2 of a 3-vector as (x0^2 + x1^2) + x2^2 (Eigen's order).
template <class V>
inline auto squared_norm3(const V& x) {
  return (x[0] * x[0] + x[1] * x[1]) + x[2] * x[2];
}

/// The true quaternion q (q0 >= 0) kept continuous in time (q_cont, for Remark 1's V), the
/// regulated point x1 = R x1* + x_f and e = x1 / z1* - m1* (23): (z1/z1*) m1 - m1*.
/// (q, x_f, e and the rest: arrays of lanes, or the scalar callers' Eigen vectors, in place.)
template <class Q, class QC, class TR, class TX, class TV, class TM, class TO>
inline void regulation_error_of(const Q& q, QC& q_cont, const TR& R, const TX& xf, const TV& x_reg,
                                double z1_star, const TM& m1_star, TO& x1, TO& e) {
  using T = std::decay_t<decltype(q[0] * 1.0)>;
  const T dot = (q[0] * q_cont[0] + q[2] * q_cont[2]) + (q[1] * q_cont[1] + q[3] * q_cont[3]);
  for (int i = 0; i < 4; ++i) q_cont[i] = dot >= 0.0 ? T(q[i]) : T(-q[i]);
  T rx[3];
  mat_vec(R, x_reg[0], x_reg[1], x_reg[2], rx);
  for (int i = 0; i < 3; ++i) x1[i] = xf[i] + rx[i];
  for (int i = 0; i < 3; ++i) e[i] = x1[i] / z1_star - m1_star[i];
}

/// V_c = |q_v|^2 + (1 -+ q0)^2 + (c / 2) |e|^2 on Remark 1's minus or plus branch: V (50) at
/// c = 2, V' at c = 1 (the factor c / 2 is exact there: the same bits as 1 and 0.5). The branch
/// (a bool, or a mask of lanes) and c (a double, or lanes) are the run's.
template <class Q, class E, class B, class C>
inline auto lyapunov_of(const Q& q, const E& e, const B& minus_branch, const C& c) {
  using T = std::decay_t<decltype(q[0] * c)>;
  const T one_q0 = minus_branch ? 1.0 + q[0] : 1.0 - q[0];
  const T qv2 = (q[1] * q[1] + q[2] * q[2]) + q[3] * q[3];
  return (qv2 + one_q0 * one_q0) + (0.5 * c) * squared_norm3(e);
}

/// m_hat = A_hat^-1 p (8), dehomogenised, of a pixel (px, py, pz) (A_hat^-1 row-major): where
/// unit_z (the pixel is (u, v, 1) and A_hat^-1 upper triangular with (2, 2) = 1) the general
/// product for those zeros and ones, bit for bit; the general product where a lane needs it.
template <class T, class TA, class M>
inline void normalise_pixel_of(const TA (&Ai)[9], const M& unit_z, const T& px, const T& py,
                               const T& pz, T& u, T& v) {
  u = Ai[0] * px + Ai[1] * py + Ai[2];
  v = Ai[4] * py + Ai[5];
  if (all_lanes(unit_z)) return;
  const T x = Ai[0] * px + Ai[1] * py + Ai[2] * pz;
  const T y = Ai[3] * px + Ai[4] * py + Ai[5] * pz;
  const T z = Ai[6] * px + Ai[7] * py + Ai[8] * pz;
  u = unit_z ? u : x / z;  // (a lane with z = 1 gives x exactly, as the path above)
  v = unit_z ? v : y / z;
}

// ---------------------------------------------------------------------------------------------
// The camera's frame: pixel noise and quantization (src/loop/simulator.cpp, corrupt_pixels).

/// The counter of draw j of the pixel noise of the frame taken at step k, D draws a frame: D k + j
/// (normal4 on the stream kPixelNoise: four standard normals for two pixels).
inline std::uint64_t pixel_noise_counter(std::uint64_t k, int D, int j) {
  return k * static_cast<std::uint64_t>(D) + static_cast<std::uint64_t>(j);
}

/// The pixel noise of a frame of n_p target and n_v vanishing pixels: D = J + ceil(n_v / 2)
/// draws of four standard normals, J = ceil(n_p / 2). Draw j covers the pixels 2 j, 2 j + 1 of the
/// targets (j < J) or 2 (j - J), 2 (j - J) + 1 of the vanishing points: x += sigma n0, y += sigma
/// n1 on the first, n2 and n3 on the second (an odd set's last draw leaves n2, n3 unused); its
/// counter is pixel_noise_counter(k, D, j). normals(D, j, n) gives draw j's normals (normal4's),
/// pixel(set, i, c) is coordinate c of pixel i of a set (0 the targets, 1 the vanishing points)
/// and add(x, n) does x += sigma n (where a lane has noise). For one trial (corrupt_pixels) and
/// for lanes (lanes_step.hpp), each lane from its own counters.
template <class T, class Normals, class Pixel, class Add>
[[gnu::always_inline]] inline void pixel_noise_of(int n_p, int n_v, const Normals& normals,
                                                  const Pixel& pixel, const Add& add) {
  const int J = (n_p + 1) / 2, D = J + (n_v + 1) / 2;
  for (int j = 0; j < D; ++j) {
    const int set = j < J ? 0 : 1, i = 2 * (j < J ? j : j - J);
    T n[4];
    normals(D, j, n);
    for (int c = 0; c < 2; ++c) add(pixel(set, i, c), n[c]);
    if (i + 1 < (set == 0 ? n_p : n_v))
      for (int c = 0; c < 2; ++c) add(pixel(set, i + 1, c), n[2 + c]);
  }
}

/// A pixel coordinate rounded to a whole pixel, halfway cases away from zero, lane by lane with
/// std::round's bits: |x| < 2^52 rounded to nearest (ties to even) by adding and taking away
/// 2^52, a tie rounded down taken up, and x's sign put back (NaN, infinities and |x| >= 2^52 are
/// x).
template <class T>
inline T quantized(const T& x) {
  using U = Bits<T>;
  const T a = lane_abs(x);
  T r = (a + 0x1p52) - 0x1p52;
  r = r - a == -0.5 ? T(r + 1.0) : r;
  const U sign = __builtin_bit_cast(U, T(-T{}));
  const T signed_r =
      __builtin_bit_cast(T, __builtin_bit_cast(U, r) | (__builtin_bit_cast(U, x) & sign));
  return a < 0x1p52 ? signed_r : x;
}

/// Both sets' pixels rounded to whole pixels (quantized) where on holds, pixel(set, i, c) as
/// pixel_noise_of's.
template <class M, class Pixel>
inline void quantize_pixels_of(int n_p, int n_v, const M& on, const Pixel& pixel) {
  for (int set = 0; set < 2; ++set)
    for (int i = 0; i < (set == 0 ? n_p : n_v); ++i)
      for (int c = 0; c < 2; ++c) {
        auto& x = pixel(set, i, c);
        x = on ? quantized(x) : x;
      }
}

// ---------------------------------------------------------------------------------------------
// The four-point homography pair (include/vsrobust/homography.hpp, homography_4pt_pair).

/// The projective basis of four points y_i ~ (u_i, v_i, 1) about their centroid, per lane: the
/// determinants D0 = det[c1 c2 c3], D1 = det[c4 c2 c3], D2 = det[c1 c4 c3], D3 = det[c1 c2 c4] of
/// the centred points c_i = (u_i - u_c, v_i - v_c, 1), and |c_i|^2 in the plane.
///
/// The Hartley-normalised points are n_i = diag(s, s, 1) c_i (s = sqrt(2) / mean |c_i|), so
/// D_k(n) = s^2 D_k(c): for G, which is up to scale, the determinants of the centred points do
/// as well, and they need neither the square roots of the mean distance nor the division for
/// s, which thereby leave the path from the points to G. Centring is what gives the
/// determinants their accuracy (a common scale does not change relative errors).
/// The conditioning min_k |D_k(n)| / (||n_a|| ||n_b|| ||n_c||) follows with m the mean
/// distance from ||n_i||^2 = 2 |c_i|^2 / m^2 + 1 and D_k(n)^2 = 4 D_k(c)^2 / m^4.
template <class L>
struct PlanarBases {
  L D0, D1, D2, D3;
  L r2[4];  // |c_i|^2 in the plane
};

template <class L>
inline PlanarBases<L> centred_planar_basis(const L (&u)[4], const L (&v)[4]) {
  // The centroid (x * 0.25 is x / 4 exactly) and the centred points.
  const L cx = (((u[0] + u[1]) + u[2]) + u[3]) * 0.25;
  const L cy = (((v[0] + v[1]) + v[2]) + v[3]) * 0.25;
  PlanarBases<L> b;
  L x[4], yy[4];  // centred points (x, y, 1)
  for (int i = 0; i < 4; ++i) {
    x[i] = u[i] - cx;
    yy[i] = v[i] - cy;
    b.r2[i] = x[i] * x[i] + yy[i] * yy[i];
  }
  // Cross products c_b x c_c with unit third coordinates, and D = c_a . (c_b x c_c).
  const L c23x = yy[1] - yy[2], c23y = x[2] - x[1], c23z = x[1] * yy[2] - yy[1] * x[2];
  const L c31x = yy[2] - yy[0], c31y = x[0] - x[2], c31z = x[2] * yy[0] - yy[2] * x[0];
  const L c12x = yy[0] - yy[1], c12y = x[1] - x[0], c12z = x[0] * yy[1] - yy[0] * x[1];
  b.D0 = x[0] * c23x + yy[0] * c23y + c23z;
  b.D1 = x[3] * c23x + yy[3] * c23y + c23z;
  b.D2 = x[3] * c31x + yy[3] * c31y + c31z;
  b.D3 = x[3] * c12x + yy[3] * c12y + c12z;
  return b;
}

/// 0 * (d0 + d1 + d2 + d3) of the squared determinants: +-0 for finite points, NaN otherwise.
template <class L>
inline L planar_finite(const PlanarBases<L>& b) {
  const L d0 = b.D0 * b.D0, d1 = b.D1 * b.D1, d2 = b.D2 * b.D2, d3 = b.D3 * b.D3;
  return 0.0 * ((d0 + d1) + (d2 + d3));
}

/// The conditioning (PlanarBases) from the determinants and |c_i|^2. With the squared norms of
/// the normalised points Q_i = 2 |c_i|^2 / m^2 + 1 (in [1, ~20], as in hartley_normalisation's
/// frame: no overflow whatever the scale of the points) and P_k the product of the three Q of
/// triple k, the smallest D_k(n)^2 / P_k is the smallest N_k / prod P with
/// N_k = D_k(n)^2 prod_{j != k} P_j: the minimum is SIMD, and only it costs a division and a
/// square root, instead of four of each. Where all four points coincide (m = 0: s = 1 in
/// hartley_normalisation) every D_k is 0, and so is the conditioning. A point that is not
/// finite leaves the homography undefined: NaN (the minimum and the selection would have
/// dropped it).
template <class L>
inline L planar_conditioning(const PlanarBases<L>& b) {
  const L* r2 = b.r2;
  L dist[4];
  for (int i = 0; i < 4; ++i) lane_sqrt(r2[i], dist[i]);
  const L m = (((dist[0] + dist[1]) + dist[2]) + dist[3]) * 0.25;
  const L inv_m2 = 1.0 / (m * m), s4 = 4.0 * inv_m2 * inv_m2;  // s^2 = 2 / m^2
  L Q[4];
  for (int i = 0; i < 4; ++i) Q[i] = 2.0 * r2[i] * inv_m2 + 1.0;
  const L Q12 = Q[1] * Q[2], Q03 = Q[0] * Q[3];
  const L P0 = Q[0] * Q12, P1 = Q[3] * Q12, P2 = Q03 * Q[2], P3 = Q03 * Q[1];
  const L P01 = P0 * P1, P23 = P2 * P3;
  const L d0 = b.D0 * b.D0, d1 = b.D1 * b.D1, d2 = b.D2 * b.D2, d3 = b.D3 * b.D3;  // D_k(c)^2
  const L N0 = d0 * P1 * P23, N1 = d1 * P0 * P23, N2 = d2 * P3 * P01, N3 = d3 * P2 * P01;
  const L ratio = s4 * lane_min(lane_min(N0, N1), lane_min(N2, N3)) / (P01 * P23);
  L root;
  lane_sqrt(ratio, root);
  return (m > 0.0 ? root : L{}) + planar_finite(b);
}

/// True where planar_conditioning(b) is certainly >= tol > 0, by a test without square roots or
/// divisions (a sufficient condition: false says nothing). The conditioning is sqrt(min_k f_k(s^2))
/// with f_k(w) = w^2 D_k^2 / prod_{i in k} (w r2_i + 1) and s^2 = 2 / m^2, m the mean of
/// sqrt(r2_i); with S = sum r2_i, sqrt(S) / 4 <= m <= sqrt(S) / 2 (Jensen, and the root of a sum
/// is at most the sum of the roots), so s^2 lies in [8 / S, 32 / S]. ln f_k is concave in ln w
/// (its derivative 2 - sum w r2_i / (w r2_i + 1) decreases), so on that interval f_k is smallest
/// at an end, where, with w = c / S, f_k >= tol^2 reads c^2 D_k^2 S >= tol^2 prod (c r2_i + S):
/// products only. The factor 1 + 1e-10 on tol^2 covers the roundings of both sides and of
/// planar_conditioning (a few hundred units in the last place at most: 1e-13). tol in
/// [1e-100, 1] and S in [1e-30, 1e30] keep every product of both computations away from
/// overflow and underflow: the right-hand sides are at least 1e-290, so a zero or subnormal
/// left-hand side (a zero determinant) never passes (normalised image coordinates are of
/// order 1; outside those ranges, false: the caller computes the value).
template <class L>
[[gnu::always_inline]] inline auto conditioning_at_least(const PlanarBases<L>& b, double tol) {
  using Mask = decltype(L{} < L{});
  if (!(tol >= 1e-100 && tol <= 1.0)) return Mask{};
  const L* r2 = b.r2;
  const L S = ((r2[0] + r2[1]) + r2[2]) + r2[3];
  const double T = tol * tol * (1.0 + 1e-10);
  const L d0 = b.D0 * b.D0, d1 = b.D1 * b.D1, d2 = b.D2 * b.D2, d3 = b.D3 * b.D3;
  // Each inequality a >= b as a - b >= 0 (for finite a, b the same decision: the rounded
  // difference has the sign of the exact one, and is zero only where a = b), and the smallest
  // of the eight differences tested once: a SIMD minimum instead of sixteen comparisons.
  L worst = L{} + kLaneInf;
  const double cs[2] = {8.0, 32.0};
  for (const double c : cs) {
    L q[4];
    for (int i = 0; i < 4; ++i) q[i] = c * r2[i] + S;
    const L q12 = q[1] * q[2], q03 = q[0] * q[3];
    const L cS = (c * c) * S;
    // The triples of D0..D3: (1 2 3), (4 2 3), (1 4 3), (1 2 4) in the points' order.
    worst =
        lane_min(lane_min(worst, lane_min(cS * d0 - T * (q[0] * q12), cS * d1 - T * (q[3] * q12))),
                 lane_min(cS * d2 - T * (q03 * q[2]), cS * d3 - T * (q03 * q[1])));
  }
  // (A NaN difference would be dropped by the minimum: for the bases of points it cannot
  // occur, and for any other it is excluded by the finiteness of the determinants.)
  return (S >= 1e-30) & (S <= 1e30) & (worst >= 0.0) & (planar_finite(b) == 0.0);
}

/// The two four-point homographies of a step of each trial: h = 0 the vanishing points', 1 the
/// target points'. With Sets = 1, W / 2 trials in the W lanes of one HomographyOf<L>, trial t's
/// homography h at lane 2 t + h (the scalar loop: L = Lane<2>, homography_4pt_pair,
/// src/maths/homography.cpp); with Sets = 2, W trials in two, trial t's homography h at lane t of
/// H[h] (the sweep's lanes, lanes_step.hpp: L = Lane<K>, the trials' own vectors). In: the moving
/// points u, v, the prepared sides' to_basis (row-major), det_to_basis and conditioning. Out: G
/// (row-major), det G, the conditioning: +inf for a trial where conditioning_at_least proves both
/// of its homographies' >= tol and both prepared sides' are (G and det are the same either way,
/// and so is every decision conditioning >= tol), else min_or_nan(the prepared side's,
/// planar_conditioning). Every lane's arithmetic is the same in both layouts.
template <class L>
struct HomographyOf {
  L u[4], v[4], X[9], det_to_basis, conditioning_src;  // in
  L G[9], det, conditioning;                           // out
};
/// Where each member starts, in entries of a HomographyOf's lane vectors (pair_entry).
enum HomographyEntry {
  kHu = 0,
  kHv = 4,
  kHX = 8,
  kHDetToBasis = 17,
  kHConditioningSrc = 18,
  kHG = 19,
  kHDet = 28,
  kHConditioning = 29,
  kHEntries = 30
};
/// Where entry e (HomographyEntry) of homography h of trial t, m = 2 t + h, is among the doubles
/// of W / 2 trials' two HomographyOf<Lane<W / 2>> (Sets = 2: StepLanes::H,
/// homography_4pt_pair_soa).
inline int pair_entry(int W, int e, int m) { return ((m % 2) * kHEntries + e) * (W / 2) + m / 2; }

template <int Sets, class L>
inline void homography_4pt_pair_lanes(HomographyOf<L> (&H)[Sets], double tol) {
  static_assert(Sets == 1 || Sets == 2, "one vector of pairs or one of each set");
  constexpr int W = lanes_of<L>(), K = W * Sets / 2;  // K trials, trial l / (3 - Sets) at lane l
  const PlanarBases<L> b0 = centred_planar_basis(H[0].u, H[0].v);
  const PlanarBases<L> b1 = Sets == 1 ? b0 : centred_planar_basis(H[Sets - 1].u, H[Sets - 1].v);
  const auto ok0 = conditioning_at_least(b0, tol) & (H[0].conditioning_src >= tol);
  const auto ok1 =
      Sets == 1 ? ok0 : conditioning_at_least(b1, tol) & (H[Sets - 1].conditioning_src >= tol);
  // proven for a trial where both of its homographies are
  bool proven[K], all_proven = true;
  for (int t = 0; t < K; ++t) {
    proven[t] = Sets == 1 ? ok0[2 * t] && ok0[2 * t + 1] : ok0[t] && ok1[t];
    all_proven = all_proven && proven[t];
  }
  for (int c = 0; c < Sets; ++c) {
    HomographyOf<L>& h = H[c];
    const PlanarBases<L>& d = c == 0 ? b0 : b1;
    if (all_proven) {
      h.conditioning = L{} + kLaneInf;
    } else {
      const L cond = planar_conditioning(d);
      for (int l = 0; l < W; ++l) {  // min_or_nan(the prepared side's, this side's)
        const double a = h.conditioning_src[l], x = cond[l];
        h.conditioning[l] =
            proven[l / (3 - Sets)] ? kLaneInf : (__builtin_isnan(x) || x < a ? x : a);
      }
    }
    // planar_homographies: G = [D1 y1, D2 y2, D3 y3] to_basis, det G
    h.det = ((d.D0 * d.D1) * (d.D2 * d.D3)) * h.det_to_basis;
    for (int j = 0; j < 3; ++j) {
      const L e0 = d.D1 * h.X[j], e1 = d.D2 * h.X[3 + j], e2 = d.D3 * h.X[6 + j];
      h.G[j] = h.u[0] * e0 + h.u[1] * e1 + h.u[2] * e2;
      h.G[3 + j] = h.v[0] * e0 + h.v[1] * e1 + h.v[2] * e2;
      h.G[6 + j] = e0 + e1 + e2;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The SE(3) exponential and the pose update (src/maths/geometry.cpp, pose_update_zoh), on T =
// double (the scalar loop) or a lane vector (the sweep's lanes).

/// The coefficients A = sin th / th, B = (1 - cos th) / th^2, C = (th - sin th) / th^3 of
/// th^2 = theta_sq: their Taylor series below th^2 < kExpSeriesBelow, where the closed forms
/// lose digits to cancellation, the closed forms above (their sin and cos msun's, in lanes:
/// msun_sincos.hpp); each computed where some lane needs it.
template <class T>
inline void exp_coefficients_of(const T& theta_sq, T& A, T& B, T& C) {
  const auto series = theta_sq < kExpSeriesBelow;
  A = B = C = T{};
  if (any_lane(series)) {
    const T d1a = theta_sq / 6.0, d1b = theta_sq / 24.0;
    const T d2a = theta_sq / 20.0, d2b = theta_sq / 30.0;
    const T d3a = theta_sq / 120.0, d3b = theta_sq / 42.0;
    A = 1.0 - d1a * (1.0 - d2a), B = 0.5 - d1b * (1.0 - d2b), C = 1.0 / 6.0 - d3a * (1.0 - d3b);
  }
  if (!all_lanes(series)) {
    T theta, s, c;
    lane_sqrt(theta_sq, theta);
    sincos_of(theta, s, c);  // (elementary::sincos)
    const T Ac = s / theta, Bc = (1.0 - c) / theta_sq, Cc = (theta - s) / (theta_sq * theta);
    A = series ? A : Ac;
    B = series ? B : Bc;
    C = series ? C : Cc;
  }
}

/// exp(xi^) = [S t; 0 1] of the twist xi = (v, w) from the coefficients A = sin th / th,
/// B = (1 - cos th) / th^2, C = (th - sin th) / th^3 of th = |w|: S = I + A W + B W^2,
/// t = (I + B W + C W^2) v, W = [w]x. W^2 = w w' with diagonal -(w_j^2 + w_k^2), exactly; the
/// terms with W's zeros are left out (exact), and J v is summed in Eigen 3.4's order for a
/// fixed 3x3 product (rows 0 and 1: (a + b) + c; row 2: a + (b + c)), the order the scalar loop
/// has always had.
template <class T>
inline void se3_exp_from(const T& A, const T& B, const T& C, const T (&w)[3], const T (&v)[3],
                         T (&S)[3][3], T (&t)[3]) {
  const T w0 = w[0], w1 = w[1], w2 = w[2];
  const T q00 = -(w2 * w2 + w1 * w1), q11 = -(w2 * w2 + w0 * w0),
          q22 = -(w1 * w1 + w0 * w0);                   // W^2_ii
  const T q01 = w1 * w0, q02 = w2 * w0, q12 = w2 * w1;  // W^2_ij = W^2_ji
  // (I + a W + b W^2)_ij: 1 + b W^2_ii on the diagonal, a W_ij + b W^2_ij off it
  auto expand = [&](const T& a, const T& b, T(&X)[3][3]) {
    const T s01 = b * q01, s02 = b * q02, s12 = b * q12;
    const T a0 = a * w0, a1 = a * w1, a2 = a * w2;
    X[0][0] = 1.0 + b * q00, X[1][1] = 1.0 + b * q11, X[2][2] = 1.0 + b * q22;
    X[0][1] = s01 - a2, X[1][0] = a2 + s01;  // W_01 = -w2, W_10 = w2
    X[0][2] = a1 + s02, X[2][0] = s02 - a1;  // W_02 = w1, W_20 = -w1
    X[1][2] = s12 - a0, X[2][1] = a0 + s12;  // W_12 = -w0, W_21 = w0
  };
  T J[3][3];
  expand(A, B, S);
  expand(B, C, J);
  t[0] = (J[0][0] * v[0] + J[0][1] * v[1]) + J[0][2] * v[2];
  t[1] = (J[1][0] * v[0] + J[1][1] * v[1]) + J[1][2] * v[2];
  t[2] = J[2][0] * v[0] + (J[2][1] * v[1] + J[2][2] * v[2]);
}

/// exp(xi^) of the twist xi = (v, w), th^2 = |w|^2 as (w0^2 + w1^2) + w2^2.
template <class T>
inline void se3_exp_of(const T (&v)[3], const T (&w)[3], T (&S)[3][3], T (&t)[3]) {
  T A, B, C;
  exp_coefficients_of((w[0] * w[0] + w[1] * w[1]) + w[2] * w[2], A, B, C);
  se3_exp_from(A, B, C, w, v, S, t);
}

/// The camera's twist (v, w) from the command (v_c, w_c) computed in the frame the controller
/// believes is the camera, with an extrinsic error (R_e, t_e) between the two (advance,
/// src/loop/simulator.cpp): w = R_e w_c, v = R_e v_c + t_e x w (R_e row-major or an Eigen
/// matrix, read in place).
template <class TR, class TT, class T>
inline void extrinsic_twist_of(const TR& R_e, const TT& t_e, const T (&v_c)[3], const T (&w_c)[3],
                               T (&v)[3], T (&w)[3]) {
  T rv[3];
  mat_vec(R_e, w_c[0], w_c[1], w_c[2], w);
  mat_vec(R_e, v_c[0], v_c[1], v_c[2], rv);
  v[0] = rv[0] + (t_e[1] * w[2] - t_e[2] * w[1]);
  v[1] = rv[1] + (t_e[2] * w[0] - t_e[0] * w[2]);
  v[2] = rv[2] + (t_e[0] * w[1] - t_e[1] * w[0]);
}

/// The camera's twist (v, w) of the command (v_c, w_c): the command itself, and where extrinsic
/// holds (an extrinsic error) extrinsic_twist_of's (advance, advance_lanes, exposure_pose).
template <class M, class TR, class TT, class T>
inline void camera_twist_of(const M& extrinsic, const TR& R_e, const TT& t_e, const T (&v_c)[3],
                            const T (&w_c)[3], T (&v)[3], T (&w)[3]) {
  for (int i = 0; i < 3; ++i) v[i] = v_c[i], w[i] = w_c[i];
  if (!any_lane(extrinsic)) return;
  T ve[3], we[3];
  extrinsic_twist_of(R_e, t_e, v_c, w_c, ve, we);
  for (int i = 0; i < 3; ++i) v[i] = extrinsic ? ve[i] : v[i], w[i] = extrinsic ? we[i] : w[i];
}

/// (R, x) <- (S R, S x + t), R(i, j) at R[RS i + CS j] (row-major: RS = 3, CS = 1; Eigen's
/// column-major: 1, 3), in Eigen 3.4's order of a fixed 3x3 product (se3_exp_from).
template <int RS, int CS, class T>
inline void pose_compose(const T (&S)[3][3], const T (&t)[3], T* R, T* x) {
  T Rn[3][3];
  for (int j = 0; j < 3; ++j) {
    const T r0 = R[CS * j], r1 = R[RS + CS * j], r2 = R[2 * RS + CS * j];
    Rn[0][j] = (S[0][0] * r0 + S[0][1] * r1) + S[0][2] * r2;
    Rn[1][j] = (S[1][0] * r0 + S[1][1] * r1) + S[1][2] * r2;
    Rn[2][j] = S[2][0] * r0 + (S[2][1] * r1 + S[2][2] * r2);
  }
  const T x0 = x[0], x1 = x[1], x2 = x[2];
  x[0] = ((S[0][0] * x0 + S[0][1] * x1) + S[0][2] * x2) + t[0];
  x[1] = ((S[1][0] * x0 + S[1][1] * x1) + S[1][2] * x2) + t[1];
  x[2] = (S[2][0] * x0 + (S[2][1] * x1 + S[2][2] * x2)) + t[2];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R[RS * i + CS * j] = Rn[i][j];
}

/// The exponential (S, t) = exp(-xi^ dt) of the held twist xi = (v_c, w_c) over dt, on its own:
/// advance_lanes and advance() keep it while a slower camera holds the twist.
template <class T>
inline void zoh_exp_of(const T (&v_c)[3], const T (&w_c)[3], double dt, T (&S)[3][3], T (&t)[3]) {
  const double mdt = -dt;  // (a double operand of a lane operation is every lane's)
  const T w[3] = {mdt * w_c[0], mdt * w_c[1], mdt * w_c[2]};
  const T v[3] = {mdt * v_c[0], mdt * v_c[1], mdt * v_c[2]};
  se3_exp_of(v, w, S, t);
}
/// pose_update_zoh (include/vsrobust/geometry.hpp): (R, x_f) <- exp(-xi^ dt) (R, x_f) for the
/// held twist xi = (v_c, w_c), R as pose_compose's.
template <int RS, int CS, class T>
inline void pose_update_zoh_of(T* R, T* x, const T (&v_c)[3], const T (&w_c)[3], double dt) {
  T S[3][3], t[3];
  zoh_exp_of(v_c, w_c, dt, S, t);
  pose_compose<RS, CS>(S, t, R, x);
}

/// The exponential (S, t) of the held twist (v, w), kept (valid where it has been computed):
/// advance_lanes' (LoopState::HeldExponential is the scalar loop's, with the members' names).
template <class T, class M>
struct HeldExponentialOf {
  T S[3][3], t[3], v[3], w[3];
  M valid;
};

/// pose_update_zoh_of of the twist twist(v_c, w_c, v, w) gives for the command (v_c, w_c), with
/// H's exponential (HeldExponentialOf's members), computed again only where H is not valid or
/// the command has other bits than H's (then in every lane): while a slower camera holds the
/// command, the same (S, t) that computing it each step gives. What else the twist depends on
/// (an extrinsic error, dt) is the caller's to keep: a change makes H not valid.
template <int RS, int CS, class H, class T, class Twist>
inline void held_pose_update_of(H& h, const T (&v_c)[3], const T (&w_c)[3], const Twist& twist,
                                double dt, T* R, T* x) {
  using U = Bits<T>;
  const auto same = [](const T& a, const T& b) {
    return __builtin_bit_cast(U, a) == __builtin_bit_cast(U, b);
  };
  auto kept = h.valid;
  for (int i = 0; i < 3; ++i)
    kept = lane_and(kept, lane_and(same(v_c[i], h.v[i]), same(w_c[i], h.w[i])));
  if (!all_lanes(kept)) {
    T v[3], w[3];
    twist(v_c, w_c, v, w);
    zoh_exp_of(v, w, dt, h.S, h.t);
    for (int i = 0; i < 3; ++i) h.v[i] = v_c[i], h.w[i] = w_c[i];
    h.valid = lane_not(decltype(h.valid){});
  }
  pose_compose<RS, CS>(h.S, h.t, R, x);
}

// ---------------------------------------------------------------------------------------------
// The true quaternion (src/maths/geometry.cpp, quaternion_from_rotation; observe_lanes).

/// q = (q0, q_v) of the rotation R (R(i, j) at M[RS i + CS j], as pose_compose), q0 >= 0 (25):
/// Shepperd's four cases chosen per lane, and, as every case is one square root, one division and
/// three products, the case's operands selected first, so the lanes share one square root and one
/// division (not four). From (21): R_ii = q0^2 - |q_v|^2 + 2 q_vi^2, R - R' = -4 q0 [q_v]x (27),
/// R_ij + R_ji = 4 q_vi q_vj. The trace is d0 + (d1 + d2) and |q|^2 (q0^2 + q2^2) +
/// (q1^2 + q3^2): Eigen 3.4's orders on SSE2 packets, the order the scalar loop has always had.
template <int RS, int CS, class T>
inline void quaternion_from_rotation_of(const T* M, T (&q)[4]) {
  const auto R = [M](int i, int j) -> const T& { return M[RS * i + CS * j]; };
  const T d0 = R(0, 0), d1 = R(1, 1), d2 = R(2, 2);
  const T tr = d0 + (d1 + d2);
  const auto c0 = (tr >= d0) & (tr >= d1) & (tr >= d2);
  const auto c1 = and_not((d0 >= d1) & (d0 >= d2), c0);
  const auto c2 = and_not(and_not(d1 >= d2, c0), c1);
  // The argument of the root: 1 + tr, 1 + d0 - d1 - d2, 1 - d0 + d1 - d2, 1 - d0 - d1 + d2.
  const T arg =
      c0 ? 1.0 + tr
         : (c1 ? ((1.0 + d0) - d1) - d2 : (c2 ? ((1.0 - d0) + d1) - d2 : ((1.0 - d0) - d1) + d2));
  const T a = 0.0 < arg ? arg : T{};  // std::max(0.0, arg)
  T root;
  lane_sqrt(a, root);
  const T big = 0.5 * root;
  const T f = 0.25 / big;
  const T m12 = R(1, 2) - R(2, 1), m20 = R(2, 0) - R(0, 2), m01 = R(0, 1) - R(1, 0);
  const T p01 = R(0, 1) + R(1, 0), p02 = R(0, 2) + R(2, 0), p12 = R(1, 2) + R(2, 1);
  // The three products of each case at the places they go; big at the case's own.
  q[0] = c0 ? big : f * (c1 ? m12 : (c2 ? m20 : m01));
  q[1] = c0 ? f * m12 : (c1 ? big : f * (c2 ? p01 : p02));
  q[2] = (c0 | c1) ? f * (c0 ? m20 : p01) : (c2 ? big : f * p12);
  q[3] = (c0 | c1 | c2) ? f * (c0 ? m01 : (c1 ? p02 : p12)) : big;
  const auto flip = q[0] < 0.0;  // (25)
  for (int i = 0; i < 4; ++i) q[i] = flip ? -q[i] : q[i];
  const T n2 = (q[0] * q[0] + q[2] * q[2]) + (q[1] * q[1] + q[3] * q[3]);
  T n;
  lane_sqrt(n2, n);
  for (int i = 0; i < 4; ++i) q[i] = q[i] / n;
}

// ---------------------------------------------------------------------------------------------
// The estimator (src/loop/estimator.cpp): R_hat's scale, the repeated eigenvalue, the similarity
// defect and the quaternion estimate (28)-(29).

}  // namespace
namespace vsrobust::detail {
/// 1 / std::cbrt(x): inverse_cbrt_of's zero, subnormal, infinite and NaN arguments
/// (src/loop/estimator.cpp; not inline: the AVX2 object calls it by its external name).
double inverse_cbrt_special(double x);
/// theta u = theta_u_visp of R_hat (row-major), or where `nearest` of the rotation nearest it
/// (nearest_rotation): the rotation feature of the laws axis_angle_thetau and
/// thetau_orthonormal, omega_c = K_omega theta u (src/loop/controller.cpp; not inline, as
/// inverse_cbrt_special: the lanes call it lane by lane, lane l of K, entry j at j * K + l).
void theta_u_of(const double* R_hat, int K, int l, bool nearest, double* theta_u);
}  // namespace vsrobust::detail
namespace {

/// x^(-1/3), for the scale of R_hat: std::cbrt (glibc) costs ~50 ns, a quarter of a step, in
/// calls to frexp and ldexp, and 1 / cbrt a division more. Here x = m 2^(3k + r), m in [1, 2),
/// r in {0, 1, 2}: m^(-1/3) from a degree-5 polynomial (relative error 6.6e-6), times 2^(-r/3),
/// rounded to 17 significant bits so that its cube t0^3 is exact; then with a = m 2^r and
/// e = 1 - a t0^3 (exact but for the rounding of a t0^3), a^(-1/3) = t0 (1 - e)^(-1/3) =
/// t0 (1 + e/3 + 2e^2/9 + 14e^3/81 + ...), truncated where the rest is below 1e-18; times 2^(-k)
/// exactly. Within one ulp of the exact value (tested), without a division. Zero, subnormal,
/// infinite and NaN arguments go to 1 / std::cbrt (inverse_cbrt_special), lane by lane.
template <class T>
inline T inverse_cbrt_of(const T& x) {
  using U = Bits<T>;  // (64-bit integers; the shifts below are of values below 2^63)
  const U bits = __builtin_bit_cast(U, x);
  const U sign = bits & (U{} + static_cast<long>(0x8000000000000000ull));
  const U biased = (bits >> 52) & 0x7ff;
  // e = biased - 1023 = 3k + r with k = floor(e / 3): (biased + 2046) / 3 = k + 1023 (2046 +
  // 1023 = 3 * 1023); n / 3 as (n 43691) >> 17, exact for n < 2^16.
  const U n = biased + 2046;
  const U q = (n * 43691) >> 17, r = n - 3 * q;
  const U mant = bits & 0x000fffffffffffffl;
  const T m = __builtin_bit_cast(T, mant | (1023l << 52)),
          a = __builtin_bit_cast(T, mant | ((1023 + r) << 52));
  // The polynomial in Estrin's form (a shorter chain of dependent operations than Horner's).
  const T t = m - 1.5, t2 = t * t;
  const double* k = kInvCbrtPoly;
  const T p = (k[0] + t * k[1]) + t2 * ((k[2] + t * k[3]) + t2 * (k[4] + t * k[5]));
  const T c = r == 0 ? T{} + kInvCbrtOf2ToR[0]
                     : (r == 1 ? T{} + kInvCbrtOf2ToR[1] : T{} + kInvCbrtOf2ToR[2]);  // 2^(-r/3)
  T t0 = p * c;
  t0 = __builtin_bit_cast(
      T, (__builtin_bit_cast(U, t0) + (1l << 35)) & ~((1l << 36) - 1));  // 17 significant bits
  const T e = 1.0 - a * (t0 * t0 * t0);
  const T y = t0 + t0 * (e * (1.0 / 3.0 + e * (2.0 / 9.0 + e * (14.0 / 81.0))));
  T out = y * __builtin_bit_cast(T, ((2046 - q) << 52) | sign);  // 2^(-k) with the sign of x
  const auto special = (biased == 0) | (biased == 0x7ff);
  if (any_lane(special))
    for (int l = 0; l < lanes_of<T>(); ++l)
      if (lane_get(special, l))
        lane_set(out, l, vsrobust::detail::inverse_cbrt_special(lane_get(x, l)));
  return out;
}

/// The repeated eigenvalue mu of M = mu (I + a b') (eigenvalues mu, mu, mu (1 + b'a)), M
/// row-major. Two estimates, each exact in exact arithmetic, each accurate where the other is
/// not; the one leaving M - mu I closer to rank one is taken. Every step is homogeneous in M
/// (degree 1; the residuals compared, degree 4), so mu(lambda M) = lambda mu(M): callers may
/// pass M up to a known factor.
template <class T>
inline T repeated_eigenvalue_of(const T (&M)[9]) {
  constexpr double kThird = 1.0 / 3.0;
  // (a) The double root of the characteristic polynomial is a root of its derivative,
  // mu = tr/3 +- sqrt(tr^2 - 3 c2)/3. tr^2 - 3 c2 = 1/2 sum (l_i - l_j)^2 is shift-invariant:
  // computed on the traceless M' = M - tr/3 I as -3 c2(M') it keeps full accuracy when
  // b'a -> 0 with a b' -> 0 (H_hat -> R_hat). It loses half the digits when b'a = 0 but
  // a b' != 0 (a translation parallel to the plane: a Jordan block).
  const T shift = ((M[0] + M[4]) + M[8]) * kThird;
  const T s00 = M[0] - shift, s11 = M[4] - shift, s22 = M[8] - shift;
  const T s2 = s00 * s11 - M[1] * M[3] + s00 * s22 - M[2] * M[6] + s11 * s22 - M[5] * M[7];
  const T det = s00 * (s11 * s22 - M[5] * M[7]) - M[1] * (M[3] * s22 - M[5] * M[6]) +
                M[2] * (M[3] * M[7] - s11 * M[6]);
  const T m3 = -3.0 * s2;
  T r;
  lane_sqrt(0.0 < m3 ? m3 : T{}, r);  // std::max(0.0, -3 s2)
  r = r * kThird;
  // The characteristic polynomial of M' at +-r: p(+-r) = +-(r^2 + s2) r - det.
  const T pr = (r * r + s2) * r;
  const T mu_poly = shift + (lane_abs(pr - det) <= lane_abs(-pr - det) ? r : -r);
  // (b) From the off-diagonal entries, which are those of mu a b': for distinct i, j, l,
  // (a b')_ii = M_ij M_li / M_lj, with the largest |M_lj| as the divisor (ties: the first of
  // (1,0), (0,1), (0,2), (1,2), (2,0), (2,1)), chosen by selection.
  static constexpr int cand[6][2] = {{1, 0}, {0, 1}, {0, 2}, {1, 2}, {2, 0}, {2, 1}};
  T best = lane_abs(M[3]), den = M[3];
  T mii = M[8], mij = M[2 * 3 + 0], mli = M[1 * 3 + 2];  // (l, j) = (1, 0): i = 2
  for (int c = 1; c < 6; ++c) {
    const int l = cand[c][0], j = cand[c][1], i = 3 - l - j;
    const T a = lane_abs(M[3 * l + j]);
    const auto take = a > best;
    best = take ? a : best;
    den = take ? M[3 * l + j] : den;
    mii = take ? M[4 * i] : mii;
    mij = take ? M[3 * i + j] : mij;
    mli = take ? M[3 * l + i] : mli;
  }
  const T mu_entries = mii - mij * mli / den;
  // ||adj(M - mu I)||^2: the sum of the squared 2x2 minors, zero iff rank(M - mu I) <= 1, as
  // the squared norms of the three cross products of the rows (for a double both mu at once,
  // on two lanes).
  auto residual = [&M](const auto& mu) {
    const auto a0 = M[0] - mu, b1 = M[4] - mu, c2 = M[8] - mu;
    const T &a1 = M[1], &a2 = M[2], &b0 = M[3], &b2 = M[5], &c0 = M[6], &c1 = M[7];
    const auto ab0 = a1 * b2 - a2 * b1, ab1 = a2 * b0 - a0 * b2, ab2 = a0 * b1 - a1 * b0;
    const auto bc0 = b1 * c2 - b2 * c1, bc1 = b2 * c0 - b0 * c2, bc2 = b0 * c1 - b1 * c0;
    const auto ca0 = c1 * a2 - c2 * a1, ca1 = c2 * a0 - c0 * a2, ca2 = c0 * a1 - c1 * a0;
    return (ab0 * ab0 + ab1 * ab1 + ab2 * ab2) + (bc0 * bc0 + bc1 * bc1 + bc2 * bc2) +
           (ca0 * ca0 + ca1 * ca1 + ca2 * ca2);
  };
  T res_e, res_p;
  if constexpr (std::is_arithmetic_v<T>) {
    const Lane<2> res = residual(Lane<2>{mu_entries, mu_poly});
    res_e = res[0], res_p = res[1];
  } else {
    res_e = residual(mu_entries), res_p = residual(mu_poly);
  }
  return den == 0.0 ? mu_poly : (res_e < res_p ? mu_entries : mu_poly);
}

/// N = R_hat - I, tr R_hat and c2(N), the sum of N's principal 2x2 minors (29), of R_hat
/// row-major; the trace in Eigen's order, d0 + (d1 + d2).
template <class T>
struct RHatMinusI {
  T n00, n01, n02, n10, n11, n12, n20, n21, n22, tr, c2N;
};
template <class M>
inline auto r_hat_minus_identity(const M& R) {
  using T = std::decay_t<decltype(entry(R, 0) * 1.0)>;
  const auto Rh = [&R](int k) -> T { return entry(R, k); };
  RHatMinusI<T> N{Rh(0) - 1.0, Rh(1), Rh(2), Rh(3),       Rh(4) - 1.0,
                  Rh(5),       Rh(6), Rh(7), Rh(8) - 1.0, Rh(0) + (Rh(4) + Rh(8)),
                  T{}};
  N.c2N =
      N.n00 * N.n11 - N.n01 * N.n10 + N.n00 * N.n22 - N.n02 * N.n20 + N.n11 * N.n22 - N.n12 * N.n21;
  return N;
}

/// The similarity defect max(|c2(R_hat) - tr R_hat|, tr - 3, -1 - tr) (std::max of three: the
/// first of equals), with c2(R_hat) - tr R_hat = c2(R_hat - I) - (3 - tr R_hat).
template <class T>
inline T similarity_defect_of(const RHatMinusI<T>& N) {
  T defect = lane_abs(N.c2N - (3.0 - N.tr));
  defect = defect < N.tr - 3.0 ? N.tr - 3.0 : defect;
  defect = defect < -1.0 - N.tr ? -1.0 - N.tr : defect;
  return defect;
}

/// The measurement from the two homographies G_v ~ R_hat (14) and G_p ~ H_hat (13), row-major
/// (src/loop/estimator.cpp, measurement_from): R_hat = G_v t with t = (det G_v)^(-1/3), so that
/// det R_hat = 1; z1/z1* = e3' H_hat m_hat_1* (third row of (11)) with H_hat = G_p / mu, mu the
/// repeated eigenvalue of R_hat^-1 G_p. As R_hat^-1 = adj(G_v) / (t det G_v), mu = mu' / (t det
/// G_v) with mu' that of M' = adj(G_v) G_p, which needs neither t nor a division: the scale and
/// mu' are computed side by side.
template <class T, class TS>
inline void measurement_of(const T (&Gv)[9], const T (&Gp)[9], const T& det_v, const TS (&ms)[3],
                           T (&Rh)[9], T& z_ratio, T& t_det_v, T& mu_prime) {
  const T t = inverse_cbrt_of(det_v);
  for (int k = 0; k < 9; ++k) Rh[k] = Gv[k] * t;
  T adj[9], M[9];
  adjugate_of(Gv, adj);
  mat_mat(adj, Gp, M);
  mu_prime = repeated_eigenvalue_of(M);
  t_det_v = t * det_v;
  z_ratio = ((Gp[6] * ms[0] + (Gp[7] * ms[1] + Gp[8] * ms[2])) * t_det_v) / mu_prime;
}
/// The same without the scale of G_p (H_hat = G_p t det_v / mu_prime: what image-based laws read).
template <class T, class TS>
inline void measurement_of(const T (&Gv)[9], const T (&Gp)[9], const T& det_v, const TS (&ms)[3],
                           T (&Rh)[9], T& z_ratio) {
  T t_det_v, mu_prime;
  measurement_of(Gv, Gp, det_v, ms, Rh, z_ratio, t_det_v, mu_prime);
}

/// check_frame_with's tests (src/loop/simulator.cpp), in its order: the first that holds is the
/// frame's rejection. The conditioning below degenerate_tol (degenerate), R_hat or z1/z1* not
/// finite, z1/z1* outside [depth_ratio_min, depth_ratio_max], the similarity defect above
/// similarity_tol; NaN fails every bound.
template <class T>
struct FrameTests {
  MaskOf<T> degenerate, not_finite, depth_ratio, not_similar;
};
template <class T>
inline FrameTests<T> frame_tests_of(const T& conditioning, const T (&Rh)[9], const T& z_ratio,
                                    const T& defect, double degenerate_tol, double depth_ratio_min,
                                    double depth_ratio_max, double similarity_tol) {
  FrameTests<T> f;
  f.degenerate = lane_not(conditioning >= degenerate_tol);
  f.not_finite = not_finite(Rh) | ((z_ratio - z_ratio) != 0.0);
  f.depth_ratio = lane_not((z_ratio >= depth_ratio_min) & (z_ratio <= depth_ratio_max));
  f.not_similar = lane_not(defect <= similarity_tol);
  return f;
}

/// estimate_quaternion (include/vsrobust/estimator.hpp): q0 (28), ||q_hat_v|| (29), the axis
/// of the + branch (45) and how well its sign is resolved; for R_hat = I (to working
/// precision) the defaults: the axis e3 and strength 0.
template <class T>
struct QuaternionLanes {
  T q0, half_chord, u_plus[3], sign_strength;
};
template <class T>
inline QuaternionLanes<T> estimate_quaternion_of(const RHatMinusI<T>& N, const T& defect) {
  const T &n00 = N.n00, &n01 = N.n01, &n02 = N.n02, &n10 = N.n10, &n11 = N.n11, &n12 = N.n12;
  const T &n20 = N.n20, &n21 = N.n21, &n22 = N.n22;
  QuaternionLanes<T> q;
  // (29): 3 - tr = c2(R_hat - I) while R_hat is similar to a rotation to rounding; 3 - tr
  // otherwise (see the header: no clamp-made resting point).
  const T chord2 = defect <= kSimilarRounding ? N.c2N : 3.0 - N.tr;
  const T arg0 = 1.0 + N.tr;
  const T c4 = chord2 < 0.0 ? T{} : (4.0 < chord2 ? T{} + 4.0 : chord2);  // std::clamp
  T root0, root1;
  lane_sqrt_pair(0.0 < arg0 ? arg0 : T{}, c4, root0, root1);  // (std::max(0.0, 1 + tr))
  q.q0 = 0.5 * root0;                                         // (28)
  q.half_chord = 0.5 * root1;                                 // (29)
  // The null vector of N: the largest of the three cross products of its rows.
  const T a0 = n01 * n12 - n02 * n11, a1 = n02 * n10 - n00 * n12, a2 = n00 * n11 - n01 * n10;
  const T b0 = n01 * n22 - n02 * n21, b1 = n02 * n20 - n00 * n22, b2 = n00 * n21 - n01 * n20;
  const T c0 = n11 * n22 - n12 * n21, c1 = n12 * n20 - n10 * n22, c2 = n10 * n21 - n11 * n20;
  const T na = (a0 * a0 + a1 * a1) + a2 * a2, nb = (b0 * b0 + b1 * b1) + b2 * b2,
          nc = (c0 * c0 + c1 * c1) + c2 * c2;
  const auto ca = (na >= nb) & (na >= nc), cb = and_not(nb >= nc, ca);
  T u0 = ca ? a0 : (cb ? b0 : c0), u1 = ca ? a1 : (cb ? b1 : c1), u2 = ca ? a2 : (cb ? b2 : c2);
  const T nu = ca ? na : (cb ? nb : nc);
  T un;
  lane_sqrt(nu, un);
  const auto axis = un > 0.0;  // else R_hat = I: q_hat_v = 0 whatever u is
  u0 = u0 / un, u1 = u1 / un, u2 = u2 / un;
  // A probe x = e_k off the axis (the basis vector least aligned with u), and
  // s = u' (x x N x) = u' (x x R_hat x): with x = e_k, N x is N's column k.
  const T x0 = lane_abs(u0), x1 = lane_abs(u1), x2 = lane_abs(u2);
  const T sgn = ((x0 <= x1) & (x0 <= x2)) ? u2 * n10 - u1 * n20
                : x1 <= x2                ? u0 * n21 - u2 * n01
                                          : u1 * n02 - u0 * n12;
  q.sign_strength = axis ? lane_abs(sgn) : T{};
  const auto pos = sgn > 0.0;
  q.u_plus[0] = axis ? (pos ? -u0 : u0) : T{};
  q.u_plus[1] = axis ? (pos ? -u1 : u1) : T{};
  q.u_plus[2] = axis ? (pos ? -u2 : u2) : T{} + 1.0;  // (Vector3d::UnitZ by default)
  return q;
}

// ---------------------------------------------------------------------------------------------
// The paper's law and the saturation (src/loop/simulator.cpp, control_commands and saturate_twist).

/// The sign policy (choose_axis, src/loop/simulator.cpp) where take holds: continuity (the paper's
/// rule) chooses the branch at t = 0 (first) or with no u_prev yet, then keeps u_hat continuous
/// against the last u_hat whose direction was resolvable (sign_strength > kSignResolvable:
/// below it u_hat is noise, and following it step by step would lock in a random branch);
/// otherwise u_hat = u_plus.
template <class T, class M>
inline void choose_axis_of(const T (&u_plus)[3], const T& strength, bool continuity,
                           bool initial_plus, const M& first, const M& take, T (&u_prev)[3],
                           T (&u)[3]) {
  auto keep = take;
  if (continuity) {
    const T p2 = (u_prev[0] * u_prev[0] + u_prev[1] * u_prev[1]) + u_prev[2] * u_prev[2];
    const T d = (u_plus[0] * u_prev[0] + u_plus[1] * u_prev[1]) + u_plus[2] * u_prev[2];
    const auto reset = first | (p2 == 0.0);
    const auto flip = initial_plus ? and_not(d < 0.0, reset) : (reset | (d < 0.0));
    for (int i = 0; i < 3; ++i) u[i] = flip ? -u_plus[i] : u_plus[i];
    keep = take & (first | (strength > kSignResolvable));
  } else {
    for (int i = 0; i < 3; ++i) u[i] = u_plus[i];
  }
  for (int i = 0; i < 3; ++i) u_prev[i] = keep ? u[i] : u_prev[i];
}

/// omega_c = -K_omega q_hat_v (38) (q_hat_v = ||q_hat_v|| u_hat (29): the caller's product).
template <class T>
inline void angular_velocity_of(const T& minus_k_omega, const T (&q_hat_v)[3], T (&w)[3]) {
  for (int i = 0; i < 3; ++i) w[i] = minus_k_omega * q_hat_v[i];  // (38)
}
/// theta_hat = 2 atan2(||q_hat_v||, q_hat0): the angle of R_hat from (28)-(29), the rotation
/// feature of the axis-angle law [21] (msun's atan2 in lanes: msun_atan.hpp).
template <class T>
inline T rotation_angle_of(const T& half_chord, const T& q0) {
  return 2.0 * atan2_of(half_chord, q0);
}
/// omega_c = -K_omega theta_hat u_hat (the axis-angle law [21]: (38) with theta_hat in place of
/// ||q_hat_v|| = sin(theta_hat / 2)).
template <class T>
inline void angular_velocity_axis_angle_of(const T& minus_k_omega, const T& theta_hat,
                                           const T (&u_hat)[3], T (&w)[3]) {
  const T g = minus_k_omega * theta_hat;
  for (int i = 0; i < 3; ++i) w[i] = g * u_hat[i];
}
/// e_hat = (z1/z1*) m_hat_1 - m_hat_1* (42).
template <class T, class TZ, class TS>
inline void translation_error_estimate_of(const T& z_ratio, const T& m1x, const T& m1y,
                                          const TZ& m1z, const TS (&m_hat_1_star)[3], T (&e)[3]) {
  e[0] = z_ratio * m1x - m_hat_1_star[0];  // (42)
  e[1] = z_ratio * m1y - m_hat_1_star[1];
  e[2] = z_ratio * m1z - m_hat_1_star[2];
}
/// v_c = (K_v1 + K_v2) e_hat (41).
template <class T>
inline void linear_velocity_of(const T& k_v, const T (&e_hat)[3], T (&v)[3]) {
  for (int i = 0; i < 3; ++i) v[i] = k_v * e_hat[i];  // (41)
}

/// Saturation by uniform scaling of the twist (direction kept): |v| <= v_max, |w| <= omega_max
/// (0: no limit), the norms as sqrt((x^2 + y^2) + z^2).
template <class T>
inline void saturate_twist_of(T (&v)[3], T (&w)[3], const T& v_max, const T& omega_max) {
  if (!any_lane((v_max > 0.0) | (omega_max > 0.0))) return;
  T vn, wn;
  lane_sqrt_pair((v[0] * v[0] + v[1] * v[1]) + v[2] * v[2],
                 (w[0] * w[0] + w[1] * w[1]) + w[2] * w[2], vn, wn);
  T scale = T{} + 1.0;
  scale = ((v_max > 0.0) & (vn > v_max)) ? v_max / vn : scale;
  scale = ((omega_max > 0.0) & (wn * scale > omega_max)) ? omega_max / wn : scale;
  const auto scaled = scale < 1.0;
  for (int i = 0; i < 3; ++i) {
    v[i] = scaled ? v[i] * scale : v[i];
    w[i] = scaled ? w[i] * scale : w[i];
  }
}

}  // namespace
