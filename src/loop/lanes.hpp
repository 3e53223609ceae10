// The pose's lanes (PoseLanes) and three stages on plain doubles (the *_soa functions, for the
// benchmark, the test and lanes_avx2.cpp): pose_update_zoh, quaternion_from_rotation and
// homography_4pt_pair (both sets' in K lanes each). Their arithmetic is step_kernel.hpp's, the
// scalar code's own source, so each lane's result has the scalar one's bits wherever it is not NaN
// (a NaN's sign and payload depend on which operand the compiler puts first); tests/test_lanes.cpp
// checks it lane by lane, bench_lanes.cpp times them. lanes_step.hpp builds the whole step.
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

#include "maths/elementary.hpp"
#include "maths/step_kernel.hpp"

namespace {

/// K poses and twists, one trial a lane: R row-major, R[3 * i + j] = R(i, j).
template <int K>
struct PoseLanes {
  Lane<K> R[9], x[3], v[3], w[3];
};

/// (R, x_f) <- exp(-xi^ dt) (R, x_f) for every lane: pose_update_zoh's (step_kernel.hpp).
template <int K>
inline void pose_update_zoh_lanes(PoseLanes<K>& p, double dt) {
  pose_update_zoh_of<3, 1>(p.R, p.x, p.v, p.w, dt);
}

/// The lane functions on plain doubles, for callers in translation units compiled for another
/// instruction set: the arrays are the lane structures' own memory (entry k of trial l at
/// k * K + l; the homographies' by pair_entry), in place, aligned to the lane vectors (8 K
/// bytes). The casts rely on GCC's and Clang's rule that a vector type may alias its element
/// type (not ISO C++'s: these are their extensions anyway).
template <int K>
inline void pose_update_zoh_soa(double* state, double dt) {
  // state: R (9 K), x (3 K), v (3 K), w (3 K), as PoseLanes
  static_assert(sizeof(PoseLanes<K>) == 18 * K * sizeof(double), "PoseLanes is the doubles");
  assert(reinterpret_cast<std::uintptr_t>(state) % alignof(PoseLanes<K>) == 0);
  pose_update_zoh_lanes(*reinterpret_cast<PoseLanes<K>*>(state), dt);
}

/// K trials' two homographies (StepLanes::H's layout: pair_entry) in place.
template <int K>
inline void homography_4pt_pair_soa(double* h, double tol) {
  using H = HomographyOf<Lane<K>>;
  static_assert(sizeof(H) == kHEntries * sizeof(Lane<K>), "the doubles");
  static_assert(offsetof(H, conditioning_src) == kHConditioningSrc * sizeof(Lane<K>) &&
                    offsetof(H, conditioning) == kHConditioning * sizeof(Lane<K>),
                "HomographyEntry is the layout");
  assert(reinterpret_cast<std::uintptr_t>(h) % alignof(H) == 0);
  homography_4pt_pair_lanes<2>(*reinterpret_cast<H(*)[2]>(h), tol);
}

/// R (9 K) to q (4 K).
template <int K>
inline void quaternion_from_rotation_soa(const double* R, double* q) {
  assert(reinterpret_cast<std::uintptr_t>(R) % alignof(Lane<K>) == 0 &&
         reinterpret_cast<std::uintptr_t>(q) % alignof(Lane<K>) == 0);
  quaternion_from_rotation_of<3, 1>(reinterpret_cast<const Lane<K>*>(R),
                                    *reinterpret_cast<Lane<K>(*)[4]>(q));  // (step_kernel.hpp)
}

}  // namespace
