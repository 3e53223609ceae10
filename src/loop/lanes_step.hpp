// The whole image-mode step in SIMD lanes (docs/performance.md, "The whole step in lanes"):
// observe() + advance() (src/loop/simulator.cpp) for K trials at once, one trial a lane, for the
// setups the loop's fast path admits (fast_path, lanes_pack.hpp). The step's arithmetic is
// step_kernel.hpp's, the scalar step's own source, so each lane's state has the scalar step's
// bits wherever it is not NaN (tests/test_lanes_step.cpp checks it step by step), and the pieces
// of observe()'s order it shares with observe() are observe_kernel.hpp's (the view's checks, the
// noise, the rejections' order, the frame's fate); what is here is the per-lane orchestration:
// the statuses taken per lane by selection and the lane-by-lane calls. The sweep's rows come
// through it (simulate_lanes.cpp); bench_lanes.cpp times it against BM_StepImage.
//
// Like lanes.hpp, everything is in an unnamed namespace and reads plain doubles only
// (StepLanesSetup, filled by lanes_pack.hpp), so the -mavx2 instantiation calls no inline
// function with external linkage; the library functions it calls are non-inline ones, by
// their external names: detail::inverse_cbrt_special (step_kernel.hpp, a lane whose argument is
// zero, subnormal, infinite or NaN), detail::theta_u_of (the theta u laws),
// detail::homography_of_set (a set not the paper's four with the minimal solution, lane by
// lane), detail::law_twist_lane (a law with its own callbacks), uniform4 (the noise's Philox,
// through observe_kernel.hpp) and msun's C functions (the arguments msun_sincos.hpp and
// msun_atan.hpp pass on).
#pragma once

#include "loop/lanes.hpp"
#include "loop/loop_internal.hpp"
#include "loop/observe_kernel.hpp"
#include "loop/path_kernel.hpp"
#include "maths/lens_kernel.hpp"
#include "maths/noise_kernel.hpp"
#include "vsrobust/estimator.hpp"
#include "vsrobust/simulator.hpp"

