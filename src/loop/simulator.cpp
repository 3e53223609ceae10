#include "vsrobust/simulator.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

#include "maths/elementary.hpp"
#include "loop/loop_internal.hpp"
#include "loop/observe_kernel.hpp"
#include "maths/step_kernel.hpp"
#include "loop/path_kernel.hpp"
#include "loop/rendered.hpp"
#include "vsrobust/conditions.hpp"
#include "vsrobust/error.hpp"
#include "vsrobust/random.hpp"

namespace vsrobust {

namespace {
std::optional<Rejection> check_frame_with(const Measurement& m, const SimulationOptions& o,
                                          double depth_ratio_min) {
  // (step_kernel.hpp, the lanes' code)
  double Rh[9];
  for (int k = 0; k < 9; ++k) Rh[k] = m.R_hat(k / 3, k % 3);
  const FrameTests<double> f = frame_tests_of(
      m.conditioning, Rh, m.z_ratio, similarity_defect_of(r_hat_minus_identity(m.R_hat)),
      o.degenerate_tol, depth_ratio_min, o.depth_ratio_max, o.similarity_tol);
  std::optional<Rejection> why;
  frame_rejections_of(f, [&why](bool m, Rejection r) {
    if (m && !why) why = r;
  });
  return why;
}
}  // namespace

namespace detail {
// (step_kernel.hpp's, the lanes' code; tested)
bool at_infinity_of(const Vector3d& w) { return ::at_infinity_of(w.x(), w.y(), w.z()) != 0; }
}  // namespace detail

double sqrt_at_most(double b) {
  if (b == std::numeric_limits<double>::infinity()) return b;  // sqrt(inf) = inf <= inf
  // The smallest y with sqrt(y) > b, i.e. sqrt(y) >= the next double above b, less one ulp.
  return std::nextafter(sqrt_threshold(std::nextafter(b, std::numeric_limits<double>::infinity())),
                        -std::numeric_limits<double>::infinity());
}

double sqrt_threshold(double b) {
  if (std::isnan(b)) return b;  // sqrt(s) < NaN never holds, nor does s < NaN
  if (b <= 0.0) return 0.0;     // sqrt(s) >= 0 >= b for every s >= 0; s < 0 never holds
  double x = b * b;             // within an ulp or two of the threshold (or inf for a huge b)
  if (std::isinf(x)) return x;  // sqrt(DBL_MAX) < b: every finite s passes, as s < inf does
  while (std::sqrt(x) < b) x = std::nextafter(x, std::numeric_limits<double>::infinity());
  for (double y = std::nextafter(x, 0.0); std::sqrt(y) >= b; y = std::nextafter(y, 0.0)) x = y;
  return x;
}

double true_angle_deg(double qv2) {
  return rad2deg(2.0 * elementary::asin(std::min(1.0, std::sqrt(qv2))));  // q0 >= 0 (25)
}

AngleBracket true_angle_bracket(double tol_deg) {
  // The computed angle is within a relative 6.40e-16 of the exact (360 / pi) asin(sqrt(qv2))
  // for qv2 <= 1/2 (the root's rounding, amplified at most 1 / sqrt(1 - 1/2) by the asin;
  // msun's asin within an ulp, this project's measurement: tests/test_elementary.cpp; the
  // product by 180 and the division by kPi rounded; kPi's own error) and at least 90 deg above
  // 1/2: with kEps 15.6 times that, an exact angle below tol / (1 + kEps) computes below tol, one
  // at least tol / (1 - kEps) computes at least tol (for tol <= 80 deg). The exact angle is
  // increasing in qv2, so the bounds are the squared sines of those angles (the argument
  // scaled by fl(kPi / 360)), widened by 1e-12 for their own rounding (~1.4e-15): the widening
  // sets the margin, at least ~4600 ulps on each side of the crossing. below <= above (equal,
  // subnormal or 0, for tol below ~1e-150). Checked over the whole window and both its edges:
  // tests/test_simulator.cpp, "true_angle_bracket".
  AngleBracket b{0.0, std::numeric_limits<double>::infinity()};
  if (!(tol_deg > 0 && tol_deg <= kAngleBracketMaxDeg)) return b;
  constexpr double kEps = 1e-14;
  const auto sin2 = [](double deg) {
    const double s = elementary::sin(deg * (kPi / 360.0));
    return s * s;
  };
  b.below = sin2(tol_deg / (1 + kEps)) * (1 - 1e-12);
  b.above = sin2(tol_deg / (1 - kEps)) * (1 + 1e-12);
  return b;
}

bool true_angle_below(const AngleBracket& b, double qv2, double tol_deg) {
  if (qv2 < b.below) return true;
  if (qv2 > b.above) return false;
  return true_angle_deg(qv2) < tol_deg;
}

LoopSetup make_loop_setup(const Scene& scene, const Matrix3d& A_hat, const Gains& gains,
                          const SimulationOptions& options, const LoopEffects& effects,
                          ControllerKind law, NoiseKey noise) {
  LoopSetup L;
  L.A = scene.A;
  L.A_hat = A_hat;
  L.A_tilde = calibration_error(A_hat, scene.A);  // (10)
  L.A_tilde_inv = L.A_tilde.inverse();
  L.x_star = points_in_desired(scene);
  L.O = scene.O;
  L.desired = scene.desired;
  L.m_v_star = scene.m_v_star;
  L.x_v_star = vanishing_landmarks(scene, effects.vanishing_distance_m);
  L.p_star = desired_pixels(scene);
  L.reg = scene.regulated_point;
  // (a landmark x_vi* = D m_vi* / ||m_vi*|| projects at the desired pose where m_vi* does)
  PixelSet p_v_star(scene.m_v_star.size());
  for (int i = 0; i < scene.m_v_star.size(); ++i) p_v_star[i] = project(scene.A, scene.m_v_star[i]);
  // The desired image (SimulationOptions::desired_image): taught, it is taken with the same
  // lens and undistorted with the estimate like every frame (the desired pose stays an
  // equilibrium); model, the pinhole pixels as they are. No lens: the pixels as they are.
  PixelSet p_star_seen = L.p_star;
  if (options.desired_image == DesiredImage::taught) {
    for (auto& x : p_star_seen)
      x = undistort_pixel(A_hat, effects.lens_hat, distort_pixel(scene.A, effects.lens, x));
    for (auto& x : p_v_star)
      x = undistort_pixel(A_hat, effects.lens_hat, distort_pixel(scene.A, effects.lens, x));
  }
  L.view = make_desired_view(A_hat, p_star_seen, p_v_star, options.homography,
                             options.vanishing_homography, L.reg, options.ransac);
  L.view.ransac.seed = noise.seed;  // RANSAC's subsets: the trial's own (homography_ransac)
  L.view.ransac.trial = noise.trial;
  L.m1_star = normalise(L.x_star[L.reg]);
  L.z1_star = L.x_star[L.reg].z();
  // The target plane pi in F*: n*' x* = d* with n* = R2 e3 (the target points are z = 0 of I).
  L.n_star_over_d_star = scene.desired.R.col(2) / scene.desired.R.col(2).dot(scene.desired.t);
  L.z_star.resize(L.x_star.size());
  for (int i = 0; i < L.x_star.size(); ++i) L.z_star[i] = L.x_star[i].z();
  L.width = scene.image_width;
  L.height = scene.image_height;
  L.gains = gains;
  L.options = options;
  L.effects = effects;
  L.extrinsic_exact =
      effects.extrinsic_t.isZero(0.0) && effects.extrinsic_R == Matrix3d::Identity();
  L.robot_exact = effects.robot.ideal();
  L.controller = law;
  L.law = &control_law(law);
  if (L.law->foreign)
    throw ConfigError(
        "controller \"" + L.law->name +
        "\": a law of the program that wrote the results file, not of this "
        "program: its rows can be read, not simulated (link the program that registers it)");
  L.law_gains = gains;
  L.law_gains.k_omega =
      axis_angle_gain(*L.law, options.axis_angle_k_omega, gains.k_omega, L.A_tilde);
  // The loop's own conditions (its A~ and law gains, the true z1*, ||m1*||): sigma_max for the
  // O(dt^2) allowance, c_max for the weight of V_c.
  const ConditionReport cond =
      check_conditions(L.A_tilde, L.law_gains, Bounds{}, L.z1_star, L.m1_star.norm());
  const double sigma_max = std::sqrt(cond.eig_max_AtA);
  const double G = std::max(gains.k_omega, (gains.k_v1 + gains.k_v2) * sigma_max / L.z1_star);
  L.vp_allowance = (G * options.dt) * (G * options.dt);
  L.lyap_weight = 0.5 * cond.lyap_weight_max;
  L.noise = noise;
  L.frame_period_steps = frame_period_steps(effects.frame_rate_hz, options.dt);
  // ||e|| <= diverge_e, tested as ||e||^2 <= diverge_e2 (sqrt_at_most).
  L.diverge_e2 = sqrt_at_most(options.diverge_e);
  L.depth_ratio_min = 1.0 / options.depth_ratio_max;
  return L;
}

double axis_angle_gain(const ControlLaw& law, AxisAngleGain gain, double k_omega,
                       const Matrix3d& A_tilde) {
  if (!law.axis_angle || gain == AxisAngleGain::same) return k_omega;
  if (gain == AxisAngleGain::matched || !law.local_decay) return 0.5 * k_omega;
  const double quaternion = control_law(ControllerKind::quaternion).local_decay(A_tilde);
  const double own = law.local_decay(A_tilde);
  if (!(quaternion > 0) || !(own > 0)) return 0.5 * k_omega;
  return k_omega * quaternion / own;
}

std::uint64_t frame_period_steps(double frame_rate_hz, double dt) {
  return frame_rate_hz > 0.0
             ? static_cast<std::uint64_t>(std::max(1.0, std::round(1.0 / (frame_rate_hz * dt))))
             : 1;
}

bool true_pixels(const LoopSetup& L, const RelativePose& pose, PixelSet& p, PixelSet& p_v) {
  const LoopEffects& fx = L.effects;
  p.resize(L.x_star.size());
  p_v.resize(L.m_v_star.size());
  bool at_infinity = false;
  for (int i = 0; i < p.size(); ++i) p[i] = project(L.A, pose.R * L.x_star[i] + pose.x_f);
  for (int i = 0; i < p_v.size(); ++i) {
    const Vector3d w = L.A * vanishing_in_view(pose, L.m_v_star, L.x_v_star, i);
    at_infinity = at_infinity || detail::at_infinity_of(w);
    p_v[i] = w / w.z();
  }
  if (!fx.lens.zero()) {
    for (auto& x : p) x = distort_pixel(L.A, fx.lens, x);
    if (!at_infinity)
      for (auto& x : p_v) x = distort_pixel(L.A, fx.lens, x);
  }
  return at_infinity;
}

std::optional<Measurement> exact_frame(const LoopSetup& L, const RelativePose& pose) {
  PixelSet p, p_v;
  const bool at_infinity = true_pixels(L, pose, p, p_v);
  if (at_infinity) return std::nullopt;
  if (!L.effects.lens_hat.zero()) undistort_pixels(L.A_hat, L.effects.lens_hat, p, p_v, false);
  return measure_image(L.view, p, p_v);
}

LoopState initial_state(const LoopSetup&, const RelativePose& pose) {
  LoopState s;
  s.R = pose.R;
  s.x_f = pose.x_f;
  s.k = 0;
  s.u_prev.setZero();
  s.q_cont = quaternion_from_rotation(pose.R);
  return s;
}

double lyapunov_Vc(const Vector4d& q, const Vector3d& e, Branch branch, double c) {
  return lyapunov_of(q, e, branch == Branch::minus, c);  // (step_kernel.hpp)
}

int add_outliers(PixelSet& p, PixelSet& p_v, double rate, double magnitude_px,
                 const NoiseKey& noise, std::uint64_t step) {
  if (!(rate > 0.0)) return 0;
  const std::uint64_t n = static_cast<std::uint64_t>(p.size() + p_v.size());
  int count = 0;
  for (int i = 0; i < p.size() + p_v.size(); ++i) {
    const auto u = uniform4(noise.seed, noise.trial, Stream::kOutliers,
                            step * n + static_cast<std::uint64_t>(i));
    if (!(u[0] < rate)) continue;
    Vector3d& x = i < p.size() ? p[i] : p_v[i - p.size()];
    const double phi = 2.0 * kPi * u[1];
    x.x() += magnitude_px * elementary::cos(phi);
    x.y() += magnitude_px * elementary::sin(phi);
    ++count;
  }
  return count;
}

void corrupt_pixels(PixelSet& p, PixelSet& p_v, double sigma_px, bool quantize,
                    const NoiseKey& noise, std::uint64_t step) {
  // (observe_kernel.hpp, the lanes' code)
  corrupt_pixels_of(
      p.size(), p_v.size(), true, sigma_px, quantize,
      [&](int, std::uint64_t& seed, std::uint64_t& trial, std::uint64_t& k) {
        seed = noise.seed, trial = noise.trial, k = step;
      },
      [&](int set, int i, int c) -> double& { return (set == 0 ? p : p_v)[i](c); });
}

Vector3d choose_axis(const QuaternionEstimate& qh, SignPolicy policy, Branch initial_branch,
                     bool first_step, Vector3d& u_prev) {
  // (step_kernel.hpp, the lanes' code)
  const double u_plus[3] = {qh.u_plus.x(), qh.u_plus.y(), qh.u_plus.z()};
  double prev[3] = {u_prev.x(), u_prev.y(), u_prev.z()}, u[3];
  choose_axis_of(u_plus, qh.sign_strength, policy == SignPolicy::continuity,
                 initial_branch == Branch::plus, first_step, true, prev, u);
  u_prev = Vector3d(prev[0], prev[1], prev[2]);
  return Vector3d(u[0], u[1], u[2]);
}

Twist control_commands(const ControlLaw& law, const ControlInput& in) {
  if (law.twist) return law.twist(in);
  Twist t;
  if (law.omega) {
    t.omega = law.omega(in);
  } else {  // (38) with q_hat_v of (29)
    t.omega = angular_velocity(in.gains, in.q_hat_v());
  }
  const Measurement& m = in.measurement;
  if (law.v) {
    t.v = law.v(in);
  } else {  // (41), (42)
    t.v =
        linear_velocity(in.gains, translation_error_estimate(m.z_ratio, m.m_hat_1, m.m_hat_1_star));
  }
  return t;
}

std::optional<Rejection> check_frame(const Measurement& m, const SimulationOptions& o) {
  return check_frame_with(m, o, 1.0 / o.depth_ratio_max);
}

void saturate_twist(Vector3d& v, Vector3d& omega, double v_max, double omega_max) {
  double va[3] = {v.x(), v.y(), v.z()}, wa[3] = {omega.x(), omega.y(), omega.z()};
  saturate_twist_of(va, wa, v_max, omega_max);  // (step_kernel.hpp, the lanes' code)
  v = Vector3d(va[0], va[1], va[2]);
  omega = Vector3d(wa[0], wa[1], wa[2]);
}

std::optional<Status> observe(const LoopSetup& L, LoopState& s) {
  const SimulationOptions& o = L.options;
  const LoopEffects& fx = L.effects;
  // Finite state: 0 * x is +-0 for a finite x and NaN otherwise, so the sum is NaN exactly when
  // an entry is not finite (allFinite() in one vectorisable sum).
  if (std::isnan((0.0 * s.R.array()).sum() + (0.0 * s.x_f.array()).sum())) return Status::numerical;

  // The true quaternion first (stored below, after the checks of the projection): its chain of
  // square roots and divisions then overlaps the projection's instead of queueing behind them.
  const Vector4d q_true = quaternion_from_rotation(s.R);

  // True geometry: the pixels of the target points and of the vanishing points. Since the
  // last row of A is e3', the third entry of A x is the depth z of x.
  const int n_p = L.x_star.size(), n_v = L.m_v_star.size();
  PixelSet p(n_p), p_v(n_v);
  s.pixels.resize(n_p);
  // The view's checks (observe_kernel.hpp, the lanes' code): the depths and the field of view
  // (s.pixels keeps the pinhole projection of the points before the first one too close, the
  // geometry the errors are taken on), then a vanishing point at infinity (no frame: rejected
  // below) and the lens (the camera sees the distorted pixels, the field of view too).
  bool at_infinity = false;
  std::optional<Status> stop;
  const auto end = [&stop](bool m, Status st) {  // (the first end a trial meets is its own)
    if (m && !stop) stop = st;
  };
  const auto checks = [&](auto& P) {
    true_view_of(
        P, n_p, n_v, o.depth_min_m, L.width, L.height,
        LensCoefficients<double>{fx.lens.k1, fx.lens.k2, fx.lens.p1, fx.lens.p2},
        o.fov == FovPolicy::fail,
        [&](int i, bool m) {
          if (m) s.pixels[i] = Eigen::Vector2d(P.pu[i], P.pv[i]);
        },
        [&](bool on, double& u, double& v, double& z) {
          if (!on) return;
          const Vector3d d = distort_pixel(L.A, fx.lens, Vector3d(u, v, z));  // (lens.cpp)
          u = d.x(), v = d.y(), z = d.z();
        },
        [&](bool outside, bool vanishing) {
          s.targets_outside = outside;  // (at infinity is no fov failure: rejected below)
          s.vanishing_outside = vanishing;
        },
        at_infinity, end);
    for (int i = 0; i < n_p; ++i) p[i] << P.pu[i], P.pv[i], P.pz[i];
    for (int i = 0; i < n_v; ++i) p_v[i] << P.vu[i], P.vv[i], P.vz[i];
  };
  if (L.x_v_star.empty()) {
    // Vanishing points at infinity (directions m_v*): project_points_of (step_kernel.hpp, the
    // lanes' code).
    if (n_p == 4 && n_v == 4) {  // (the paper's: constant bounds, a small frame)
      ProjectedPoints<double, 4> P;
      project_points_of(L.A, s.R, s.x_f, L.x_star, 4, L.m_v_star, 4, P);
      checks(P);
    } else {
      ProjectedPoints<double, kMaxPoints> P;
      project_points_of(L.A, s.R, s.x_f, L.x_star, n_p, L.m_v_star, n_v, P);
      checks(P);
    }
  } else {
    // Landmarks at a finite distance x_v* (vanishing_distance_m): their images A (R x_v* + x_f).
    const Matrix3d AR = L.A * s.R;
    const Vector3d Ax_f = L.A * s.x_f;
    ProjectedPoints<double, kMaxPoints> P;
    for (int i = 0; i < n_p; ++i) {
      Vector3d h = Ax_f;
      h.noalias() += AR * L.x_star[i];  // A x_i, x_i = R x_i* + x_f
      P.hz[i] = h.z();                  // (6)
      P.pu[i] = h.x() / h.z(), P.pv[i] = h.y() / h.z(), P.pz[i] = h.z() / h.z();
    }
    for (int i = 0; i < n_v; ++i) {
      Vector3d w = Ax_f;
      w.noalias() += AR * L.x_v_star[i];
      P.wx[i] = w.x(), P.wy[i] = w.y(), P.wz[i] = w.z();
      P.vu[i] = w.x() / w.z(), P.vv[i] = w.y() / w.z(), P.vz[i] = w.z() / w.z();
    }
    checks(P);
  }
  if (stop) return stop;

  // True quaternion (q0 >= 0) and one kept continuous in time for Remark 1's V.
  // (step_kernel.hpp, the lanes' code)
  s.q = q_true;
  Vector3d x1;  // (||e|| <= diverge_e: sqrt_at_most)
  trial_error_of(q_true, s.q_cont, s.R, s.x_f, L.x_star[L.reg], L.z1_star, L.m1_star, x1, s.e, s.V,
                 s.Vp, o.sign == SignPolicy::continuity && o.initial_branch == Branch::minus,
                 L.diverge_e2, end);
  if (stop) return stop;

  // The camera delivers a frame every frame_period_steps control periods; the controller
  // then computes a command from the image of latency_frames frames ago and holds it until
  // the next frame (zero-order hold), while the plant moves at dt.
  s.rejected.reset();
  std::uint64_t frame;  // (observe_kernel.hpp, the lanes' code)
  if (!frame_taken(s.k, L.frame_period_steps, frame)) return std::nullopt;  // hold the command
  if (o.measurement == MeasurementMode::image) {
    // Gross errors first, then the Gaussian noise and the rounding (docs/outliers.md).
    if (fx.outlier_rate > 0.0)
      s.outliers += static_cast<std::uint64_t>(
          add_outliers(p, p_v, fx.outlier_rate, fx.outlier_magnitude_px, L.noise, s.k));
    if (fx.pixel_noise_px > 0.0 || o.pixel_quantization)
      corrupt_pixels(p, p_v, fx.pixel_noise_px, o.pixel_quantization, L.noise, s.k);
    // What the camera delivered (the trajectory's pixels_measured), before the undistortion.
    s.pixels_measured.resize(n_p);
    for (int i = 0; i < n_p; ++i) s.pixels_measured[i] = p[i].head<2>();
    s.measured_step = s.k;
    if (!fx.lens_hat.zero()) undistort_pixels(L.A_hat, fx.lens_hat, p, p_v, at_infinity);
  }
  // rendered: the frame drawn at the true pose, the pixels those the detector finds in it
  // (src/loop/rendered.cpp; docs/rendered.md).
  bool detected = true;
  if (o.measurement == MeasurementMode::rendered && !at_infinity) {
    detected = detail::render_and_detect(L, s, frame, p, p_v);
    if (detected) {
      // What the detector found (the trajectory's pixels_measured; none on a frame it missed).
      s.pixels_measured.resize(n_p);
      for (int i = 0; i < n_p; ++i) s.pixels_measured[i] = p[i].head<2>();
      s.measured_step = s.k;
      if (!fx.lens_hat.zero()) undistort_pixels(L.A_hat, fx.lens_hat, p, p_v, at_infinity);
    }
  }
  const bool pixels = o.measurement != MeasurementMode::oracle;
  // Without latency the controller measures this frame at once, and no later step reads it:
  // it goes into the ring only when it is seen latency_frames frames later.
  const Snapshot* seen = nullptr;
  const auto put = [&](std::uint64_t slot) {
    Snapshot& now = s.frames[slot];
    if (pixels) {
      now.p = p;
      now.p_v = p_v;
      now.at_infinity = at_infinity;
      now.detected = detected;
    } else {
      now.R = s.R;
      now.x1 = x1;
    }
  };
  if (fx.latency_frames > 0 &&
      !delayed_frame_of(frame, fx.latency_frames, put,
                        [&](std::uint64_t slot) { seen = &s.frames[slot]; })) {
    s.v.setZero();  // no image old enough yet: wait
    s.omega.setZero();
    return std::nullopt;
  }

  // What the controller measures, and whether the frame is physically possible.
  Measurement m;
  std::optional<Rejection> bad;
  // An image-based law's frame (ImageFrame): the pixels measured from, H_hat, m_hat.
  const bool image_law = L.law->image_based;
  Matrix3d H_hat;
  const PixelSet* p_seen = seen ? &seen->p : &p;
  const PixelSet* p_v_seen = seen ? &seen->p_v : &p_v;
  if (pixels) {
    if (seen ? seen->at_infinity : at_infinity) {
      bad = Rejection::degenerate;
    } else if (!(seen ? seen->detected : detected)) {
      bad = Rejection::not_detected;
    } else {
      // (degenerate_tol: the conditioning is read only by that test, in check_frame_with)
      m = image_law ? measure_image(L.view, *p_seen, *p_v_seen, o.degenerate_tol, H_hat)
                    : measure_image(L.view, *p_seen, *p_v_seen, o.degenerate_tol);
      bad = check_frame_with(m, o, L.depth_ratio_min);
    }
  } else {
    m = measure_oracle(L.A_tilde, L.A_tilde_inv, seen ? seen->R : s.R, seen ? seen->x1 : x1,
                       L.x_star[L.reg]);
    if (!m.R_hat.allFinite() || !std::isfinite(m.z_ratio)) bad = Rejection::not_finite;
    if (image_law && !bad) {
      // The exact pinhole pixels of the seen pose (no lens, no noise: the oracle's), for the
      // frame: x_i = R (x_i* - x_1*) + x_1, p_i = A x_i / z_i, p_vi = A R m_vi* dehomogenised.
      const Matrix3d& R_seen = seen ? seen->R : s.R;
      const Vector3d& x1_seen = seen ? seen->x1 : x1;
      for (int i = 0; i < n_p; ++i) {
        const Vector3d h = L.A * (R_seen * (L.x_star[i] - L.x_star[L.reg]) + x1_seen);
        p[i] = h / h.z();
      }
      for (int i = 0; i < n_v; ++i) {
        const Vector3d w = L.A * (R_seen * L.m_v_star[i]);
        p_v[i] = w / w.z();
      }
      p_seen = &p;
      p_v_seen = &p_v;
      // H_hat = A~ H A~^-1 (13), H = R + x_f n*' / d* (11), x_f = x_1 - R x_1*.
      const Vector3d x_f_seen = x1_seen - R_seen * L.x_star[L.reg];
      H_hat.noalias() =
          L.A_tilde * (R_seen + x_f_seen * L.n_star_over_d_star.transpose()) * L.A_tilde_inv;
    }
  }
  // fail: the old behaviour, the trial ends; hold: the last command stays; zero: the camera
  // stops. More than max_rejected_frames in a row: the target is lost (frame_fate_of).
  int rejected = -1;
  bool zero = false;
  const int fate =
      frame_fate_of(o.bad_frame, bad ? static_cast<int>(*bad) : -1, o.max_rejected_frames,
                    s.frames_rejected, s.rejected_run, s.max_rejected_run, rejected, zero);
  if (rejected >= 0) s.rejected = static_cast<Rejection>(rejected);
  if (fate >= 0) return static_cast<Status>(fate);
  if (zero) s.v.setZero(), s.omega.setZero();
  if (bad) return std::nullopt;

  // (28)-(29) with the sign policy of SPEC §3.
  const QuaternionEstimate qh = estimate_quaternion(m.R_hat);
  const Vector3d u = choose_axis(qh, o.sign, o.initial_branch, s.k == 0, s.u_prev);
  s.branch = u.dot(qh.u_plus) >= 0.0 ? 1 : -1;
  s.sign_strength = qh.sign_strength;
  s.q_hat << qh.q0, qh.half_chord * u;  // (28), (29)

  const double t = static_cast<double>(s.k) * o.dt;
  const Twist twist =
      detail::law_twist(L, m, qh, u, t, *p_seen, *p_v_seen, H_hat, s.decomposed_frames,
                        s.decomposition_switches, s.n_selected);
  s.omega = twist.omega;
  s.v = twist.v;
  if (!s.omega.allFinite() || !s.v.allFinite()) return Status::numerical;
  saturate_twist(s.v, s.omega, fx.v_max, fx.omega_max);
  return std::nullopt;
}

Twist detail::law_twist(const LoopSetup& L, const Measurement& m, const QuaternionEstimate& qh,
                        const Vector3d& u, double t, const PixelSet& p, const PixelSet& p_v,
                        const Matrix3d& H_hat, std::uint64_t& decomposed_frames,
                        std::uint64_t& decomposition_switches, Vector3d& n_selected) {
  const SimulationOptions& o = L.options;
  if (!L.law->image_based)
    return control_commands(*L.law, ControlInput{m, qh, u, L.law_gains, t, nullptr, &o.laws});
  const PixelSet m_hat = normalised_pixels(L.view, p);  // (8)
  const ImageFrame frame{p, p_v, m_hat, L.view, L.A_hat, H_hat, m.R_hat, L.z_star};
  LawTrace trace;
  const Twist twist =
      control_commands(*L.law, ControlInput{m, qh, u, L.law_gains, t, &frame, &o.laws, &trace});
  if (trace.selected >= 0) {
    const HomographyDecomposition& d = trace.decomposition;
    ++decomposed_frames;
    if (decomposition_switched(d, trace.selected, n_selected)) ++decomposition_switches;
    n_selected = normals_resolved(d) ? d.solutions[trace.selected].n : Vector3d::Zero();
  }
  return twist;
}

void detail::law_twist_lane(const void* setup, const LaneLaw& x, int l) {
  const LoopSetup& L = *static_cast<const LoopSetup*>(setup);
  const auto at = [&x, l](const double* a, int j) { return a[j * x.K + l]; };
  const auto vec = [&](const double* a) { return Vector3d(at(a, 0), at(a, 1), at(a, 2)); };
  Measurement m;
  Matrix3d G_p;
  for (int k = 0; k < 9; ++k)
    m.R_hat(k / 3, k % 3) = at(x.R_hat, k), G_p(k / 3, k % 3) = at(x.G_p, k);
  m.z_ratio = at(x.z_ratio, 0);
  m.m_hat_1 = Vector3d(at(x.m_hat_1, 0), at(x.m_hat_1, 1), 1.0);
  m.m_hat_1_star = L.view.m_hat_1_star;
  m.conditioning = at(x.conditioning, 0);
  QuaternionEstimate qh;
  qh.q0 = at(x.q0, 0);
  qh.half_chord = at(x.half_chord, 0);
  qh.u_plus = vec(x.u_plus);
  qh.sign_strength = at(x.sign_strength, 0);
  PixelSet p(x.n_p), p_v(x.n_v);
  for (int i = 0; i < x.n_p; ++i) p[i] = Vector3d(at(x.p[0], i), at(x.p[1], i), at(x.p[2], i));
  for (int i = 0; i < x.n_v; ++i)
    p_v[i] = Vector3d(at(x.p_v[0], i), at(x.p_v[1], i), at(x.p_v[2], i));
  const Matrix3d H_hat = G_p * (at(x.t_det_v, 0) / at(x.mu_prime, 0));  // (measurement_from's)
  Vector3d n_selected = vec(x.n_selected);
  const Twist tw = law_twist(L, m, qh, vec(x.u), static_cast<double>(x.k[l]) * x.dt, p, p_v, H_hat,
                             x.decomposed_frames[l], x.decomposition_switches[l], n_selected);
  for (int i = 0; i < 3; ++i) {
    const int j = i * x.K + l;
    x.v[j] = tw.v(i), x.w[j] = tw.omega(i), x.n_selected[j] = n_selected(i);
  }
}

void advance(const LoopSetup& L, LoopState& s) {
  // The command is computed in the frame the controller believes is the camera; with an
  // extrinsic error it acts on a frame rotated by R_e and offset by t_e from it: the camera's
  // twist is then w = R_e w_c, v = R_e v_c + t_e x (R_e w_c) (camera_twist_of, step_kernel.hpp,
  // the lanes' code; without an extrinsic error the products are skipped: R_e = I, t_e = 0 give
  // the same numbers, up to the sign of a zero).
  const LoopEffects& fx = L.effects;
  const double dt = L.options.dt;
  if (L.robot_exact && L.extrinsic_exact && L.frame_period_steps == 1) {
    // The paper's loop: the held command is the camera's twist, and a new one every step.
    pose_update_zoh(s.R, s.x_f, s.v, s.omega, dt);
    ++s.k;
    return;
  }
  Vector3d v_c = s.v, w_c = s.omega;
  if (!L.robot_exact) {
    // The robot's velocity loop (robot.hpp): the applied twist over the period behind the held
    // command, the pose advanced by its mean.
    const Robot& rb = fx.robot;
    const LagPeriod lin = lag_period(s.v_applied, s.v, rb.time_constant_s, rb.max_accel_mps2, dt);
    const LagPeriod ang =
        lag_period(s.omega_applied, s.omega, rb.time_constant_s, rb.max_angular_accel_rps2, dt);
    s.v_applied = lin.end;
    s.omega_applied = ang.end;
    s.accel_limited_steps += lin.limited || ang.limited ? 1 : 0;
    v_c = lin.mean, w_c = ang.mean;
  }
  const double vc[3] = {v_c.x(), v_c.y(), v_c.z()}, wc[3] = {w_c.x(), w_c.y(), w_c.z()};
  double v[3], w[3];
  camera_twist_of(!L.extrinsic_exact, fx.extrinsic_R, fx.extrinsic_t, vc, wc, v, w);
  if (L.robot_exact && L.frame_period_steps > 1) {
    // A camera slower than the loop: the exponential of the held twist kept between frames
    // (LoopState::held, held_pose_update_of: the lanes' advance_lanes does the same), dt with it.
    if (std::memcmp(&s.held.dt, &dt, sizeof dt) != 0) s.held.valid = false, s.held.dt = dt;
    // (the key is the camera's twist itself: a state may meet another extrinsic error)
    const auto as_is = [](const double(&a)[3], const double(&b)[3], double(&r)[3], double(&q)[3]) {
      for (int i = 0; i < 3; ++i) r[i] = a[i], q[i] = b[i];
    };
    held_pose_update_of<1, 3>(s.held, v, w, as_is, dt, s.R.data(), s.x_f.data());  // (column-major)
  } else {
    pose_update_zoh_of<1, 3>(s.R.data(), s.x_f.data(), v, w, dt);  // (pose_update_zoh's)
  }
  ++s.k;
}

void Trajectory::clear() {
  t.clear();
  q.clear();
  q_hat.clear();
  e.clear();
  v.clear();
  omega.clear();
  pixels.clear();
  pixels_measured.clear();
  V.clear();
}

namespace {
void record(Trajectory& tr, const LoopState& s, double t) {
  tr.t.push_back(t);
  tr.q.push_back(s.q);
  tr.q_hat.push_back(s.q_hat);
  tr.e.push_back(s.e);
  tr.v.push_back(s.v);
  tr.omega.push_back(s.omega);
  tr.pixels.emplace_back(s.pixels.begin(), s.pixels.end());
  if (s.measured_step == s.k)
    tr.pixels_measured.emplace_back(s.pixels_measured.begin(), s.pixels_measured.end());
  else
    tr.pixels_measured.emplace_back();  // no frame taken at this step: NaN in the file
  tr.V.push_back(s.V);
}

}  // namespace

void DecayFit::start(std::uint64_t expected_samples) {
  y_.clear();
  y_.reserve(static_cast<std::size_t>(std::min<std::uint64_t>(expected_samples, kCapacity)));
  n_ = 0;
  stride_ = 1;
}

void DecayFit::add(double V) {
  if (n_ % stride_ == 0) {
    if (y_.size() == kCapacity) {  // compact: keep every other sample, double the stride
      for (std::size_t i = 0; 2 * i < y_.size(); ++i) y_[i] = y_[2 * i];
      y_.resize(kCapacity / 2);
      stride_ *= 2;
    }
    if (n_ % stride_ == 0) y_.push_back(V);
  }
  ++n_;
}

double DecayFit::time_of(std::size_t j, double dt) const {
  return static_cast<double>(j * stride_ - (n_ - n_ / 4)) * dt;
}

DecayFit::Sums DecayFit::sums(double dt, std::vector<double>& y) const {
  // Least-squares sums of y = ln V against t = (index - first) dt over the samples with index
  // >= first = n - n/4 (every sample while the stride is 1); y receives their ln V.
  const std::uint64_t first = n_ - n_ / 4;
  Sums f;
  f.j0 = static_cast<std::size_t>((first + stride_ - 1) / stride_);
  if (y_.size() <= f.j0 + 1) return f;
  y.resize(y_.size() - f.j0);
  for (std::size_t j = f.j0; j < y_.size(); ++j) y[j - f.j0] = std::max(y_[j], 1e-300);
  elementary::log_n(y.data(), y.data(), y.size());  // (in lanes, the same bits)
  for (std::size_t j = f.j0; j < y_.size(); ++j) {
    const double t = time_of(j, dt);
    const double yj = y[j - f.j0];
    f.st += t;
    f.sy += yj;
    f.stt += t * t;
    f.sty += t * yj;
  }
  f.n = static_cast<double>(y_.size() - f.j0);
  f.fitted = true;
  return f;
}

DecayFit::Fit DecayFit::fit(double dt) const {
  std::vector<double> y;  // ln V of the samples fitted, taken once for both passes
  const Sums f = sums(dt, y);
  // (-NaN where there is no fit: negated like the slope, the file's NaN bits stay as they were)
  if (!f.fitted) return {-kNaN, kNaN};
  const double den = f.n * f.stt - f.st * f.st;
  const double slope = den > 0 ? (f.n * f.sty - f.st * f.sy) / den : kNaN;
  if (!(den > 0)) return {-slope, kNaN};
  const double intercept = (f.sy - slope * f.st) / f.n;
  double ss = 0;  // a second pass: the sums' cancellation would hide a noise-free run's rounding
  for (std::size_t j = f.j0; j < y_.size(); ++j) {
    const double r = y[j - f.j0] - (intercept + slope * time_of(j, dt));
    ss += r * r;
  }
  return {-slope, std::sqrt(ss / f.n)};
}

void SteadyWindow::start(std::uint64_t expected_frames) {
  samples_.clear();
  samples_.reserve(static_cast<std::size_t>(std::min<std::uint64_t>(expected_frames, kCapacity)));
  e_sum_.setZero();
  angle2_sum_ = e2_sum_ = pixel2_sum_ = 0;
  n_ = inside_ = 0;
  stride_ = 1;
}

void SteadyWindow::add(double angle_deg, const Vector3d& e, double pixel_err2_mean,
                       double position_mm, bool inside) {
  if (n_ % stride_ == 0) {
    if (samples_.size() == kCapacity) {  // compact: keep every other sample, double the stride
      for (std::size_t i = 0; 2 * i < samples_.size(); ++i) samples_[i] = samples_[2 * i];
      samples_.resize(kCapacity / 2);
      stride_ *= 2;
    }
    if (n_ % stride_ == 0) samples_.push_back({angle_deg, e.norm(), pixel_err2_mean, position_mm});
  }
  ++n_;
  inside_ += inside;
  e_sum_ += e;
  angle2_sum_ += angle_deg * angle_deg;
  e2_sum_ += e.squaredNorm();
  pixel2_sum_ += pixel_err2_mean;
}

SteadyStats SteadyWindow::stats() const {
  SteadyStats st;
  if (n_ == 0) return st;
  const double n = static_cast<double>(n_);
  st.angle_deg_rms = std::sqrt(angle2_sum_ / n);
  st.e_rms = std::sqrt(e2_sum_ / n);
  st.e_bias = (e_sum_ / n).norm();
  st.pixel_rms = std::sqrt(pixel2_sum_ / n);
  st.frac_inside = static_cast<double>(inside_) / n;
  // p95: the order statistic at rank ceil(0.95 m) of the m kept samples (no interpolation).
  std::vector<double> v(samples_.size());
  const std::size_t rank =
      static_cast<std::size_t>(std::ceil(0.95 * static_cast<double>(v.size()))) - 1;
  auto p95 = [&](double Sample::*field) {
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = samples_[i].*field;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(rank), v.end());
    return v[rank];
  };
  st.angle_deg_p95 = p95(&Sample::angle_deg);
  st.e_p95 = p95(&Sample::e_norm);
  st.position_mm_p95 = p95(&Sample::position_mm);
  return st;
}

