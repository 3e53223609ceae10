// The path metrics' sample (PathMetrics::add, docs/path-metrics.md) written once over a number
// type T, like the step's stages (step_kernel.hpp): T = double for one trial (simulator.cpp's
// PathMetrics), a lane vector of K doubles for K trials side by side (the sweep's lanes,
// lanes_step.hpp's record_lanes), and so are RunRecorder's numbers of a step (record_add_of). Both
// are this source, so the same IEEE operations in the same written order: a lane's metrics are the
// scalar ones' bits (the regression digests on every path and tests/test_lanes_step.cpp check it).
// The order is Eigen 3.4's for the expressions the scalar metrics were first written in (a
// 3-vector's norm (x0 + x1) + x2, a strided row's dot product x0 + (x1 + x2), a 4-vector's (x0 +
// x2) + (x1 + x3)).
//
// In an unnamed namespace, calling only the compiler's builtins (and msun's functions by their C
// names): the header is compiled with -mavx2 too (lanes_avx2.cpp; ctest lanes_avx2_internal).
#pragma once

#include "maths/elementary.hpp"
#include "maths/step_kernel.hpp"
#include "vsrobust/simulator.hpp"

namespace {

/// std::max(a, b) lane by lane: a < b ? b : a (a NaN b keeps a).
template <class T>
inline T max_of(const T& a, const T& b) {
  return a < b ? b : a;
}

/// The geodesic angle between the rotations of unit quaternions a and b (either sign): with phi
/// the angle between a and +-b on S^3, the rotation between them turns by 2 phi, and
/// phi = 2 atan2(||a - b||, ||a + b||) keeps full relative accuracy at small angles (acos does
/// not). (msun's atan2 in lanes: msun_atan.hpp.)
template <class T, class QA, class QB>
[[gnu::always_inline]] inline T quaternion_angle_of(const QA& a, const QB& b_in) {
  const T dot = (a[0] * b_in[0] + a[2] * b_in[2]) + (a[1] * b_in[1] + a[3] * b_in[3]);
  const auto flip = dot < 0.0;
  T m[4], p[4];
  for (int i = 0; i < 4; ++i) {
    const T b = flip ? T(-b_in[i]) : T(b_in[i]);
    m[i] = a[i] - b;
    p[i] = a[i] + b;
  }
  const T m2 = (m[0] * m[0] + m[2] * m[2]) + (m[1] * m[1] + m[3] * m[3]);
  const T p2 = (p[0] * p[0] + p[2] * p[2]) + (p[1] * p[1] + p[3] * p[3]);
  T nm, np;
  lane_sqrt_pair(m2, p2, nm, np);
  return 4.0 * atan2_of(nm, np);
}

/// to <- x where take holds (a lane mask; for a double, always: its caller adds only the
/// samples it takes).
template <class M, class T>
inline void put_where(const M& take, T& to, const T& x) {
  if constexpr (std::is_arithmetic_v<T>)
    to = x;
  else
    to = take ? x : to;
}

/// a <- the state after one more sample where take holds (a lane mask; for a double, true):
/// the pose (R row-major: an array of 9 or a Matrix3d, read by entry(); x_f), its quaternion q
/// (any sign), the true target pixels (pixel(i, c): coordinate c of pixel i, n of them),
/// whether a target / vanishing point is outside the image, the twist commanded (v, w) and the
/// time t.
template <class T, class M, class TR, class TX, class TQ, class Pixel, class TV>
[[gnu::always_inline]] inline void path_add_of(vsrobust::detail::PathAccumulator<T>& a,
                                               const M& take, const T& t, const TR& R,
                                               const TX& x_f, const TQ& q, const Pixel& pixel,
                                               int n, const M& targets_outside,
                                               const M& vanishing_outside, const TV& v,
                                               const TV& w) {
  const T zero = T{}, one = T{} + 1.0;
  const auto put = [&take](T& to, const T& x) { put_where(take, to, x); };
  // c = -(R' x_f), the camera centre in F* (x = R x* + x_f = 0); the target centre's z in F
  T c[3];
  for (int i = 0; i < 3; ++i)
    c[i] = -((entry(R, i) * x_f[0] + entry(R, 3 + i) * x_f[1]) + entry(R, 6 + i) * x_f[2]);
  const T depth =
      (entry(R, 6) * a.o_star[0] + (entry(R, 7) * a.o_star[1] + entry(R, 8) * a.o_star[2])) +
      x_f[2];
  const auto first = a.started == 0.0;
  T c0[3], d[3], step;
  for (int i = 0; i < 3; ++i) {
    c0[i] = first ? c[i] : a.c0[i];
    d[i] = c[i] - a.c_prev[i];
  }
  lane_sqrt(squared_norm3(d), step);
  const T turn = quaternion_angle_of<T>(a.q_prev, q);
  // Distance from the segment [c(0), c* = 0]: the foot of the perpendicular clamped to it
  // (std::clamp: a NaN stays NaN). The maxima of norms are kept squared, their roots taken in
  // stats() (the root is monotonic: the same numbers, without a square root per step).
  const T c0_sq = squared_norm3(c0);
  const T along = ((c[0] * c0[0] + c[1] * c0[1]) + c[2] * c0[2]) / c0_sq;
  const T s = c0_sq > 0.0 ? (along < 0.0 ? zero : (along > 1.0 ? one : along)) : zero;
  T off[3];
  for (int i = 0; i < 3; ++i) off[i] = c[i] - s * c0[i];
  T excursion2 = a.excursion2;
  for (int i = 0; i < n; ++i) {
    const T du = pixel(i, 0) - a.centre[0], dv = pixel(i, 1) - a.centre[1];
    excursion2 = max_of(excursion2, du * du + dv * dv);
  }
  const auto fov_now = targets_outside & (a.fov_exit == 0.0);
  put(a.length, first ? a.length : a.length + step);
  put(a.rotation, first ? a.rotation : a.rotation + turn);
  put(a.line2, max_of(a.line2, squared_norm3(off)));
  put(a.max_depth, max_of(first ? depth : a.max_depth, depth));
  put(a.start_depth, first ? depth : a.start_depth);
  put(a.excursion2, excursion2);
  put(a.t_fov_exit, fov_now ? t : a.t_fov_exit);
  put(a.fov_exit, fov_now ? one : a.fov_exit);
  put(a.vp_exit, vanishing_outside ? one : a.vp_exit);
  put(a.v2, max_of(a.v2, squared_norm3(v)));
  put(a.omega2, max_of(a.omega2, squared_norm3(w)));
  for (int i = 0; i < 3; ++i) {
    put(a.c0[i], c0[i]);
    put(a.c_prev[i], c[i]);
  }
  for (int i = 0; i < 4; ++i) {
    put(a.q0[i], first ? T(q[i]) : a.q0[i]);
    put(a.q_prev[i], T(q[i]));
  }
  put(a.started, one);
}

/// a <- RunRecorder's numbers of one more step where take holds (a lane mask; for a double,
/// true), in the order after_observe first computed them (simulator.cpp): first where the step
/// is the run's first (k = 0), the state's V, its true quaternion q, q kept continuous (q_cont),
/// the applied estimate q_hat, e, the true target pixels (pixel(i, c)) and the desired ones
/// (p_star(i, c)), n of them, and 1 / n.
template <class T, class M, class TQ, class TE, class Pixel, class PStar>
[[gnu::always_inline]] inline void record_add_of(vsrobust::detail::RecorderNumbers<T>& a,
                                                 const M& take, const M& first, const T& V,
                                                 const TQ& q, const TQ& q_cont, const TQ& q_hat,
                                                 const TE& e, const Pixel& pixel,
                                                 const PStar& p_star, int n, double inv_n) {
  const T zero = T{}, one = T{} + 1.0;
  const auto put = [&take](T& to, const T& x) { put_where(take, to, x); };
  T pixel_max2 = zero, pixel_err2 = zero;
  for (int i = 0; i < n; ++i) {
    const T du = p_star(i, 0) - pixel(i, 0), dv = p_star(i, 1) - pixel(i, 1);
    const T err2 = du * du + dv * dv;
    pixel_max2 = max_of(pixel_max2, err2);
    pixel_err2 = pixel_err2 + inv_n * err2;
  }
  put(a.qv2, (q[1] * q[1] + q[2] * q[2]) + q[3] * q[3]);
  put(a.e2, squared_norm3(e));
  put(a.pixel_max2, pixel_max2);
  put(a.pixel_err2, pixel_err2);
  put(a.max_pixel2, max_of(a.max_pixel2, pixel_max2));
  put(a.max_V_increase, first ? a.max_V_increase : max_of(a.max_V_increase, V - a.prev_V));
  // V' and V_c on the branch the loop applies, read at its first step from the applied q_hat_v:
  // q_v' q_hat_v = +-gamma q_v' A~ q_v, of the branch's sign under (47) (Remark 1's function on
  // the minus branch; at theta = pi rounding picks the branch, whatever the sign policy).
  const T dot = (q_cont[1] * q_hat[1] + q_cont[2] * q_hat[2]) + q_cont[3] * q_hat[3];
  const T minus = first ? (dot < 0.0 ? one : zero) : a.lyap_minus;
  put(a.lyap_minus, minus);
  const auto on_minus = minus != 0.0;
  // The largest step increase relative to the value at that step, above the floor.
  const T Vp = lyapunov_of(q_cont, e, on_minus, 1.0);
  put(a.max_Vp_increase,
      first ? a.max_Vp_increase
            : (a.prev_Vp > a.lyap_floor ? max_of(a.max_Vp_increase, (Vp - a.prev_Vp) / a.prev_Vp)
                                        : a.max_Vp_increase));
  const auto finite_c = (a.lyap_weight - a.lyap_weight) == 0.0;  // std::isfinite
  const T Vc = lyapunov_of(q_cont, e, on_minus, a.lyap_weight);
  put(a.max_Vc_increase,
      finite_c ? (first ? a.max_Vc_increase
                        : (a.prev_Vc > a.lyap_floor
                               ? max_of(a.max_Vc_increase, (Vc - a.prev_Vc) / a.prev_Vc)
                               : a.max_Vc_increase))
               : a.max_Vc_increase);
  put(a.prev_Vc, finite_c ? Vc : a.prev_Vc);
  put(a.prev_V, V);
  put(a.prev_Vp, Vp);
}

/// Lane l of a K-lane accumulator (A<L>: PathAccumulator, RecorderNumbers, every member an L),
/// to and from one trial's.
template <template <class> class A, class L>
inline void put_lane(A<L>& a, int l, const A<double>& x) {
  constexpr int n = static_cast<int>(sizeof(A<double>) / sizeof(double));
  static_assert(sizeof(A<L>) == n * sizeof(L), "every member is a lane vector");
  L* to = reinterpret_cast<L*>(&a);
  const double* from = reinterpret_cast<const double*>(&x);
  for (int k = 0; k < n; ++k) to[k][l] = from[k];
}
template <template <class> class A, class L>
inline void get_lane(const A<L>& a, int l, A<double>& x) {
  constexpr int n = static_cast<int>(sizeof(A<double>) / sizeof(double));
  static_assert(sizeof(A<L>) == n * sizeof(L), "every member is a lane vector");
  const L* from = reinterpret_cast<const L*>(&a);
  double* to = reinterpret_cast<double*>(&x);
  for (int k = 0; k < n; ++k) to[k] = from[k][l];
}

}  // namespace