namespace {

/// The target points and the vanishing directions the lanes take, of each at most (a scene with
/// more runs scalar).
constexpr int kLanePoints = 64;

/// The constants of a LoopSetup the fast path reads that a sweep's trials share (the scene
/// and the options), as plain doubles (matrices row-major). What the trials do not share, the
/// calibration estimate's (A_hat^-1 and the desired side of both homographies), the law's
/// gains and the saturation (sampled per trial), is per lane in StepLanes.
struct StepLanesSetup {
  double A[9];   // the true calibration matrix
  int n_p, n_v;  // the target points and vanishing directions, 4 to kLanePoints each
  bool pair;     // both sets four with the minimal solution (homography_4pt_pair_lanes)
  double inv_n;  // 1 / n_p (the pixel errors' mean)
  double x_star[kLanePoints][3], m_v_star[kLanePoints][3];  // target points in F*, directions
  double x_reg[3], z1_star, m1_star[3];                     // the regulated point
  double p_star[kLanePoints][2];  // the desired target pixels (the run's bookkeeping)
  double width, height, depth_min, diverge_e2;
  bool minus_branch;  // V and V' on Remark 1's minus branch
  int reg;
  double degenerate_tol, depth_ratio_min, depth_ratio_max, similarity_tol;
  bool fov_fail;
  int bad_frame;  // vsrobust::BadFramePolicy
  int max_rejected_frames;
  bool continuity, initial_plus;  // the sign policy
  bool quantize;                  // pixels rounded to whole pixels (pixel_quantization)
  double dt;
};

/// One camera frame of K trials, as the scalar loop's ring keeps it (Snapshot): the pixels
/// after the noise and quantization, p[c][i] coordinate c (u, v, z) of the target i and
/// p[3 + c][i] of the vanishing point i, and where a vanishing point lay at infinity.
template <int K>
struct FrameLanes {
  Lane<K> p[6][kLanePoints];
  MaskLane<K> at_infinity;
};

/// K loop states, one trial a lane: the pose and commands (PoseLanes), what a step observes,
/// and the per-trial counters.
/// (alignas: the baseline aligns a vector of four doubles to 16 bytes, AVX2 to 32; every member
/// is a whole number of vectors, so with the struct aligned to 8 K both lay it out alike.)
template <int K>
struct alignas(8 * K) StepLanes {
  static_assert(sizeof(Lane<K>) == 8 * K, "a lane vector is its doubles");
  PoseLanes<K> pose;  // R, x_f, and the held commands v, omega
  // the trial's constants: A_hat^-1 (row-major) and whether it is affine (1 or 0,
  // DesiredView::A_hat_inv_affine); m_hat_1*; -K_omega and K_v1 + K_v2; the saturation of |v_c|
  // and |w_c| (0: none)
  Lane<K> Ai[9], Ai_affine, m_hat_1_star[3];
  Lane<K> minus_k_omega, k_v, v_max, omega_max;
  // the four-point homographies (homography_4pt_pair_lanes), H[0] the vanishing points', H[1]
  // the target points', lane l trial l's: the prepared sides (to_basis, det_to_basis and
  // conditioning, the trial's constants) and the step's points and results
  HomographyOf<Lane<K>> H[2];
  Lane<K> q_cont[4], u_prev[3];
  Lane<K> q[4], q_hat[4], e[3], V, Vp, sign_strength;
  Lane<K> sigma;  // the camera's pixel noise (0: none)
  // the extrinsic error (R_e row-major, t_e) and where it is not exact (LoopSetup's
  // extrinsic_exact false: the command turned into the camera's twist before the move)
  Lane<K> R_e[9], t_e[3];
  MaskLane<K> extrinsic;
  // the lens of the camera and the controller's estimate of it (zero: none), and the entries
  // of A_hat the undistortion reads (lens_kernel.hpp)
  LensCoefficients<Lane<K>> lens, lens_hat;
  CameraEntries<Lane<K>> A_hat;
  // the law's rotation feature (lanes_pack::lanes_law): theta_hat u_hat where axis_angle holds
  // (the law axis_angle), theta u (theta_u_of) where theta_u[l] is 1 (of R_hat:
  // axis_angle_thetau) or 2 (of its nearest rotation: thetau_orthonormal), else (38)'s q_hat_v
  MaskLane<K> axis_angle;
  // the bookkeeping's path metrics and numbers (PathMetrics' and RunRecorder's state:
  // path_kernel.hpp, record_lanes)
  vsrobust::detail::PathAccumulator<Lane<K>> path;
  vsrobust::detail::RecorderNumbers<Lane<K>> numbers;
  // the true target pixels (u_i, v_i), and the last frames for the latency (the scalar loop's
  // LoopState::frames, slot frame % kFrameRing): after the other vectors, their sizes the most
  // points a lane takes
  Lane<K> pixels[2 * kLanePoints];
  FrameLanes<K> ring[vsrobust::kFrameRing];
  HeldExponentialOf<Lane<K>, MaskLane<K>> held;  // advance_lanes' (held_pose_update_of)
  const void* view[K];  // the trial's DesiredView (detail::homography_of_set: not the type here)
  std::uint64_t noise_seed[K], noise_trial[K];  // NoiseKey
  std::uint64_t period[K];                      // control periods a frame (frame_period_steps)
  int latency[K];                               // latency_frames
  int theta_u[K];                               // (axis_angle, above)
  // a law with its own callbacks, run lane by lane (lanes_pack::lanes_law 4), its setup (a
  // LoopSetup, not named here: detail::law_twist_lane) and its decomposition's counters
  // (LoopState's)
  bool callbacks[K];
  const void* setup[K];
  std::uint64_t decomposed_frames[K], decomposition_switches[K];
  double n_selected[3][K];
  std::uint64_t k[K];
  int branch[K], rejected[K];  // rejected: -1 none, else a vsrobust::Rejection
  std::uint64_t frames_rejected[K];
  int rejected_run[K], max_rejected_run[K];
  bool targets_outside[K], vanishing_outside[K];
};

/// observe() for every lane, of C points of each set at most: C = 4, the paper's four and four
/// with the minimal solution (S.pair), or kLanePoints (observe_lanes, below).
template <int K, int C>
inline void observe_lanes_n(const StepLanesSetup& S, StepLanes<K>& s, int (&stop)[K]) {
  using L = Lane<K>;
  using vsrobust::Rejection;
  using vsrobust::Status;
  using Mask = MaskLane<K>;
  L(&R)[9] = s.pose.R;
  L(&xf)[3] = s.pose.x;
  // a lane array as its doubles (entry j of lane l at j * K + l), for the lane-by-lane calls
  const auto at = [](auto* x) { return reinterpret_cast<double*>(const_cast<L*>(x)); };
  // A lane's status (-1: none; stop at the end, from a local the stores to s cannot alias),
  // the first it meets its own, chosen in lanes.
  Mask status = Mask{} - 1;
  const auto finish = [&] {
    for (int l = 0; l < K; ++l) stop[l] = static_cast<int>(status[l]);
  };
  auto end = [&](const Mask& m, Status st) {
    status = (m & (status < 0)) ? Mask{} + static_cast<int>(st) : status;
  };
  end(not_finite(R) | not_finite(xf), Status::numerical);
  L q_true[4];
  quaternion_from_rotation_of<3, 1>(&R[0], q_true);

  // The true geometry: the points and their divisions.
  const int n_p = C == 4 ? 4 : S.n_p, n_v = C == 4 ? 4 : S.n_v;
  ProjectedPoints<L, C> P;
  project_points_of(S.A, R, xf, S.x_star, n_p, S.m_v_star, n_v, P);
  // The view's checks (observe_kernel.hpp, observe()'s): s.pixels keeps the pinhole projection,
  // the geometry the pixel errors are taken on; where a lane has a lens, the camera sees the
  // distorted pixels (the field of view too).
  Mask at_infinity;
  const CameraEntries<double> A{S.A[0], S.A[1], S.A[2], S.A[4], S.A[5]};
  true_view_of(
      P, n_p, n_v, S.depth_min, S.width, S.height, s.lens, S.fov_fail,
      [&](int i, const Mask& m) {
        s.pixels[2 * i] = m ? P.pu[i] : s.pixels[2 * i];
        s.pixels[2 * i + 1] = m ? P.pv[i] : s.pixels[2 * i + 1];
      },
      [&](const Mask& on, L& u, L& v, L& z) { distort_pixel_of(A, s.lens, on, u, v, z); },
      [&](const Mask& outside, const Mask& vanishing) {
        for (int l = 0; l < K; ++l)
          if (status[l] < 0)
            s.targets_outside[l] = outside[l], s.vanishing_outside[l] = vanishing[l];
      },
      at_infinity, end);

  // The true quaternion, e, V.
  for (int i = 0; i < 4; ++i) s.q[i] = q_true[i];
  L x1[3];
  trial_error_of(q_true, s.q_cont, R, xf, S.x_reg, S.z1_star, S.m1_star, x1, s.e, s.V, s.Vp,
                 S.minus_branch, S.diverge_e2, end);

  // The camera's frame, every period-th step of a lane (between frames the lane holds its
  // command; s.rejected is reset either way), its pixel noise (four draws of two pixels: the
  // targets 0-1, 2-3, the vanishing points 0-1, 2-3) and quantization, and with latency the
  // frame of latency frames ago from the lane's ring (before there is one, the command is zero).
  Mask take{};
  std::uint64_t frame[K] = {};
  for (int l = 0; l < K; ++l) {
    if (status[l] >= 0) continue;
    s.rejected[l] = -1;
    take[l] = frame_taken(s.k[l], s.period[l], frame[l]) ? -1 : 0;
  }
  if (!any_lane(take)) return finish();
  L(&pu)[C] = P.pu, (&pv)[C] = P.pv, (&pz)[C] = P.pz;
  L(&vu)[C] = P.vu, (&vv)[C] = P.vv, (&vz)[C] = P.vz;
  Mask seen_at_infinity = at_infinity;
  const auto pixel = [&](int set, int i, int c) __attribute__((always_inline))->L& {
    return set == 0 ? (c == 0 ? pu : pv)[i] : (c == 0 ? vu : vv)[i];
  };
  corrupt_pixels_of(
      n_p, n_v, take, s.sigma, S.quantize,
      [&s](int l, std::uint64_t& seed, std::uint64_t& trial, std::uint64_t& k) {
        seed = s.noise_seed[l], trial = s.noise_trial[l], k = s.k[l];
      },
      pixel);
  // The controller's correction (undistort_pixel_of) where a lane's estimate has a lens: the
  // target pixels, and the vanishing pixels where none lies at infinity.
  const Mask hat_on = take & ~lens_zero_of(s.lens_hat);
  if (any_lane(hat_on)) {
    const Mask vp_hat_on = and_not(hat_on, at_infinity);
    for (int i = 0; i < n_p; ++i)
      undistort_pixel_of(s.A_hat, s.lens_hat, hat_on, pu[i], pv[i], pz[i]);
    for (int i = 0; i < n_v; ++i)
      undistort_pixel_of(s.A_hat, s.lens_hat, vp_hat_on, vu[i], vv[i], vz[i]);
  }
  L* const sets[6] = {pu, pv, pz, vu, vv, vz};  // (FrameLanes::p's order)
  for (int l = 0; l < K; ++l) {
    if (!take[l] || s.latency[l] == 0) continue;
    const auto copy = [&](std::uint64_t slot, bool put) {
      FrameLanes<K>& f = s.ring[slot];
      for (int c = 0; c < 6; ++c)
        for (int i = 0; i < (c < 3 ? n_p : n_v); ++i)
          put ? void(f.p[c][i][l] = sets[c][i][l]) : void(sets[c][i][l] = f.p[c][i][l]);
      put ? void(f.at_infinity[l] = at_infinity[l]) : void(seen_at_infinity[l] = f.at_infinity[l]);
    };
    const auto put = [&](std::uint64_t slot) { copy(slot, true); };
    const auto seen = [&](std::uint64_t slot) { copy(slot, false); };
    if (delayed_frame_of(frame[l], s.latency[l], put, seen)) continue;
    take[l] = 0;  // no image old enough yet: wait, with a zero command
    for (int i = 0; i < 3; ++i) s.pose.v[i][l] = s.pose.w[i][l] = 0.0;
  }
  if (!any_lane(take)) return finish();

  // measure_image: m_hat = A_hat^-1 p on both sets, then their homographies (s.H's results).
  L yu[2][C], yv[2][C];  // [0] vanishing, [1] targets
  HomographyOf<L>(&H)[2] = s.H;
  if constexpr (C == 4) {
    // The paper's four and four, minimal: both sets at once.
    Mask unit_z = s.Ai_affine == 1.0;
    for (int i = 0; i < 4; ++i) unit_z = unit_z & (vz[i] == 1.0) & (pz[i] == 1.0);
    for (int i = 0; i < 4; ++i) {
      normalise_pixel_of(s.Ai, unit_z, vu[i], vv[i], vz[i], yu[0][i], yv[0][i]);
      normalise_pixel_of(s.Ai, unit_z, pu[i], pv[i], pz[i], yu[1][i], yv[1][i]);
    }
    for (int h = 0; h < 2; ++h)
      for (int i = 0; i < 4; ++i) H[h].u[i] = yu[h][i], H[h].v[i] = yv[h][i];
    homography_4pt_pair_lanes<2>(H, S.degenerate_tol);
  } else {
    // Each set on its own by its method, lane by lane (normalised_points, estimate_set); a
    // lane without a frame keeps zeros.
    for (HomographyOf<L>& h : H) {
      for (int k = 0; k < 9; ++k) h.G[k] = L{};
      h.det = h.conditioning = L{};
    }
    const Mask affine = s.Ai_affine == 1.0;
    for (int i = 0; i < n_v; ++i)
      normalise_pixel_of(s.Ai, affine & (vz[i] == 1.0), vu[i], vv[i], vz[i], yu[0][i], yv[0][i]);
    for (int i = 0; i < n_p; ++i)
      normalise_pixel_of(s.Ai, affine & (pz[i] == 1.0), pu[i], pv[i], pz[i], yu[1][i], yv[1][i]);
    for (int l = 0; l < K; ++l)
      if (take[l] && !seen_at_infinity[l])  // (else rejected below)
        for (int h = 0; h < 2; ++h)
          vsrobust::detail::homography_of_set(
              s.view[l], h, at(yu[h]), at(yv[h]), h == 0 ? n_v : n_p, K, l, at(H[h].G),
              h == 0 ? at(&H[0].det) : nullptr, at(&H[h].conditioning));
  }
  const L(&Gv)[9] = H[0].G, (&Gp)[9] = H[1].G;
  const L &det_v = H[0].det, &cond_v = H[0].conditioning, &cond_p = H[1].conditioning;
  const L cond = ((cond_p != cond_p) | (cond_p < cond_v)) ? cond_p : cond_v;  // min_or_nan
  L Rh[9], z_ratio, t_det_v, mu_prime;  // (H_hat = G_p t_det_v / mu_prime)
  measurement_of(Gv, Gp, det_v, s.m_hat_1_star, Rh, z_ratio, t_det_v, mu_prime);
  const L mh1[2] = {yu[1][S.reg], yv[1][S.reg]};  // m_hat_1 = (u, v, 1)

  // check_frame_with, and at infinity before it: the first rejection of a lane is its own.
  Mask bad{};
  Mask why = Mask{} - 1;
  auto reject = [&](const Mask& m, Rejection r) {
    why = (m & (why < 0)) ? Mask{} + static_cast<int>(r) : why;
    bad = bad | m;
  };
  reject(seen_at_infinity, Rejection::degenerate);
  const RHatMinusI<L> N = r_hat_minus_identity(Rh);
  const L defect = similarity_defect_of(N);
  frame_rejections_of(frame_tests_of(cond, Rh, z_ratio, defect, S.degenerate_tol, S.depth_ratio_min,
                                     S.depth_ratio_max, S.similarity_tol),
                      reject);
  const QuaternionLanes<L> qh = estimate_quaternion_of(N, defect);
  const L &half_chord = qh.half_chord, (&up)[3] = qh.u_plus;

  // The frame's fate per lane, then the sign policy and the commands where it is good.
  Mask good{}, first{};
  for (int l = 0; l < K; ++l) {
    if (status[l] >= 0 || !take[l]) continue;
    first[l] = s.k[l] == 0 ? -1 : 0;
    bool zero = false;
    status[l] =
        frame_fate_of(static_cast<vsrobust::BadFramePolicy>(S.bad_frame), bad[l] ? int(why[l]) : -1,
                      S.max_rejected_frames, s.frames_rejected[l], s.rejected_run[l],
                      s.max_rejected_run[l], s.rejected[l], zero);
    good[l] = bad[l] ? 0 : -1;
    if (zero)
      for (int i = 0; i < 3; ++i) s.pose.v[i][l] = s.pose.w[i][l] = 0.0;
  }
  L u[3];
  choose_axis_of(up, qh.sign_strength, S.continuity, S.initial_plus, first, good, s.u_prev, u);
  const L ud = (u[0] * up[0] + u[1] * up[1]) + u[2] * up[2];
  L q_hat_v[3], e_hat[3], w[3], v[3];
  for (int i = 0; i < 3; ++i) q_hat_v[i] = half_chord * u[i];  // (29)
  angular_velocity_of(s.minus_k_omega, q_hat_v, w);
  // The axis-angle laws: (38) with another rotation feature (their ControlLaw::omega,
  // src/loop/controller.cpp), omega_c = -K_omega theta_hat u_hat or K_omega theta u.
  if (any_lane(s.axis_angle)) {
    L w_a[3];
    angular_velocity_axis_angle_of(s.minus_k_omega, rotation_angle_of(half_chord, qh.q0), u, w_a);
    for (int i = 0; i < 3; ++i) w[i] = s.axis_angle ? w_a[i] : w[i];
  }
  for (int l = 0; l < K; ++l)
    if (s.theta_u[l] != 0 && good[l]) {
      vsrobust::detail::theta_u_of(at(Rh), K, l, s.theta_u[l] == 2, at(w));
      for (int i = 0; i < 3; ++i) w[i][l] *= -s.minus_k_omega[l];  // (-(-K_omega): exact)
    }
  translation_error_estimate_of(z_ratio, mh1[0], mh1[1], 1.0, s.m_hat_1_star, e_hat);
  linear_velocity_of(s.k_v, e_hat, v);
  // A law with its own callbacks (an image-based or decomposed one, a user's): the scalar law
  // itself, lane by lane on the lanes' arrays (detail::law_twist_lane, observe()'s law_twist).
  vsrobust::detail::LaneLaw x{};
  x.K = K, x.n_p = n_p, x.n_v = n_v, x.R_hat = at(Rh), x.z_ratio = at(&z_ratio),
  x.m_hat_1 = at(mh1), x.conditioning = at(&cond);
  x.q0 = at(&qh.q0), x.half_chord = at(&half_chord), x.u_plus = at(up), x.u = at(u);
  x.sign_strength = at(&qh.sign_strength), x.G_p = at(Gp), x.t_det_v = at(&t_det_v);
  x.mu_prime = at(&mu_prime), x.p[0] = at(pu), x.p[1] = at(pv), x.p[2] = at(pz);
  x.p_v[0] = at(vu), x.p_v[1] = at(vv), x.p_v[2] = at(vz), x.k = s.k, x.dt = S.dt;
  x.decomposed_frames = s.decomposed_frames, x.decomposition_switches = s.decomposition_switches;
  x.n_selected = s.n_selected[0], x.v = at(v);
  x.w = at(w);
  for (int l = 0; l < K; ++l)
    if (s.callbacks[l] && good[l]) vsrobust::detail::law_twist_lane(s.setup[l], x, l);
  for (int i = 0; i < 3; ++i) s.q_hat[1 + i] = good ? q_hat_v[i] : s.q_hat[1 + i];
  s.q_hat[0] = good ? qh.q0 : s.q_hat[0];
  s.sign_strength = good ? qh.sign_strength : s.sign_strength;
  end(good & (not_finite(w) | not_finite(v)), Status::numerical);
  for (int l = 0; l < K; ++l)
    if (good[l]) s.branch[l] = ud[l] >= 0.0 ? 1 : -1;
  saturate_twist_of(v, w, s.v_max, s.omega_max);
  for (int i = 0; i < 3; ++i) {
    s.pose.w[i] = good ? w[i] : s.pose.w[i];
    s.pose.v[i] = good ? v[i] : s.pose.v[i];
  }
  finish();
}

/// (out of line: its arrays of kLanePoints stay off the paper's path's stack frame)
template <int K>
[[gnu::noinline]] void observe_lanes_points(const StepLanesSetup& S, StepLanes<K>& s,
                                            int (&stop)[K]) {
  observe_lanes_n<K, kLanePoints>(S, s, stop);
}

/// observe() for every lane. stop[l]: -1 where the lane's observation completed, else the
/// vsrobust::Status observe() returned (the lane's state is then not the scalar one's: its run
/// ends there).
template <int K>
inline void observe_lanes(const StepLanesSetup& S, StepLanes<K>& s, int (&stop)[K]) {
  if (S.pair) return observe_lanes_n<K, 4>(S, s, stop);
  observe_lanes_points<K>(S, s, stop);
}

/// advance() for every lane: where a lane's camera is slower than the loop, with the exponential
/// of the held twist kept (held_pose_update_of; with a frame every step in every lane the twist
/// changes every step, and keeping it made the noise-free sweep ~1 % slower).
template <int K>
inline void advance_lanes(StepLanes<K>& s, double dt) {
  bool held = false;
  for (int l = 0; l < K; ++l) ++s.k[l], held = held || s.period[l] != 1;
  using L = Lane<K>;
  const auto twist = [&s](const L(&v_c)[3], const L(&w_c)[3], L(&v)[3], L(&w)[3]) {
    camera_twist_of(s.extrinsic, s.R_e, s.t_e, v_c, w_c, v, w);
  };
  if (held)
    return held_pose_update_of<3, 1>(s.held, s.pose.v, s.pose.w, twist, dt, s.pose.R, s.pose.x);
  L v[3], w[3];
  twist(s.pose.v, s.pose.w, v, w);
  pose_update_zoh_of<3, 1>(s.pose.R, s.pose.x, v, w, dt);
}

/// The run's bookkeeping in lanes, on the state observe_lanes left, before the advance: the
/// path metrics' sample (PathMetrics::add) of every lane l where bit l of path is set (a lane
/// still running, or stopped for fov), and RunRecorder's numbers of the step (record_add_of)
/// where bit l of numbers is (a lane still running): what the lane's RunRecorder would compute
/// (its run's recorder leaves them to this: RunRecorder::take_path_metrics, take_numbers).
/// (Bits of one int, not an int a lane: the driver's four 4-byte stores, read back as one 16-byte
/// vector, failed their store-to-load forwarding every step: perf annotate, 7.7 % of this.)
template <int K, int N>
inline void record_lanes_n(const StepLanesSetup& S, StepLanes<K>& s, unsigned path,
                           unsigned numbers) {
  const int n_p = N == 4 ? 4 : S.n_p;
  MaskLane<K> m{}, n{}, first{}, targets{}, vanishing{};
  Lane<K> t{};
  for (int l = 0; l < K; ++l) {
    m[l] = (path >> l) & 1u ? -1 : 0;
    n[l] = (numbers >> l) & 1u ? -1 : 0;
    first[l] = s.k[l] == 0 ? -1 : 0;
    targets[l] = s.targets_outside[l] ? -1 : 0;
    vanishing[l] = s.vanishing_outside[l] ? -1 : 0;
    t[l] = static_cast<double>(s.k[l]) * S.dt;
  }
  const auto pixel = [&s](int i, int c) { return s.pixels[2 * i + c]; };
  path_add_of(s.path, m, t, s.pose.R, s.pose.x, s.q, pixel, n_p, targets, vanishing, s.pose.v,
              s.pose.w);
  record_add_of(
      s.numbers, n, first, s.V, s.q, s.q_cont, s.q_hat, s.e, pixel,
      [&S](int i, int c) { return S.p_star[i][c]; }, n_p, S.inv_n);
}
template <int K>
inline void record_lanes(const StepLanesSetup& S, StepLanes<K>& s, unsigned path,
                         unsigned numbers) {
  if (S.n_p == 4) return record_lanes_n<K, 4>(S, s, path, numbers);
  record_lanes_n<K, kLanePoints>(S, s, path, numbers);
}

/// observe() + advance() for every lane (stop as observe_lanes'; the pose moves either way).
template <int K>
inline void step_lanes(const StepLanesSetup& S, StepLanes<K>& s, int (&stop)[K]) {
  observe_lanes<K>(S, s, stop);
  advance_lanes<K>(s, S.dt);
}

}  // namespace
