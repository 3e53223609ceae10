// A measurement of SIMD across trials on two stages of the step (docs/performance.md, "SIMD
// across trials, sized and tried on two stages"): pose_update_zoh and quaternion_from_rotation
// (src/geometry.cpp) for K trials at once, one trial a lane of GCC's vector extensions, every
// lane the same IEEE operations in the same order as the scalar function (Eigen's order where
// the scalar one is an Eigen expression), so each lane's result has the scalar one's bits.
// Not the library's: bench_lanes.cpp times it against the scalar stages, and
// tests/test_lanes.cpp checks it against them lane by lane, bit for bit.
//
// Everything is in an unnamed namespace: the header is compiled twice, for the build's
// baseline (SSE2: a K = 4 vector is two instructions) and with -mavx2 (no FMA: the same
// operations), and each translation unit must keep its own code.
#pragma once

#include <cmath>

#include "../../src/elementary.hpp"

namespace {

template <int K>
struct LaneType {
  typedef double type __attribute__((vector_size(8 * K)));
};
template <int K>
using Lane = typename LaneType<K>::type;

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
  bool any_closed = false;
  for (int l = 0; l < K; ++l) any_closed = any_closed || !series[l];
  if (any_closed) {
    L theta{}, s{}, c{};
    for (int l = 0; l < K; ++l) theta[l] = std::sqrt(theta_sq[l]);
    for (int l = 0; l < K; ++l) {
      const auto sc = vsrobust::elementary::sincos(theta[l]);
      s[l] = sc.s;
      c[l] = sc.c;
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
  L root{};
  for (int l = 0; l < K; ++l) root[l] = std::sqrt(a[l]);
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
  L n{};
  for (int l = 0; l < K; ++l) n[l] = std::sqrt(n2[l]);
  for (int i = 0; i < 4; ++i) q[i] = q[i] / n;
}

/// The lane functions on plain doubles, for callers in translation units compiled for another
/// instruction set: the arrays are the lane structures' own memory (entry k of trial l at
/// k * K + l; a vector type may alias its element type), aligned to 8 K bytes, in place.
/// state: R (9 K), x (3 K), v (3 K), w (3 K), as PoseLanes.
template <int K>
inline void pose_update_zoh_soa(double* state, double dt) {
  pose_update_zoh_lanes(*reinterpret_cast<PoseLanes<K>*>(state), dt);
}

/// R (9 K) to q (4 K).
template <int K>
inline void quaternion_from_rotation_soa(const double* R, double* q) {
  quaternion_from_rotation_lanes<K>(*reinterpret_cast<const Lane<K>(*)[9]>(R),
                                    *reinterpret_cast<Lane<K>(*)[4]>(q));
}

}  // namespace
