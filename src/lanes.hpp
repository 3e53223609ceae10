// A measurement of SIMD across trials on three stages of the step (docs/performance.md, "SIMD
// across trials, sized and tried on three stages"): pose_update_zoh, quaternion_from_rotation
// (src/geometry.cpp) and homography_4pt_pair (include/vsrobust/homography.hpp) for K trials at
// once, one trial a lane (two for the homographies) of GCC's vector extensions, every lane the
// same IEEE operations in the same order as the scalar function (Eigen's order where the scalar
// one is an Eigen expression, as its SSE2 code sums: a build with other packets, or
// EIGEN_DONT_VECTORIZE, sums otherwise, which the test would find), so each lane's result has
// the scalar one's bits wherever it is not NaN (a NaN's sign and payload depend on which
// operand the compiler puts first, in either code). lanes_step.hpp builds the whole step on
// them (the sweep's rows come through it); bench_lanes.cpp times them against the scalar
// stages, and tests/test_lanes.cpp checks them against them lane by lane.
//
// Everything is in an unnamed namespace: the header is compiled twice, for the build's
// baseline (SSE2: a K = 4 vector is two instructions) and with -mavx2 (no FMA: the same
// operations), and each translation unit must keep its own code. For the same reason it calls
// no inline function with external linkage (which an unoptimised build emits as a weak
// symbol, compiled for AVX2, that the linker may pick for the baseline's callers too): msun's
// sincos by its C name, and the compiler's builtins for sqrt, isnan and infinity (ctest
// lanes_avx2_internal checks the object's symbols).
#pragma once

#include <cassert>
#include <cstddef>
#include <cstdint>

#include "elementary.hpp"