namespace {
// Below this ||c(0)|| (m) or initial angle (rad) the start is at the goal: the ratios are NaN.
constexpr double kAtGoal = 1e-12;
}  // namespace

void PathMetrics::start(const Vector3d& target_centre_star, const Eigen::Vector2d& image_centre) {
  a_ = detail::PathAccumulator<double>{};
  for (int i = 0; i < 3; ++i) a_.o_star[i] = target_centre_star(i);
  for (int i = 0; i < 2; ++i) a_.centre[i] = image_centre(i);
  a_.goal_depth = target_centre_star.z();  // at the goal R = I, x_f = 0
  a_.q0[0] = a_.q_prev[0] = 1;
  a_.t_fov_exit = PathStats::NaN();
}

void PathMetrics::add(double t, const Matrix3d& R, const Vector3d& x_f, const Vector4d& q,
                      const FixedVector<Eigen::Vector2d, kMaxPoints>& pixels, bool targets_outside,
                      bool vanishing_outside, const Vector3d& v, const Vector3d& omega) {
  // (path_kernel.hpp, the lanes' code)
  path_add_of(
      a_, true, t, R, x_f, q, [&pixels](int i, int c) { return pixels[i](c); }, pixels.size(),
      targets_outside, vanishing_outside, v, omega);
}

