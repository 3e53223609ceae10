// The pixel noise's standard normals written once over the number type, like the step's stages
// (step_kernel.hpp): Box-Muller on four uniforms, with msun's log and sincos written the same
// way (msun_log.hpp, msun_sincos.hpp). T = double is vsrobust::normal4 (src/maths/random.cpp), the
// normals of every noise draw; T = a lane vector of K doubles draws K trials' normals in one
// pass (the sweep's lanes, lanes_step.hpp, on the uniforms of each lane's own counters), so a
// lane's normals are normal4's bits (tests/test_lanes_step.cpp and the digests on every path; the
// log and sincos lane by lane: tests/test_elementary.cpp).
//
// In an unnamed namespace, calling only the compiler's builtins and msun's C functions: the
// header is compiled with -mavx2 too (lanes_avx2.cpp; ctest lanes_avx2_internal).
#pragma once

#include "maths/msun_log.hpp"
#include "maths/msun_sincos.hpp"

namespace {

/// Four standard normals from four uniforms in (0, 1) by Box-Muller: with r0 = sqrt(-2 ln u0),
/// r1 = sqrt(-2 ln u2), (r0 cos 2 pi u1, r0 sin 2 pi u1, r1 cos 2 pi u3, r1 sin 2 pi u3).
template <class T>
[[gnu::always_inline]] inline void box_muller_of(const T (&u)[4], T (&n)[4]) {
  constexpr double kTwoPi = 6.283185307179586476925;
  T r0, r1, sa, ca, sb, cb;
  lane_sqrt_pair(T(-2.0 * log_of(u[0])), T(-2.0 * log_of(u[2])), r0, r1);
  sincos_of(T(kTwoPi * u[1]), sa, ca);
  sincos_of(T(kTwoPi * u[3]), sb, cb);
  n[0] = r0 * ca, n[1] = r0 * sa, n[2] = r1 * cb, n[3] = r1 * sb;
}

/// normal4's normals of every lane of T where on holds, lane l's from the four uniforms
/// uniform(l, u) puts in u (uniform4's of the lane's own counter): vsrobust::normal4 for a
/// double, the sweep's lanes' pixel noise for a lane vector (elsewhere the normals of halves).
template <class T, class M, class Uniform>
[[gnu::always_inline]] inline void normal4_of(const M& on, const Uniform& uniform, T (&n)[4]) {
  T u[4];
  for (int c = 0; c < 4; ++c) u[c] = T{} + 0.5;
  for (int l = 0; l < lanes_of<T>(); ++l) {
    if (!lane_get(on, l)) continue;
    double d[4];
    uniform(l, d);
    for (int c = 0; c < 4; ++c) lane_set(u[c], l, d[c]);
  }
  box_muller_of(u, n);
}

}  // namespace