namespace {

template <int K>
struct LaneType {
  typedef double type __attribute__((vector_size(8 * K)));
};
template <int K>
using Lane = typename LaneType<K>::type;

constexpr double kInf = __builtin_inf();

/// r = the square root of x, lane by lane (an out-parameter: a vector returned by value from a
/// function that is not inlined would change the ABI between the two instruction sets).
template <class L>
inline void lane_sqrt(const L& x, L& r) {
  for (int l = 0; l < static_cast<int>(sizeof(L) / sizeof(double)); ++l)
    r[l] = __builtin_sqrt(x[l]);
}

/// Whether a mask (a comparison of lane vectors: all ones where it holds) holds in some lane,
/// in every lane.
template <class M>
inline bool any_lane(const M& m) {
  for (int l = 0; l < static_cast<int>(sizeof(M) / sizeof(m[0])); ++l)
    if (m[l]) return true;
  return false;
}
template <class M>
inline bool all_lanes(const M& m) {
  return !any_lane(~m);
}

/// K poses and twists, one trial a lane: R row-major, R[3 * i + j] = R(i, j).
template <int K>
struct PoseLanes {
  Lane<K> R[9], x[3], v[3], w[3];
};

/// (R, x_f) <- exp(-xi^ dt) (R, x_f) for every lane: pose_update_zoh's operations.
template <int K>
inline void pose_update_zoh_lanes(PoseLanes<K>& p, double dt) {
  using L = Lane<K>;
  // (A scalar operand of a vector operation is every lane's.)
  const double mdt = -dt;
  const L w0 = mdt * p.w[0], w1 = mdt * p.w[1], w2 = mdt * p.w[2];
  const L v0 = mdt * p.v[0], v1 = mdt * p.v[1], v2 = mdt * p.v[2];
  const L theta_sq = (w0 * w0 + w1 * w1) + w2 * w2;
  // exp_coefficients: the series below theta^2 < 1e-6, the closed forms above (their sin and
  // cos lane by lane, msun's scalar functions, for every lane once one needs them).
  const L d1a = theta_sq / 6.0, d1b = theta_sq / 24.0;
  const L d2a = theta_sq / 20.0, d2b = theta_sq / 30.0;
  const L d3a = theta_sq / 120.0, d3b = theta_sq / 42.0;
  L A = 1.0 - d1a * (1.0 - d2a), B = 0.5 - d1b * (1.0 - d2b), C = 1.0 / 6.0 - d3a * (1.0 - d3b);
  const auto series = theta_sq < 1e-6;
  if (!all_lanes(series)) {
    L theta{}, s{}, c{};
    lane_sqrt(theta_sq, theta);
    for (int l = 0; l < K; ++l) {
      double sl, cl;
      vsrobust_msun_sincos(theta[l], &sl, &cl);  // elementary::sincos
      s[l] = sl;
      c[l] = cl;
    }
    const L Ac = s / theta, Bc = (1.0 - c) / theta_sq, Cc = (theta - s) / (theta_sq * theta);
    A = series ? A : Ac;
    B = series ? B : Bc;
    C = series ? C : Cc;
  }
  const L q00 = -(w2 * w2 + w1 * w1), q11 = -(w2 * w2 + w0 * w0), q22 = -(w1 * w1 + w0 * w0);
  const L q01 = w1 * w0, q02 = w2 * w0, q12 = w2 * w1;
  L S[3][3], J[3][3];
  auto expand = [&](const L& a, const L& b, L(&X)[3][3]) {
    const L s01 = b * q01, s02 = b * q02, s12 = b * q12;
    const L a0 = a * w0, a1 = a * w1, a2 = a * w2;
    X[0][0] = 1.0 + b * q00, X[1][1] = 1.0 + b * q11, X[2][2] = 1.0 + b * q22;
    X[0][1] = s01 - a2, X[1][0] = a2 + s01;
    X[0][2] = a1 + s02, X[2][0] = s02 - a1;
    X[1][2] = s12 - a0, X[2][1] = a0 + s12;
  };
  expand(A, B, S);
  expand(B, C, J);
  const L t0 = (J[0][0] * v0 + J[0][1] * v1) + J[0][2] * v2;
  const L t1 = (J[1][0] * v0 + J[1][1] * v1) + J[1][2] * v2;
  const L t2 = J[2][0] * v0 + (J[2][1] * v1 + J[2][2] * v2);
  L Rn[9];
  for (int j = 0; j < 3; ++j) {
    const L r0 = p.R[j], r1 = p.R[3 + j], r2 = p.R[6 + j];
    Rn[j] = (S[0][0] * r0 + S[0][1] * r1) + S[0][2] * r2;
    Rn[3 + j] = (S[1][0] * r0 + S[1][1] * r1) + S[1][2] * r2;
    Rn[6 + j] = S[2][0] * r0 + (S[2][1] * r1 + S[2][2] * r2);
  }
  const L x0 = p.x[0], x1 = p.x[1], x2 = p.x[2];
  p.x[0] = ((S[0][0] * x0 + S[0][1] * x1) + S[0][2] * x2) + t0;
  p.x[1] = ((S[1][0] * x0 + S[1][1] * x1) + S[1][2] * x2) + t1;
  p.x[2] = (S[2][0] * x0 + (S[2][1] * x1 + S[2][2] * x2)) + t2;
  for (int k = 0; k < 9; ++k) p.R[k] = Rn[k];
}

/// quaternion_from_rotation (src/geometry.cpp) for every lane: Shepperd's four cases chosen per
/// lane, and, as every case is one square root, one division and three products, the case's
/// operands selected first, so the lanes share one square root and one division (not four).
/// R as in PoseLanes; q = (q0, q_v).
template <int K>
inline void quaternion_from_rotation_lanes(const Lane<K> (&R)[9], Lane<K> (&q)[4]) {
  using L = Lane<K>;
  const L d0 = R[0], d1 = R[4], d2 = R[8];
  const L tr = d0 + (d1 + d2);  // Eigen's trace (its order of summation)
  const auto c0 = (tr >= d0) & (tr >= d1) & (tr >= d2);
  const auto c1 = ~c0 & (d0 >= d1) & (d0 >= d2);
  const auto c2 = ~c0 & ~c1 & (d1 >= d2);
  // The argument of the root: 1 + tr, 1 + d0 - d1 - d2, 1 - d0 + d1 - d2, 1 - d0 - d1 + d2.
  // (m ? a : b: lane by lane, a where the mask m is set, else b)
  const L arg =
      c0 ? 1.0 + tr
         : (c1 ? ((1.0 + d0) - d1) - d2 : (c2 ? ((1.0 - d0) + d1) - d2 : ((1.0 - d0) - d1) + d2));
  const L a = 0.0 < arg ? arg : L{};  // std::max(0.0, arg)
  L root;
  lane_sqrt(a, root);
  const L big = 0.5 * root;
  const L f = 0.25 / big;
  const L m12 = R[5] - R[7], m20 = R[6] - R[2], m01 = R[1] - R[3];  // differences
  const L p01 = R[1] + R[3], p02 = R[2] + R[6], p12 = R[5] + R[7];  // sums
  // The three products of each case at the places they go; big at the case's own.
  q[0] = c0 ? big : f * (c1 ? m12 : (c2 ? m20 : m01));
  q[1] = c0 ? f * m12 : (c1 ? big : f * (c2 ? p01 : p02));
  q[2] = (c0 | c1) ? f * (c0 ? m20 : p01) : (c2 ? big : f * p12);
  q[3] = (c0 | c1 | c2) ? f * (c0 ? m01 : (c1 ? p02 : p12)) : big;
  const auto flip = q[0] < 0.0;  // (25)
  for (int i = 0; i < 4; ++i) q[i] = flip ? -q[i] : q[i];
  // q / q.norm(): Eigen's squared norm of a Vector4d on two-lane packets sums
  // (q0^2 + q2^2) + (q1^2 + q3^2).
  const L n2 = (q[0] * q[0] + q[2] * q[2]) + (q[1] * q[1] + q[3] * q[3]);
  L n;
  lane_sqrt(n2, n);
  for (int i = 0; i < 4; ++i) q[i] = q[i] / n;
}

/// The two four-point homographies of a step (homography_4pt_pair with a bound tol,
/// include/vsrobust/homography.hpp) for K trials in 2 K lanes: lane 2 t + h is homography h of
/// trial t (h = 0 the vanishing points, 1 the target points), as the library's pair has them
/// in its two lanes. In: the moving points u, v, the prepared sides' to_basis (row-major),
/// det_to_basis and conditioning. Out: G (row-major), det G, the conditioning (+inf where the
/// proof without roots holds for both of a trial's homographies, as in the library).
template <int K>
struct HomographyLanes {
  Lane<2 * K> u[4], v[4], X[9], det_to_basis, conditioning_src;  // in
  Lane<2 * K> G[9], det, conditioning;                           // out
};
/// Where each member starts, in entries of 2 K doubles (homography_4pt_pair_soa's arrays).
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

template <int K>
inline void homography_4pt_pair_lanes(HomographyLanes<K>& h, double tol) {
  using L = Lane<2 * K>;
  constexpr int W = 2 * K;
  // centred_planar_basis
  const L cx = (((h.u[0] + h.u[1]) + h.u[2]) + h.u[3]) * 0.25;
  const L cy = (((h.v[0] + h.v[1]) + h.v[2]) + h.v[3]) * 0.25;
  L x[4], yy[4], r2[4];
  for (int i = 0; i < 4; ++i) {
    x[i] = h.u[i] - cx;
    yy[i] = h.v[i] - cy;
    r2[i] = x[i] * x[i] + yy[i] * yy[i];
  }
  const L c23x = yy[1] - yy[2], c23y = x[2] - x[1], c23z = x[1] * yy[2] - yy[1] * x[2];
  const L c31x = yy[2] - yy[0], c31y = x[0] - x[2], c31z = x[2] * yy[0] - yy[2] * x[0];
  const L c12x = yy[0] - yy[1], c12y = x[1] - x[0], c12z = x[0] * yy[1] - yy[0] * x[1];
  const L D0 = x[0] * c23x + yy[0] * c23y + c23z;
  const L D1 = x[3] * c23x + yy[3] * c23y + c23z;
  const L D2 = x[3] * c31x + yy[3] * c31y + c31z;
  const L D3 = x[3] * c12x + yy[3] * c12y + c12z;
  const L d0 = D0 * D0, d1 = D1 * D1, d2 = D2 * D2, d3 = D3 * D3;
  const L finite = 0.0 * ((d0 + d1) + (d2 + d3));  // +-0, or NaN for a point not finite
  // conditioning_at_least, and proven for a trial where both of its lanes pass
  bool proven[K];
  for (int t = 0; t < K; ++t) proven[t] = false;
  if (tol >= 1e-100 && tol <= 1.0) {
    const L S = ((r2[0] + r2[1]) + r2[2]) + r2[3];
    const double T = tol * tol * (1.0 + 1e-10);
    L worst = L{} + kInf;
    const double cs[2] = {8.0, 32.0};
    for (const double c : cs) {
      L q[4];
      for (int i = 0; i < 4; ++i) q[i] = c * r2[i] + S;
      const L q12 = q[1] * q[2], q03 = q[0] * q[3];
      const L cS = (c * c) * S;
      const L a0 = cS * d0 - T * (q[0] * q12), a1 = cS * d1 - T * (q[3] * q12);
      const L a2 = cS * d2 - T * (q03 * q[2]), a3 = cS * d3 - T * (q03 * q[1]);
      // worst.min(a0.min(a1)).min(a2.min(a3)); Eigen's a.min(b) is b < a ? b : a
      const L m01 = a1 < a0 ? a1 : a0, m23 = a3 < a2 ? a3 : a2;
      const L w = m01 < worst ? m01 : worst;
      worst = m23 < w ? m23 : w;
    }
    const auto ok =
        (S >= 1e-30) & (S <= 1e30) & (worst >= 0.0) & (finite == 0.0) & (h.conditioning_src >= tol);
    for (int t = 0; t < K; ++t) proven[t] = ok[2 * t] && ok[2 * t + 1];
  }
  bool all_proven = true;
  for (int t = 0; t < K; ++t) all_proven = all_proven && proven[t];
  if (all_proven) {
    h.conditioning = L{} + kInf;
  } else {  // planar_conditioning
    L dist[4] = {};
    for (int i = 0; i < 4; ++i) lane_sqrt(r2[i], dist[i]);
    const L m = (((dist[0] + dist[1]) + dist[2]) + dist[3]) * 0.25;
    const L inv_m2 = 1.0 / (m * m), s4 = 4.0 * inv_m2 * inv_m2;
    L Q[4];
    for (int i = 0; i < 4; ++i) Q[i] = 2.0 * r2[i] * inv_m2 + 1.0;
    const L Q12 = Q[1] * Q[2], Q03 = Q[0] * Q[3];
    const L P0 = Q[0] * Q12, P1 = Q[3] * Q12, P2 = Q03 * Q[2], P3 = Q03 * Q[1];
    const L P01 = P0 * P1, P23 = P2 * P3;
    const L N0 = d0 * P1 * P23, N1 = d1 * P0 * P23, N2 = d2 * P3 * P01, N3 = d3 * P2 * P01;
    const L N01 = N1 < N0 ? N1 : N0, N23 = N3 < N2 ? N3 : N2;  // N0.min(N1).min(N2.min(N3))
    const L ratio = s4 * (N23 < N01 ? N23 : N01) / (P01 * P23);
    L root;
    lane_sqrt(ratio, root);
    const L cond = (m > 0.0 ? root : L{}) + finite;
    for (int l = 0; l < W; ++l) {  // min_or_nan(the prepared side's, this side's)
      const double a = h.conditioning_src[l], b = cond[l];
      h.conditioning[l] = proven[l / 2] ? kInf : (__builtin_isnan(b) || b < a ? b : a);
    }
  }
  // planar_homographies
  h.det = ((D0 * D1) * (D2 * D3)) * h.det_to_basis;
  for (int j = 0; j < 3; ++j) {
    const L e0 = D1 * h.X[j], e1 = D2 * h.X[3 + j], e2 = D3 * h.X[6 + j];
    h.G[j] = h.u[0] * e0 + h.u[1] * e1 + h.u[2] * e2;
    h.G[3 + j] = h.v[0] * e0 + h.v[1] * e1 + h.v[2] * e2;
    h.G[6 + j] = e0 + e1 + e2;
  }
}

/// The lane functions on plain doubles, for callers in translation units compiled for another
/// instruction set: the arrays are the lane structures' own memory (entry k of trial l at
/// k * K + l), in place, aligned to the lane vectors (8 K bytes, 16 K for the homographies'
/// 2 K lanes). The casts rely on GCC's and Clang's rule that a vector type may alias its
/// element type (not ISO C++'s: these are their extensions anyway).
template <int K>
inline void pose_update_zoh_soa(double* state, double dt) {
  // state: R (9 K), x (3 K), v (3 K), w (3 K), as PoseLanes
  static_assert(sizeof(PoseLanes<K>) == 18 * K * sizeof(double), "PoseLanes is the doubles");
  assert(reinterpret_cast<std::uintptr_t>(state) % alignof(PoseLanes<K>) == 0);
  pose_update_zoh_lanes(*reinterpret_cast<PoseLanes<K>*>(state), dt);
}

/// HomographyLanes<K> as kHEntries entries of 2 K doubles, in place.
template <int K>
inline void homography_4pt_pair_soa(double* h, double tol) {
  static_assert(sizeof(HomographyLanes<K>) == kHEntries * sizeof(Lane<2 * K>), "the doubles");
  static_assert(
      offsetof(HomographyLanes<K>, conditioning_src) == kHConditioningSrc * sizeof(Lane<2 * K>) &&
          offsetof(HomographyLanes<K>, conditioning) == kHConditioning * sizeof(Lane<2 * K>),
      "HomographyEntry is the layout");
  assert(reinterpret_cast<std::uintptr_t>(h) % alignof(HomographyLanes<K>) == 0);
  homography_4pt_pair_lanes(*reinterpret_cast<HomographyLanes<K>*>(h), tol);
}

/// R (9 K) to q (4 K).
template <int K>
inline void quaternion_from_rotation_soa(const double* R, double* q) {
  assert(reinterpret_cast<std::uintptr_t>(R) % alignof(Lane<K>) == 0 &&
         reinterpret_cast<std::uintptr_t>(q) % alignof(Lane<K>) == 0);
  quaternion_from_rotation_lanes<K>(*reinterpret_cast<const Lane<K>(*)[9]>(R),
                                    *reinterpret_cast<Lane<K>(*)[4]>(q));
}

}  // namespace