PathStats PathMetrics::stats() const {
  PathStats st;
  if (a_.started == 0) return st;
  st.feature_excursion_px = std::sqrt(a_.excursion2);
  st.fov_exit = a_.fov_exit != 0;
  st.t_fov_exit = a_.t_fov_exit;
  st.vp_exit = a_.vp_exit != 0;
  st.path_length_m = a_.length;
  const double d0 = Vector3d(a_.c0[0], a_.c0[1], a_.c0[2]).norm();
  st.path_ratio = d0 > kAtGoal ? a_.length / d0 : PathStats::NaN();
  st.line_excursion_m = std::sqrt(a_.line2);
  st.retreat_m = std::max(0.0, a_.max_depth - std::max(a_.start_depth, a_.goal_depth));
  st.rotation_travelled_deg = rad2deg(a_.rotation);
  const double identity[4] = {1, 0, 0, 0};
  const double theta0 = quaternion_angle_of<double>(a_.q0, identity);
  st.rotation_ratio = theta0 > kAtGoal ? a_.rotation / theta0 : PathStats::NaN();
  st.peak_v = std::sqrt(a_.v2);
  st.peak_omega = std::sqrt(a_.omega2);
  return st;
}

bool has_noise_floor(const LoopSetup& L) {
  return L.effects.pixel_noise_px > 0 || L.options.pixel_quantization ||
         L.options.measurement == MeasurementMode::rendered;
}

