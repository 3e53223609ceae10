// The path metrics' sample (PathMetrics::add, docs/path-metrics.md) written once over a number
// type T, like the step's stages (step_kernel.hpp): T = double for one trial (simulator.cpp's
// PathMetrics), a lane vector of K doubles for K trials side by side (the sweep's lanes,
// lanes_step.hpp's path_add_lanes). Both are this source, so the same IEEE operations in the
// same written order: a lane's metrics are the scalar ones' bits (the regression digests on
// every path and tests/test_lanes_step.cpp check it). The order is Eigen 3.4's for the
// expressions the scalar metrics were first written in (a 3-vector's norm (x0 + x1) + x2, a
// strided row's dot product x0 + (x1 + x2), a 4-vector's (x0 + x2) + (x1 + x3)).
//
// In an unnamed namespace, calling only the compiler's builtins and msun's atan2 by its C name:
// the header is compiled with -mavx2 too (lanes_avx2.cpp; ctest lanes_avx2_internal).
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
/// not). The atan2 lane by lane.
template <class T, class QA, class QB>
inline T quaternion_angle_of(const QA& a, const QB& b_in) {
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
  T r = nm;
  for (int l = 0; l < lanes_of<T>(); ++l)
    lane_set(r, l, 4.0 * vsrobust_msun_atan2(lane_get(nm, l), lane_get(np, l)));
  return r;
}

/// The number of T entries of a PathAccumulator<T> (all its members are T).
constexpr int kPathEntries =
    static_cast<int>(sizeof(vsrobust::detail::PathAccumulator<double>) / sizeof(double));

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
  // (a field is written where take holds; a double's caller adds only samples it takes)
  const auto put = [&take](T& to, const T& x) {
    if constexpr (std::is_arithmetic_v<T>)
      to = x;
    else
      to = take ? x : to;
  };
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

/// Lane l of a K-lane accumulator, to and from one trial's.
template <class L>
inline void path_put_lane(vsrobust::detail::PathAccumulator<L>& a, int l,
                          const vsrobust::detail::PathAccumulator<double>& x) {
  static_assert(sizeof(a) == kPathEntries * sizeof(L), "every member is a lane vector");
  L* to = &a.o_star[0];
  const double* from = &x.o_star[0];
  for (int k = 0; k < kPathEntries; ++k) to[k][l] = from[k];
}
template <class L>
inline void path_get_lane(const vsrobust::detail::PathAccumulator<L>& a, int l,
                          vsrobust::detail::PathAccumulator<double>& x) {
  const L* from = &a.o_star[0];
  double* to = &x.o_star[0];
  for (int k = 0; k < kPathEntries; ++k) to[k] = from[k][l];
}

}  // namespace
