// Trials into the lane functions' arrays (lanes.hpp, lanes_step.hpp) and out of them, for the
// loop's lanes (simulate_lanes.cpp), the benchmark and the test: entry e of lane l of W lanes at
// a[e * W + l]; matrices row-major. Not included by the AVX2 instantiation (its object must
// define nothing but its entry points).
#pragma once

#include <cstring>

#include "loop/lanes.hpp"
#include "vsrobust/geometry.hpp"
#include "vsrobust/homography.hpp"

namespace {  // (lanes.hpp's names are internal: so are these)
namespace lanes_pack {

using vsrobust::Matrix3d;
using vsrobust::Vector3d;

inline void put(double* a, int W, int l, int entry, const Matrix3d& M) {
  for (int k = 0; k < 9; ++k) a[(entry + k) * W + l] = M(k / 3, k % 3);
}
inline void put(double* a, int W, int l, int entry, const Vector3d& v) {
  for (int k = 0; k < 3; ++k) a[(entry + k) * W + l] = v(k);
}

/// Lane l of pose_update_zoh_soa's state of K lanes: R, x, v, w.
inline void put_pose(double* state, int K, int l, const Matrix3d& R, const Vector3d& x,
                     const Vector3d& v, const Vector3d& w) {
  put(state, K, l, 0, R);
  put(state, K, l, 9, x);
  put(state, K, l, 12, v);
  put(state, K, l, 15, w);
}

/// Homography l of homography_4pt_pair_soa's W = 2 K (pair_entry, StepLanes::H's layout too):
/// the prepared side, and the moving points.
inline void put_prepared(double* h, int W, int l, const vsrobust::HomographySource& x) {
  for (int k = 0; k < 9; ++k) h[pair_entry(W, kHX + k, l)] = x.to_basis(k / 3, k % 3);
  h[pair_entry(W, kHDetToBasis, l)] = x.det_to_basis;
  h[pair_entry(W, kHConditioningSrc, l)] = x.conditioning;
}
inline void put_homography(double* h, int W, int l, const vsrobust::HomographySource& x,
                           const vsrobust::PlanarPoints& y) {
  for (int j = 0; j < 4; ++j) {
    h[pair_entry(W, kHu + j, l)] = y.u[j];
    h[pair_entry(W, kHv + j, l)] = y.v[j];
  }
  put_prepared(h, W, l, x);
}

/// Lane l's result of homography_4pt_pair_soa.
inline vsrobust::HomographyEstimate homography_out(const double* h, int W, int l) {
  vsrobust::HomographyEstimate e;
  for (int k = 0; k < 9; ++k) e.G(k / 3, k % 3) = h[pair_entry(W, kHG + k, l)];
  e.det = h[pair_entry(W, kHDet, l)];
  e.conditioning = h[pair_entry(W, kHConditioning, l)];
  return e;
}

}  // namespace lanes_pack
}  // namespace

// The whole step in lanes (lanes_step.hpp): a LoopSetup's constants, and a LoopState into a
// lane and back.
#include "loop/lanes_step.hpp"
#include "vsrobust/simulator.hpp"