RunRecorder::RunRecorder(const LoopSetup& L, Trajectory* trajectory, int record_every)
    : L_(L),
      o_(L.options),
      practical_(L.options.convergence == Convergence::practical),
      noise_floor_(has_noise_floor(L)),
      trajectory_(trajectory) {
  const SimulationOptions& o = o_;
  r_.t_conv = kNaN;
  r_.max_qv_after_conv = kNaN;
  n_steps_ = static_cast<std::uint64_t>(std::llround(o.t_max / o.dt));
  dwell_steps_ = static_cast<std::uint64_t>(std::llround(o.dwell_s / o.dt));
  every_ = record_every > 0 ? static_cast<std::uint64_t>(record_every) : 1;
  if (trajectory_) trajectory_->clear();

  // Path metrics on the true state, every step (docs/path-metrics.md).
  Vector3d target_centre_star = Vector3d::Zero();  // the centre of the N target points in F*
  for (int i = 0; i < L.x_star.size(); ++i) target_centre_star += L.x_star[i];
  path_.start(target_centre_star * (1.0 / L.x_star.size()),
              Eigen::Vector2d(0.5 * L.width, 0.5 * L.height));

  decay_.start(n_steps_ + 1);
  // Practical convergence: the steady window is the last steady_window_s before t_max.
  const std::uint64_t window_steps = std::min<std::uint64_t>(
      n_steps_, static_cast<std::uint64_t>(std::llround(o.steady_window_s / o.dt)));
  window_start_ = n_steps_ - window_steps;
  if (practical_) window_.start(window_steps / L.frame_period_steps + 1);
  // ||q_v||, ||e|| and the largest pixel error are kept squared: the ball's tests compare the
  // squares with the sqrt_threshold of the tolerances (the same decisions), the maxima are
  // maxima of squares (the root is monotonic) and the roots are taken where a value is read:
  // the same numbers, without square roots per step.
  qv2_tol_ = sqrt_threshold(o.tol_qv);
  e2_tol_ = sqrt_threshold(o.tol_e);
  pixel2_tol_ = sqrt_threshold(o.tol_pixel_px);
  angle_ = true_angle_bracket(o.tol_angle_deg);
  const double eps_per_allowance = std::numeric_limits<double>::epsilon() / L.vp_allowance;
  n_.lyap_floor = kLyapunovFloorFactor * eps_per_allowance * eps_per_allowance;
  n_.lyap_weight = L.lyap_weight;
  n_.prev_V = n_.prev_Vp = n_.prev_Vc = kNaN;
  if (!std::isfinite(L.lyap_weight)) n_.max_Vc_increase = kNaN;
}

