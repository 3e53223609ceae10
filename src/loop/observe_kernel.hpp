// observe()'s decisions written once for the scalar loop (observe, simulator.cpp) and the lanes
// (observe_lanes_n, lanes_step.hpp), over the number type of step_kernel.hpp's stages: the checks
// of the true view and the order of a frame's rejections. In an unnamed namespace, calling only
// the kernels' headers and its callers' callbacks: it is compiled with -mavx2 too (lanes_avx2.cpp;
// ctest lanes_avx2_internal).
#pragma once

#include <type_traits>

#include "maths/lens_kernel.hpp"
#include "maths/noise_kernel.hpp"
#include "maths/step_kernel.hpp"
#include "vsrobust/random.hpp"
#include "vsrobust/simulator.hpp"

namespace {

/// The target points' depths and field of view, on P's pinhole pixels (ProjectedPoints,
/// project_points_of): in_front where every target point is deeper than depth_min (else
/// Status::depth), outside where one in front of the first too close is outside the image (the
/// scalar loop stops at that point); keep(i, m) is given each point's pixel P.pu[i], P.pv[i]
/// where m holds (the points before the first too close: the run's true pixels). M is T's mask
/// (for a double, a bool).
template <class M, class T, int C, class Keep>
inline void target_checks_of(const ProjectedPoints<T, C>& P, int n_p, double depth_min,
                             double width, double height, M& in_front, M& outside,
                             const Keep& keep) {
  in_front = lane_not(M{});
  outside = M{};
  for (int i = 0; i < n_p; ++i) {
    in_front = in_front & (P.hz[i] > depth_min);
    outside = outside | and_not(in_front, in_image_of(P.pu[i], P.pv[i], width, height));
    keep(i, in_front);
  }
}

/// Then the rest of the view: at_infinity where a vanishing point lies at infinity (no frame:
/// Rejection::degenerate), the lens L where it is not zero (P's pixels distorted in place by
/// distort(on, u, v, z), distort_pixel_of's, where the mask on holds: the vanishing ones only
/// where none lies at infinity; outside then of the distorted target pixels), and vp_outside
/// where a vanishing point not at infinity is outside the image.
template <class M, class T, int C, class LC, class Distort>
inline void view_checks_of(ProjectedPoints<T, C>& P, int n_p, int n_v, double width, double height,
                           const LensCoefficients<LC>& L, const Distort& distort, M& outside,
                           M& at_infinity, M& vp_outside) {
  at_infinity = M{};
  for (int i = 0; i < n_v; ++i)
    at_infinity = at_infinity | at_infinity_of(P.wx[i], P.wy[i], P.wz[i]);
  const M lens_on = lane_not(lens_zero_of(L));
  if (any_lane(lens_on)) {
    const M vp_on = and_not(lens_on, at_infinity);
    M lens_outside{};
    for (int i = 0; i < n_p; ++i) {
      distort(lens_on, P.pu[i], P.pv[i], P.pz[i]);
      lens_outside = lens_outside | lane_not(in_image_of(P.pu[i], P.pv[i], width, height));
    }
    for (int i = 0; i < n_v; ++i) distort(vp_on, P.vu[i], P.vv[i], P.vz[i]);
    outside = lens_on ? lens_outside : outside;
  }
  vp_outside = M{};
  for (int i = 0; i < n_v; ++i)
    vp_outside = vp_outside | neither(at_infinity, in_image_of(P.vu[i], P.vv[i], width, height));
}

/// The whole check of the true view (observe()'s and the lanes'): target_checks_of, end(m,
/// Status::depth) where a target point is not in front, then (unless no trial is) view_checks_of,
/// flags(outside, vp_outside or at_infinity) of the trials still running (LoopState's
/// targets_outside, vanishing_outside), and with fov_fail end(m, Status::fov) where a point is
/// outside the image (FovPolicy::fail).
template <class M, class T, int C, class LC, class Keep, class Distort, class Flags, class End>
inline void true_view_of(ProjectedPoints<T, C>& P, int n_p, int n_v, double depth_min, double width,
                         double height, const LensCoefficients<LC>& lens, bool fov_fail,
                         const Keep& keep, const Distort& distort, const Flags& flags,
                         M& at_infinity, const End& end) {
  M in_front, outside, vp_outside;
  at_infinity = M{};
  target_checks_of(P, n_p, depth_min, width, height, in_front, outside, keep);
  end(lane_not(in_front), vsrobust::Status::depth);
  if (!any_lane(in_front)) return;
  view_checks_of(P, n_p, n_v, width, height, lens, distort, outside, at_infinity, vp_outside);
  flags(outside, vp_outside | at_infinity);
  if (fov_fail) end(outside | vp_outside, vsrobust::Status::fov);
}

/// observe()'s error on the true state (the scalar loop's and the lanes'): q_cont, x1 and e of
/// regulation_error_of, V and V' (lyapunov_of, c = 2 and 1), and end(m, status) where ||e||^2 is
/// above diverge_e2 (Status::diverged) or not finite (Status::numerical: the first end a trial
/// meets is its own).
template <class Q, class QC, class TR, class TX, class TV, class TM, class TO, class TL, class End>
inline void trial_error_of(const Q& q, QC& q_cont, const TR& R, const TX& xf, const TV& x_reg,
                           double z1_star, const TM& m1_star, TO& x1, TO& e, TL& V, TL& Vp,
                           bool minus_branch, double diverge_e2, const End& end) {
  regulation_error_of(q, q_cont, R, xf, x_reg, z1_star, m1_star, x1, e);
  const TL e2 = squared_norm3(e);
  V = lyapunov_of(q_cont, e, minus_branch, 2.0);
  Vp = lyapunov_of(q_cont, e, minus_branch, 1.0);
  const auto bad = lane_not(e2 <= diverge_e2);
  end(lane_and(bad, (e2 - e2) == 0.0), vsrobust::Status::diverged);
  end(bad, vsrobust::Status::numerical);
}

/// Whether control step k takes a frame from a camera of period control periods a frame (else
/// the controller holds its command), and its number: frame = k / period (k at period 1, the
/// paper's loop, without the 64-bit division).
inline bool frame_taken(std::uint64_t k, std::uint64_t period, std::uint64_t& frame) {
  if (period != 1 && k % period != 0) return false;
  frame = period == 1 ? k : k / period;
  return true;
}

/// The latency's ring of kFrameRing slots with lag frames of latency (lag > 0): put(slot) keeps
/// frame, the one taken now, in its slot; false while no frame is lag old yet (the controller
/// waits with a zero command), else seen(slot) the slot of the frame it measures, lag ago.
template <class Put, class Seen>
inline bool delayed_frame_of(std::uint64_t frame, int lag, const Put& put, const Seen& seen) {
  const auto L = static_cast<std::uint64_t>(lag);
  put(frame % vsrobust::kFrameRing);
  if (frame < L) return false;
  seen((frame - L) % vsrobust::kFrameRing);
  return true;
}

/// The camera's pixel noise and rounding where on holds (corrupt_pixels and the lanes): where
/// sigma > 0, sigma times normal4's normals of the trial's counters added to the pixels
/// (pixel_noise_of, pixel(set, i, c) a coordinate; key(l, seed, trial, k) gives lane l's
/// NoiseKey and step), then with quantize each pixel rounded to a whole pixel. (The lambdas
/// forced inline: GCC 12 left the first out of line in the lanes, 4 % of the sweep's time; on
/// and sigma by value: a reference to sigma, which the pixels' stores may alias, cost the scalar
/// BM_StepImageNoise 1.7 %.)
template <class T, class M, class Key, class Pixel>
[[gnu::always_inline]] inline void corrupt_pixels_of(int n_p, int n_v, const M on, const T sigma,
                                                     bool quantize, const Key& key,
                                                     const Pixel& pixel) {
  const M noisy = lane_and(on, sigma > 0.0);
  if (any_lane(noisy))
    pixel_noise_of<T>(
        n_p, n_v,
        [&](int D, int j, T(&n)[4]) __attribute__((always_inline)) {
          // (a double's normals by normal4 itself, out of line: inlined, 1.04x the time)
          if constexpr (std::is_same_v<T, double>) {
            std::uint64_t seed, trial, k;
            key(0, seed, trial, k);
            const auto d = vsrobust::normal4(seed, trial, vsrobust::Stream::kPixelNoise,
                                             pixel_noise_counter(k, D, j));
            for (int c = 0; c < 4; ++c) n[c] = d[c];
          } else {
            normal4_of<T>(
                noisy,
                [&](int l, double(&u)[4]) __attribute__((always_inline)) {
                  std::uint64_t seed, trial, k;
                  key(l, seed, trial, k);
                  const auto draw = vsrobust::uniform4(seed, trial, vsrobust::Stream::kPixelNoise,
                                                       pixel_noise_counter(k, D, j));
                  __builtin_memcpy(u, &draw, sizeof u);  // (no inline library function here)
                },
                n);
          }
        },
        pixel,
        [&](T & x, const T& n)
            __attribute__((always_inline)) { x = noisy ? T(x + sigma * n) : x; });
  if (quantize) quantize_pixels_of(n_p, n_v, on, pixel);
}

/// A frame's fate under the bad-frame policy (SimulationOptions::bad_frame), for observe() and
/// each lane alike; why is its Rejection as an int, or -1 for a good frame (which ends the run of
/// consecutive rejections). A rejected frame: with fail the run ends (Status::numerical where the
/// frame was not finite, else degenerate); otherwise `rejected` is why, the frame counts in
/// frames_rejected and in the run of consecutive rejections (and its longest), more than
/// max_rejected_frames in a row ends the run (lost), and with zero the command is zeroed
/// (zero_command). Returns the Status that ends the run, as an int, or -1.
inline int frame_fate_of(vsrobust::BadFramePolicy policy, int why, int max_rejected_frames,
                         std::uint64_t& frames_rejected, int& rejected_run, int& max_rejected_run,
                         int& rejected, bool& zero_command) {
  using vsrobust::Status;
  zero_command = false;
  if (why < 0) return rejected_run = 0, -1;
  if (policy == vsrobust::BadFramePolicy::fail)
    return static_cast<int>(why == static_cast<int>(vsrobust::Rejection::not_finite)
                                ? Status::numerical
                                : Status::degenerate);
  rejected = why;
  ++frames_rejected;
  ++rejected_run;
  max_rejected_run = rejected_run < max_rejected_run ? max_rejected_run : rejected_run;
  if (rejected_run > max_rejected_frames) return static_cast<int>(Status::lost);
  zero_command = policy == vsrobust::BadFramePolicy::zero;
  return -1;
}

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