namespace {
namespace lanes_pack {

inline void put_row_major(double (&a)[9], const Matrix3d& M) {
  for (int k = 0; k < 9; ++k) a[k] = M(k / 3, k % 3);
}
inline void put3(double (&a)[3], const Vector3d& v) {
  for (int k = 0; k < 3; ++k) a[k] = v(k);
}

/// The law of a setup as the lanes run it (StepLanes::axis_angle, theta_u, callbacks): 0 the
/// paper's (38) and (41), 1 axis_angle, 2 axis_angle_thetau, 3 thetau_orthonormal (the built-in
/// laws of (41) with another rotation feature), 4 any other (an image-based or decomposed law,
/// a user's own callbacks: the scalar law lane by lane, detail::law_twist_lane); -1 none, or a
/// foreign law (which cannot run).
inline int lanes_law(const vsrobust::LoopSetup& L) {
  using vsrobust::ControllerKind;
  if (L.law == nullptr || L.law->foreign) return -1;
  if (L.law->v || L.law->twist) return 4;
  if (!L.law->omega) return 0;
  const ControllerKind kinds[3] = {ControllerKind::axis_angle, ControllerKind::axis_angle_thetau,
                                   ControllerKind::thetau_orthonormal};
  for (int i = 0; i < 3; ++i)
    if (L.law == &vsrobust::control_law(kinds[i])) return 1 + i;
  return 4;
}

/// Whether the loop's fast path implements a setup: whether step_lanes (lanes_step.hpp) is
/// observe() + advance() for it. Default-deny: every field of the setup is named below (the
/// structured bindings fail to compile when a field is added to LoopSetup, SimulationOptions,
/// LoopEffects, DesiredView, Gains or Lens), each either one the lanes take whatever its value
/// (per lane, in StepLanes, or shared, in StepLanesSetup, or read only by the per-lane
/// RunRecorder) or the values they implement. A new field runs scalar until it is listed here.
inline bool fast_path(const vsrobust::LoopSetup& L) {
  using namespace vsrobust;
  // (every field named, so that the list is complete; most are only listed)
  [[maybe_unused]] const auto& [A, A_hat, A_tilde, A_tilde_inv, x_star, O, desired, reg, m_v_star,
                                x_v_star, p_star, view, m1_star, z1_star, z_star,
                                n_star_over_d_star, width, height, gains, law_gains, vp_allowance,
                                lyap_weight, options, effects, extrinsic_exact, robot_exact,
                                controller, law, noise, frame_period_steps, diverge_e2,
                                depth_ratio_min] = L;
  [[maybe_unused]] const auto& [dt, t_max, measurement, sign, initial_branch, tol_qv, tol_e,
                                tol_angle_deg, tol_pixel_px, dwell_s, stop_on_convergence,
                                convergence, steady_window_s, fov, depth_min_m, diverge_e,
                                degenerate_tol, pixel_quantization, bad_frame, max_rejected_frames,
                                depth_ratio_max, similarity_tol, axis_angle_k_omega, gain_protocol,
                                homography, vanishing_homography, ransac, desired_image, laws,
                                render] = options;
  [[maybe_unused]] const auto& [pixel_noise_px, frame_rate_hz, latency_frames, v_max, omega_max,
                                extrinsic_R, extrinsic_t, lens, lens_hat, robot,
                                vanishing_distance_m, outlier_rate, outlier_magnitude_px] = effects;
  [[maybe_unused]] const auto& [A_hat_inv, m_hat_star, m_hat_v_star, m_hat_1_star, A_hat_inv_affine,
                                targets, vanishing, dlt_targets, dlt_vanishing, targets_method,
                                vanishing_method, regulated, ransac_setup] = view;
  [[maybe_unused]] const auto& [k_omega, k_v1, k_v2] = law_gains;  // (38), (41): all three
  [[maybe_unused]] const auto& [k1, k2, p1, p2] = lens;  // (and lens_hat's: the same Lens)
  // Taken whatever their value: in StepLanesSetup (A, x_star, reg, m_v_star, m1_star, z1_star,
  // width, height, diverge_e2, depth_ratio_min, dt, sign, initial_branch, fov, depth_min_m,
  // degenerate_tol, bad_frame, max_rejected_frames, depth_ratio_max, similarity_tol,
  // regulated, pixel_quantization); per lane in StepLanes (A_hat_inv, A_hat_inv_affine,
  // targets, vanishing, m_hat_1_star, k_omega, k_v1, k_v2, v_max, omega_max, pixel_noise_px,
  // noise, frame_period_steps, latency_frames, extrinsic_R, extrinsic_t, extrinsic_exact, lens,
  // lens_hat and its camera A_hat: all four coefficients of each);
  // read by each lane's RunRecorder only
  // (A_tilde, A_tilde_inv, p_star, vp_allowance, lyap_weight, controller, t_max, the
  // tolerances, dwell_s, stop_on_convergence, convergence, steady_window_s, diverge_e); read
  // before the loop only (gains, m_hat_star, m_hat_v_star, dlt_targets, dlt_vanishing,
  // axis_angle_k_omega, gain_protocol, homography, vanishing_homography, ransac, desired_image:
  // in view and law_gains); read by a law with its own callbacks, lane by lane through the
  // lane's LoopSetup (detail::law_twist_lane: z_star, laws, and the rest it reads); read in the
  // oracle mode only, which the lanes do not take (n_star_over_d_star); through another field
  // (frame_rate_hz: frame_period_steps; robot_exact:
  // robot; vanishing_distance_m: x_v_star; ransac_setup: targets_method and vanishing_method;
  // outlier_magnitude_px: outlier_rate); read by measurement "rendered" only, which the
  // lanes do not take (O, desired, render). The others, with the values the lanes implement:
  const auto taken = [](int n, HomographyMethod m) {  // a set: its size and method
    return n >= 4 && n <= kLanePoints &&
           (m == HomographyMethod::dlt || (m == HomographyMethod::minimal && n == 4));
  };
  return measurement == MeasurementMode::image && taken(x_star.size(), targets_method) &&
         taken(m_v_star.size(), vanishing_method) &&  // minimal or the DLT, not RANSAC
         x_v_star.empty() &&     // vanishing points at infinity (vanishing_distance_m: no parallax)
         outlier_rate == 0.0 &&  // no gross errors
         latency_frames >= 0 && latency_frames <= kMaxLatencyFrames &&  // the ring's frames
         robot.ideal() &&    // the command applied exactly
         lanes_law(L) >= 0;  // a law that runs (not a foreign one)
}

inline StepLanesSetup step_lanes_setup(const vsrobust::LoopSetup& L) {
  using namespace vsrobust;
  const SimulationOptions& o = L.options;
  StepLanesSetup S;
  std::memset(&S, 0, sizeof S);  // (padding too: setups are compared with memcmp)
  put_row_major(S.A, L.A);
  S.n_p = L.x_star.size();
  S.n_v = L.m_v_star.size();
  S.pair = L.view.targets_method == HomographyMethod::minimal &&
           L.view.vanishing_method == HomographyMethod::minimal;
  S.inv_n = 1.0 / S.n_p;  // (RunRecorder::after_observe's factor: 0.25 exactly for four)
  for (int i = 0; i < S.n_p; ++i) put3(S.x_star[i], L.x_star[i]);
  for (int i = 0; i < S.n_v; ++i) put3(S.m_v_star[i], L.m_v_star[i]);
  put3(S.x_reg, L.x_star[L.reg]);
  S.z1_star = L.z1_star;
  put3(S.m1_star, L.m1_star);
  for (int i = 0; i < S.n_p; ++i)
    for (int c = 0; c < 2; ++c) S.p_star[i][c] = L.p_star[i](c);
  S.width = L.width;
  S.height = L.height;
  S.depth_min = o.depth_min_m;
  S.diverge_e2 = L.diverge_e2;
  S.minus_branch = o.sign == SignPolicy::continuity && o.initial_branch == Branch::minus;
  S.reg = L.view.regulated;
  S.degenerate_tol = o.degenerate_tol;
  S.depth_ratio_min = L.depth_ratio_min;
  S.depth_ratio_max = o.depth_ratio_max;
  S.similarity_tol = o.similarity_tol;
  S.fov_fail = o.fov == FovPolicy::fail;
  S.bad_frame = static_cast<int>(o.bad_frame);
  S.max_rejected_frames = o.max_rejected_frames;
  S.continuity = o.sign == SignPolicy::continuity;
  S.initial_plus = o.initial_branch == Branch::plus;
  S.quantize = o.pixel_quantization;
  S.dt = o.dt;
  return S;
}

/// Lane l of s: a trial's constants (its LoopSetup; the shared ones are step_lanes_setup's,
/// the same for every lane) and its LoopState.
template <int K>
inline void put_trial(StepLanes<K>& s, int l, const vsrobust::LoopSetup& L,
                      const vsrobust::LoopState& x) {
  for (int k = 0; k < 9; ++k) s.Ai[k][l] = L.view.A_hat_inv(k / 3, k % 3);
  s.Ai_affine[l] = L.view.A_hat_inv_affine ? 1.0 : 0.0;
  // (the homographies are homography_4pt_pair_soa's doubles: pair_entry 2 l + h trial l's set h)
  static_assert(sizeof(s.H) == kHEntries * 2 * K * sizeof(double), "H is its doubles");
  put_prepared(reinterpret_cast<double*>(s.H), 2 * K, 2 * l, L.view.vanishing);
  put_prepared(reinterpret_cast<double*>(s.H), 2 * K, 2 * l + 1, L.view.targets);
  for (int i = 0; i < 3; ++i) s.m_hat_1_star[i][l] = L.view.m_hat_1_star(i);
  s.minus_k_omega[l] = -L.law_gains.k_omega;
  s.k_v[l] = L.law_gains.k_v1 + L.law_gains.k_v2;
  s.v_max[l] = L.effects.v_max;
  s.omega_max[l] = L.effects.omega_max;
  s.sigma[l] = L.effects.pixel_noise_px;
  s.view[l] = &L.view;
  s.noise_seed[l] = L.noise.seed;
  s.noise_trial[l] = L.noise.trial;
  s.period[l] = L.frame_period_steps;
  s.latency[l] = L.effects.latency_frames;
  for (int k = 0; k < 9; ++k) s.R_e[k][l] = L.effects.extrinsic_R(k / 3, k % 3);
  for (int i = 0; i < 3; ++i) s.t_e[i][l] = L.effects.extrinsic_t(i);
  s.extrinsic[l] = L.extrinsic_exact ? 0 : -1;
  s.held.valid[l] = 0;  // (a new twist: advance_lanes computes its exponential)
  const int law = lanes_law(L);
  s.axis_angle[l] = law == 1 ? -1 : 0;
  s.theta_u[l] = law == 2 || law == 3 ? law - 1 : 0;
  s.callbacks[l] = law == 4;
  s.setup[l] = &L;
  s.decomposed_frames[l] = x.decomposed_frames;
  s.decomposition_switches[l] = x.decomposition_switches;
  for (int i = 0; i < 3; ++i) s.n_selected[i][l] = x.n_selected(i);
  const vsrobust::Lens* lens[2] = {&L.effects.lens, &L.effects.lens_hat};
  LensCoefficients<Lane<K>>* lanes[2] = {&s.lens, &s.lens_hat};
  for (int j = 0; j < 2; ++j) {
    lanes[j]->k1[l] = lens[j]->k1, lanes[j]->k2[l] = lens[j]->k2;
    lanes[j]->p1[l] = lens[j]->p1, lanes[j]->p2[l] = lens[j]->p2;
  }
  const Matrix3d& A_hat = L.A_hat;
  s.A_hat.a00[l] = A_hat(0, 0), s.A_hat.a01[l] = A_hat(0, 1), s.A_hat.a02[l] = A_hat(0, 2);
  s.A_hat.a11[l] = A_hat(1, 1), s.A_hat.a12[l] = A_hat(1, 2);
  // (a snapshot not yet taken: zeros; without latency no step reads the ring)
  for (std::size_t f = 0; f < vsrobust::kFrameRing && L.effects.latency_frames > 0; ++f) {
    const vsrobust::Snapshot& x_f = x.frames[f];
    FrameLanes<K>& r = s.ring[f];
    const int n_p = L.x_star.size(), n_v = L.m_v_star.size();
    const bool taken = x_f.p.size() == n_p && x_f.p_v.size() == n_v;
    for (int c = 0; c < 3; ++c) {
      for (int i = 0; i < n_p; ++i) r.p[c][i][l] = taken ? x_f.p[i](c) : 0.0;
      for (int i = 0; i < n_v; ++i) r.p[3 + c][i][l] = taken ? x_f.p_v[i](c) : 0.0;
    }
    r.at_infinity[l] = x_f.at_infinity ? -1 : 0;
  }
  for (int k = 0; k < 9; ++k) s.pose.R[k][l] = x.R(k / 3, k % 3);
  for (int i = 0; i < 3; ++i) {
    s.pose.x[i][l] = x.x_f(i);
    s.pose.v[i][l] = x.v(i);
    s.pose.w[i][l] = x.omega(i);
    s.u_prev[i][l] = x.u_prev(i);
    s.e[i][l] = x.e(i);
  }
  for (int i = 0; i < 4; ++i) {
    s.q_cont[i][l] = x.q_cont(i);
    s.q[i][l] = x.q(i);
    s.q_hat[i][l] = x.q_hat(i);
  }
  for (int i = 0; i < L.x_star.size(); ++i)
    for (int c = 0; c < 2; ++c) s.pixels[2 * i + c][l] = i < x.pixels.size() ? x.pixels[i](c) : 0.0;
  s.V[l] = x.V;
  s.Vp[l] = x.Vp;
  s.sign_strength[l] = x.sign_strength;
  s.k[l] = x.k;
  s.branch[l] = x.branch;
  s.rejected[l] = x.rejected ? static_cast<int>(*x.rejected) : -1;
  s.frames_rejected[l] = x.frames_rejected;
  s.rejected_run[l] = x.rejected_run;
  s.max_rejected_run[l] = x.max_rejected_run;
  s.targets_outside[l] = x.targets_outside;
  s.vanishing_outside[l] = x.vanishing_outside;
}

/// Lane l of s into a LoopState, in place (the fields step_lanes keeps, but for the ring of
/// frames, which only the next steps read); S the lanes' shared setup.
template <int K>
inline void read_state(const StepLanesSetup& S, const StepLanes<K>& s, int l,
                       vsrobust::LoopState& x) {
  for (int k = 0; k < 9; ++k) x.R(k / 3, k % 3) = s.pose.R[k][l];
  for (int i = 0; i < 3; ++i) {
    x.x_f(i) = s.pose.x[i][l];
    x.v(i) = s.pose.v[i][l];
    x.omega(i) = s.pose.w[i][l];
    x.u_prev(i) = s.u_prev[i][l];
    x.e(i) = s.e[i][l];
  }
  for (int i = 0; i < 4; ++i) {
    x.q_cont(i) = s.q_cont[i][l];
    x.q(i) = s.q[i][l];
    x.q_hat(i) = s.q_hat[i][l];
  }
  x.pixels.resize(S.n_p);
  for (int i = 0; i < S.n_p; ++i) x.pixels[i] << s.pixels[2 * i][l], s.pixels[2 * i + 1][l];
  x.V = s.V[l];
  x.Vp = s.Vp[l];
  x.sign_strength = s.sign_strength[l];
  x.k = s.k[l];
  x.branch = s.branch[l];
  x.rejected.reset();
  if (s.rejected[l] >= 0) x.rejected = static_cast<vsrobust::Rejection>(s.rejected[l]);
  x.frames_rejected = s.frames_rejected[l];
  x.rejected_run = s.rejected_run[l];
  x.max_rejected_run = s.max_rejected_run[l];
  x.targets_outside = s.targets_outside[l];
  x.vanishing_outside = s.vanishing_outside[l];
  x.decomposed_frames = s.decomposed_frames[l];
  x.decomposition_switches = s.decomposition_switches[l];
  for (int i = 0; i < 3; ++i) x.n_selected(i) = s.n_selected[i][l];
}

/// Lane l of s into a LoopState, in place: the fields RunRecorder::after_observe reads of a
/// run whose numbers the lanes compute (RunRecorder::take_numbers).
template <int K>
inline void read_recorded(const StepLanes<K>& s, int l, vsrobust::LoopState& x) {
  x.k = s.k[l];
  x.V = s.V[l];
  for (int i = 0; i < 3; ++i) {
    x.e(i) = s.e[i][l];
    x.x_f(i) = s.pose.x[i][l];
  }
  x.sign_strength = s.sign_strength[l];
  x.branch = s.branch[l];
  x.frames_rejected = s.frames_rejected[l];
  x.max_rejected_run = s.max_rejected_run[l];
  x.decomposed_frames = s.decomposed_frames[l];
  x.decomposition_switches = s.decomposition_switches[l];
}

/// Lane l of s as a LoopState.
template <int K>
inline vsrobust::LoopState get_state(const StepLanesSetup& S, const StepLanes<K>& s, int l) {
  vsrobust::LoopState x;
  read_state(S, s, l, x);
  return x;
}

}  // namespace lanes_pack
}  // namespace