bool RunRecorder::after_observe(const LoopState& s, std::optional<Status> stop) {
  const LoopSetup& L = L_;
  const SimulationOptions& o = o_;
  const bool practical = practical_;
  RunResult& r = r_;
  const std::uint64_t k = s.k;
  const double t = static_cast<double>(k) * o.dt;
  recorded_last_ = false;
  if (trajectory_ && (k % every_ == 0 || stop)) {
    record(*trajectory_, s, t);
    recorded_last_ = true;
  }
  r.t_end = t;
  r.steps = k;
  r.frames_rejected = s.frames_rejected;
  r.max_rejected_run = s.max_rejected_run;
  r.outliers = s.outliers;
  r.decomposition_switches =
      s.decomposed_frames ? static_cast<double>(s.decomposition_switches) : kNaN;
  // A step that stopped for fov still saw the whole image (s.q is not yet this step's then).
  // (Unless the driver took the path metrics: take_path_metrics.)
  if (!path_outside_ && (!stop || *stop == Status::fov))
    path_.add(t, s.R, s.x_f, stop ? quaternion_from_rotation(s.R) : s.q, s.pixels,
              s.targets_outside, s.vanishing_outside, s.v, s.omega);
  if (stop) {
    r.status = *stop;
    return false;
  }
  if (!numbers_outside_) {  // (path_kernel.hpp, the lanes' code)
    const int n_px = s.pixels.size();
    record_add_of(
        n_, true, k == 0, s.V, s.q, s.q_cont, s.q_hat, s.e,
        [&s](int i, int c) { return s.pixels[i](c); },
        [&L](int i, int c) { return L.p_star[i](c); }, n_px,
        n_px == 4 ? 0.25 : 1.0 / n_px);  // (no division in the paper's case)
  }
  const double qv2 = n_.qv2, e2 = n_.e2, pixel_max2 = n_.pixel_max2;
  measured_ = true;
  // The 2 % band of the initial norms (a norm that starts at 0 is not tested).
  if (k == 0) {
    const detail::Lanes n0 = detail::Lanes(qv2, e2).sqrt();
    qv2_band_ = n0[0] > 0 ? sqrt_at_most(kSettleBand * n0[0]) : -1.0;
    e2_band_ = n0[1] > 0 ? sqrt_at_most(kSettleBand * n0[1]) : -1.0;
  }
  inside_band_ = (qv2_band_ < 0 || qv2 <= qv2_band_) && (e2_band_ < 0 || e2 <= e2_band_);
  if (!inside_band_) last_outside_band_ = static_cast<std::int64_t>(k);
  decay_.add(s.V);
  if (s.sign_strength > kSignResolvable) {
    if (branch_prev_ != 0 && s.branch != branch_prev_) ++r.sign_flips;
    branch_prev_ = s.branch;
  }

  // The ball: ||q_v|| < tol_qv (or the true angle < tol_angle_deg) and ||e|| < tol_e (or the
  // largest true pixel error < tol_pixel_px).
  // The true angle (an asin) only where it is read: by tol_angle_deg where the bracket does not
  // decide the test (true_angle_bracket), by the steady window at its frames.
  const bool rotation_ok =
      o.tol_angle_deg > 0 ? true_angle_below(angle_, qv2, o.tol_angle_deg) : qv2 < qv2_tol_;
  const bool translation_ok =
      o.tol_pixel_px > 0 ? pixel_max2 < pixel2_tol_ : e2 < e2_tol_;  // (the squares: above)
  const bool conv_ok = rotation_ok && translation_ok;
  if (practical) {
    if (!conv_ok) last_outside_ = static_cast<std::int64_t>(k);
    if (k >= window_start_ && k % L.frame_period_steps == 0)
      window_.add(true_angle_deg(qv2), s.e, n_.pixel_err2, 1e3 * s.x_f.norm(),
                  conv_ok);  // ||x_f||: the centre of F in F*
    if (k >= n_steps_) {
      const bool settled = last_outside_ < static_cast<std::int64_t>(n_steps_);
      r.t_settle = settled ? static_cast<double>(last_outside_ + 1) * o.dt : kNaN;
      r.status = last_outside_ < static_cast<std::int64_t>(window_start_) ? Status::converged
                                                                          : Status::timeout;
      if (r.status == Status::converged) r.t_conv = r.t_settle;
      return false;
    }
    return true;
  }
  if (conv_ok) {
    if (streak_start_ < 0) {
      streak_start_ = static_cast<std::int64_t>(k);
      streak_max_qv2_ = 0;
    }
    streak_max_qv2_ = std::max(streak_max_qv2_, qv2);
  } else {
    streak_start_ = -1;
  }
  if (first_conv_ >= 0) max_qv2_after_conv_ = std::max(max_qv2_after_conv_, qv2);
  if (first_conv_ < 0 && conv_ok && k - static_cast<std::uint64_t>(streak_start_) >= dwell_steps_) {
    first_conv_ = streak_start_;
    r.t_conv = static_cast<double>(first_conv_) * o.dt;
    max_qv2_after_conv_ = streak_max_qv2_;
    if (o.stop_on_convergence) {
      r.status = Status::converged;
      return false;
    }
  }
  if (k >= n_steps_) {
    r.status = first_conv_ >= 0 && conv_ok ? Status::converged : Status::timeout;
    return false;
  }
  return true;
}

