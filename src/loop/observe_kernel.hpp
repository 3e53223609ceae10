// observe()'s decisions written once for the scalar loop (observe, simulator.cpp) and the lanes
// (observe_lanes_n, lanes_step.hpp), over the number type of step_kernel.hpp's stages: the order
// of a frame's rejections. In an unnamed namespace, calling nothing: it is compiled with -mavx2
// too (lanes_avx2.cpp; ctest lanes_avx2_internal).
#pragma once

#include "maths/step_kernel.hpp"
#include "vsrobust/simulator.hpp"

namespace {

/// reject(m, why) for a frame's tests f (frame_tests_of) in check_frame's order, the first a
/// trial meets its Rejection (after a vanishing point at infinity, which the caller rejects
/// first).
template <class T, class Reject>
inline void frame_rejections_of(const FrameTests<T>& f, const Reject& reject) {
  using vsrobust::Rejection;
  reject(f.degenerate, Rejection::degenerate);
  reject(f.not_finite, Rejection::not_finite);
  reject(f.depth_ratio, Rejection::depth_ratio);
  reject(f.not_similar, Rejection::not_similar);
}

}  // namespace