RunResult RunRecorder::finish(const LoopState& s) {
  RunResult& r = r_;
  const SimulationOptions& o = o_;
  r.converged = r.status == Status::converged;
  if (measured_) {
    // (the two roots in one instruction, each lane exactly std::sqrt)
    const detail::Lanes qe = detail::Lanes(n_.qv2, n_.e2).sqrt();
    r.final_qv_norm = qe[0];
    r.final_e_norm = qe[1];
  }
  r.max_V_increase = n_.max_V_increase;
  r.max_Vp_increase = n_.max_Vp_increase;
  r.max_Vc_increase = n_.max_Vc_increase;
  r.max_qv_after_conv = std::sqrt(max_qv2_after_conv_);
  r.max_pixel_error = std::sqrt(n_.max_pixel2);
  if (trajectory_ && !recorded_last_) record(*trajectory_, s, r.t_end);
  const DecayFit::Fit fit = decay_.fit(o.dt);
  r.decay_rate = fit.rate;
  r.decay_scatter = fit.scatter;
  r.censored = is_censored(r.status, r.decay_rate, r.t_end, noise_floor_ ? r.decay_scatter : kNaN);
  r.Vp_increase_ratio = r.max_Vp_increase / L_.vp_allowance;
  r.Vc_increase_ratio = r.max_Vc_increase / L_.vp_allowance;  // (NaN where (47) fails)
  const bool ended_running = r.status == Status::converged || r.status == Status::timeout;
  r.t_settle_2pct = measured_ && ended_running && inside_band_
                        ? static_cast<double>(last_outside_band_ + 1) * o.dt
                        : kNaN;
  if (practical_) r.steady = window_.stats();
  r.path = path_.stats();
  return r;
}

RunResult simulate(const LoopSetup& L, const RelativePose& pose, Trajectory* trajectory,
                   int record_every) {
  LoopState s = initial_state(L, pose);
  RunRecorder run(L, trajectory, record_every);
  while (run.after_observe(s, observe(L, s))) advance(L, s);
  return run.finish(s);
}

}  // namespace vsrobust
