// The measurement of the whole step in lanes (tests/bench/lanes_step.hpp, docs/performance.md)
// times code that computes what the loop computes: every lane of step_lanes, with the build's
// baseline instructions (K = 1, 2, 4) and with AVX2 (K = 4), has after every step the bits of
// observe() + advance() for that lane's trial (or NaN where they have NaN), and stops with the
// same status at the same step, over whole runs of trials that differ in everything a sweep
// samples (the calibration estimate, the gains, the initial pose), with the options of the
// fast path varied (sign policies, fov, bad-frame policies, saturation).
#include <catch2/catch.hpp>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <random>
#include <vector>

#include "loop/lanes_avx2.hpp"  // (defined where VSROBUST_LANES_AVX2 is)
#include "loop/lanes_pack.hpp"
#include "loop/loop_internal.hpp"
#include "loop/simulate_lanes.hpp"
#include "test_util.hpp"
#include "vsrobust/camera.hpp"
#include "vsrobust/geometry.hpp"
#include "vsrobust/scene.hpp"
#include "vsrobust/simulator.hpp"

using namespace vsrobust;
using namespace vsrobust::test;

namespace {

bool avx2() { return detail::lanes_avx2(); }

// The fields step_lanes keeps, compared; the name of the first that differs, or "".
std::string differs(const LoopState& a, const LoopState& b) {
  // (in the order a step computes them: the first that differs is nearest the cause)
  if (a.pixels.size() != b.pixels.size()) return "pixels";
  for (int i = 0; i < a.pixels.size(); ++i)
    if (!same_bits_or_nan(a.pixels[i], b.pixels[i])) return "pixels";
  if (a.targets_outside != b.targets_outside) return "targets_outside";
  if (a.vanishing_outside != b.vanishing_outside) return "vanishing_outside";
  if (!same_bits_or_nan(a.q, b.q)) return "q";
  if (!same_bits_or_nan(a.q_cont, b.q_cont)) return "q_cont";
  if (!same_bits_or_nan(a.e, b.e)) return "e";
  if (!same_bits_or_nan(a.V, b.V)) return "V";
  if (!same_bits_or_nan(a.Vp, b.Vp)) return "Vp";
  if (a.rejected != b.rejected) return "rejected";
  if (a.frames_rejected != b.frames_rejected) return "frames_rejected";
  if (a.rejected_run != b.rejected_run) return "rejected_run";
  if (a.max_rejected_run != b.max_rejected_run) return "max_rejected_run";
  if (!same_bits_or_nan(a.q_hat, b.q_hat)) return "q_hat";
  if (!same_bits_or_nan(a.sign_strength, b.sign_strength)) return "sign_strength";
  if (a.branch != b.branch) return "branch";
  if (!same_bits_or_nan(a.u_prev, b.u_prev)) return "u_prev";
  if (!same_bits_or_nan(a.omega, b.omega)) return "omega";
  if (!same_bits_or_nan(a.v, b.v)) return "v";
  if (!same_bits_or_nan(a.R, b.R)) return "R";
  if (!same_bits_or_nan(a.x_f, b.x_f)) return "x_f";
  if (a.k != b.k) return "k";
  if (a.decomposed_frames != b.decomposed_frames) return "decomposed_frames";
  if (a.decomposition_switches != b.decomposition_switches) return "decomposition_switches";
  if (!same_bits_or_nan(a.n_selected, b.n_selected)) return "n_selected";
  return "";
}

struct TrialSpec {
  LoopSetup L;
  RelativePose pose;
};

// Trial i of an option set: the calibration estimate as order-of-magnitude.json samples it
// (alpha_hat / alpha log-uniform in [0.1, 10], beta the same scale) with a principal point and
// skew error, the gains, and the paper's initial pose turned and moved (some far enough to
// leave the image or come too close).
TrialSpec draw_trial(std::mt19937_64& g, const SimulationOptions& o, const LoopEffects& fx,
                     std::uint64_t id = 0, ControllerKind law = ControllerKind::quaternion,
                     const Scene& scene = paper_scene()) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), gain(0.5, 6.0);
  Intrinsics k = intrinsics_of(scene.A);
  const double scale = std::pow(10.0, u(g));
  k.alpha *= scale;
  k.beta *= scale;
  k.u0 += 40.0 * u(g);
  k.v0 += 40.0 * u(g);
  k.phi += 0.05 * u(g);
  const Matrix3d A_hat = calibration_matrix(k);
  TrialSpec t;
  t.L =
      make_loop_setup(scene, A_hat, Gains{gain(g), gain(g), gain(g)}, o, fx, law, NoiseKey{1, id});
  const RelativePose p0 = relative_pose(paper_initial_camera(), scene.desired);
  const double turn = std::uniform_real_distribution<double>(0.0, 2.6)(g);
  t.pose.R = so3_exp(turn * random_unit(g)) * p0.R;
  t.pose.x_f = p0.x_f + 0.6 * Vector3d{u(g), u(g), u(g)};
  return t;
}

struct Counts {
  std::map<int, int> statuses;     // -1: ran to the end of the test's steps
  std::map<int, long> rejections;  // steps with a rejected frame, by kind
  long steps = 0, saturated = 0;
  long nan_undistorted = 0;  // frames whose lens correction has no preimage for a target pixel
  long decomposed = 0, switches = 0;  // steps after a decomposed frame, after a switch
};

// Runs `trials` through K lanes (refilled as trials stop) and through observe() + advance(),
// comparing after every step. lanes_fn: the lane step (baseline or AVX2).
template <int K, class Step>
void check_runs(const std::vector<TrialSpec>& trials, std::uint64_t max_steps, Step lanes_fn,
                Counts& counts) {
  const StepLanesSetup S = lanes_pack::step_lanes_setup(trials[0].L);
  StepLanes<K> lanes{};
  LoopState scalar[K];
  int trial_of[K];
  std::size_t next = 0;
  auto fill = [&](int l) {
    if (next >= trials.size()) {
      trial_of[l] = -1;
      return;
    }
    trial_of[l] = static_cast<int>(next);
    scalar[l] = initial_state(trials[next].L, trials[next].pose);
    lanes_pack::put_trial(lanes, l, trials[next].L, scalar[l]);
    ++next;
  };
  for (int l = 0; l < K; ++l) fill(l);
  for (;;) {
    bool any = false;
    for (int l = 0; l < K; ++l) any = any || trial_of[l] >= 0;
    if (!any) break;
    int stop[K];
    lanes_fn(S, lanes, stop);
    for (int l = 0; l < K; ++l) {
      if (trial_of[l] < 0) continue;
      const LoopSetup& L = trials[static_cast<std::size_t>(trial_of[l])].L;
      const std::optional<Status> st = observe(L, scalar[l]);
      INFO("trial " << trial_of[l] << " lane " << l << " step " << scalar[l].k);
      REQUIRE(stop[l] == (st ? static_cast<int>(*st) : -1));
      if (st) {
        // What the run's bookkeeping reads at a stop (RunRecorder: the counters; at fov, the
        // pose, the pixels, the outside flags and the held commands for the path metrics).
        const LoopState got = lanes_pack::get_state(S, lanes, l);
        const LoopState& ref = scalar[l];
        CHECK(got.frames_rejected == ref.frames_rejected);
        CHECK(got.max_rejected_run == ref.max_rejected_run);
        if (*st == Status::fov) {
          // (the lanes advanced the stopped lane with its held command: the pose the path
          // metrics read, before the advance, is the previous step's, compared there)
          LoopState moved = ref;
          advance(L, moved);
          CHECK(same_bits_or_nan(got.R, moved.R));
          CHECK(same_bits_or_nan(got.x_f, moved.x_f));
          for (int i = 0; i < ref.pixels.size(); ++i)
            CHECK(same_bits_or_nan(got.pixels[i], ref.pixels[i]));
          CHECK(got.targets_outside == ref.targets_outside);
          CHECK(got.vanishing_outside == ref.vanishing_outside);
          CHECK(same_bits_or_nan(got.v, ref.v));
          CHECK(same_bits_or_nan(got.omega, ref.omega));
        }
        ++counts.statuses[static_cast<int>(*st)];
        fill(l);
        continue;
      }
      if (scalar[l].measured_step == scalar[l].k && !L.effects.lens_hat.zero()) {
        bool nan = false;  // (undistort_pixel's [NaN, NaN, 1]: the frame is rejected)
        for (const Eigen::Vector2d& p : scalar[l].pixels_measured)
          nan =
              nan || std::isnan(undistort_pixel(L.A_hat, L.effects.lens_hat, p.homogeneous()).x());
        counts.nan_undistorted += nan;
      }
      advance(L, scalar[l]);
      ++counts.steps;
      counts.decomposed += scalar[l].decomposed_frames > 0;
      counts.switches += scalar[l].decomposition_switches > 0;
      if (scalar[l].rejected) ++counts.rejections[static_cast<int>(*scalar[l].rejected)];
      const LoopState got = lanes_pack::get_state(S, lanes, l);
      const std::string field = differs(got, scalar[l]);
      INFO("first field that differs: " << field);
      REQUIRE(field.empty());
      if (scalar[l].k >= max_steps) {
        ++counts.statuses[-1];
        fill(l);
      }
    }
  }
}

struct OptionSet {
  const char* name;
  SimulationOptions o;
  LoopEffects fx;
  void (*per_trial)(int i, LoopEffects& fx) = nullptr;  // what a sweep samples per trial
  ControllerKind (*law)(int i) = nullptr;               // the law per trial (quaternion)
  Scene scene = paper_scene();
};

// The paper's scene with n target points (its four and a grid's others, in its plane) and m
// vanishing directions (its four and others about them).
Scene scene_of(int n, int m) {
  Scene s = paper_scene();
  for (int i = 4; i < n; ++i)
    s.O.push_back(Vector3d(-0.045 + 0.09 * (i % 8) / 7.0, -0.045 + 0.011 * (i / 8), 0));
  for (int i = 4; i < m; ++i)
    s.m_v_star.push_back(Vector3d(0.03 * std::cos(i), 0.025 * std::sin(2.0 * i), 1));
  return s;
}

std::vector<OptionSet> option_sets() {
  std::vector<OptionSet> sets;
  OptionSet a{"defaults", {}, {}};
  sets.push_back(a);
  OptionSet b{"continuity plus, fov fail, bad frames zero, saturation", {}, {}};
  b.o.sign = SignPolicy::continuity;
  b.o.fov = FovPolicy::fail;
  b.o.bad_frame = BadFramePolicy::zero;
  b.o.max_rejected_frames = 5;
  b.fx.v_max = 0.3;
  b.fx.omega_max = 0.8;
  sets.push_back(b);
  OptionSet c{"continuity minus, bad frames fail, tight similarity", {}, {}};
  c.o.sign = SignPolicy::continuity;
  c.o.initial_branch = Branch::minus;
  c.o.bad_frame = BadFramePolicy::fail;
  c.o.similarity_tol = 0.05;
  c.o.depth_ratio_max = 2.0;
  sets.push_back(c);
  OptionSet d{"hold with a large degenerate_tol", {}, {}};
  d.o.degenerate_tol = 0.05;
  d.o.diverge_e = 3.0;
  sets.push_back(d);
  // The camera of a real loop (corrupt_pixels, the frame ring): pixel noise drawn per trial
  // (its own counters), some trials without; a 30 Hz camera (a frame every 17th period at
  // dt = 2 ms) with 0 to 3 frames of latency; quantization to whole pixels after the noise.
  OptionSet e{"pixel noise 0 to 1 px, bad frames zero", {}, {}};
  e.o.bad_frame = BadFramePolicy::zero;
  e.per_trial = [](int i, LoopEffects& fx) { fx.pixel_noise_px = 0.25 * (i % 5); };
  sets.push_back(e);
  OptionSet f{
      "30 Hz camera, latency 0 to 3 frames, 0.5 px noise, extrinsic error, continuity", {}, {}};
  f.o.sign = SignPolicy::continuity;
  f.fx.frame_rate_hz = 30;
  f.fx.pixel_noise_px = 0.5;
  f.per_trial = [](int i, LoopEffects& fx) {
    fx.latency_frames = i % 4;
    if (i % 3 != 0) {  // (a third of the trials without: an exact extrinsic in the same lanes)
      fx.extrinsic_R =
          Eigen::AngleAxisd(0.035, Vector3d(1.0, i, 2.0).normalized()).toRotationMatrix();
      fx.extrinsic_t = Vector3d(0.01 * (i % 2), -0.02, 0.005);
    }
  };
  sets.push_back(f);
  OptionSet q{"quantized pixels, 100 Hz, latency 2, noise 0 or 0.3 px", {}, {}};
  q.o.pixel_quantization = true;
  q.fx.frame_rate_hz = 100;
  q.fx.latency_frames = 2;
  q.per_trial = [](int i, LoopEffects& fx) { fx.pixel_noise_px = i % 2 ? 0.3 : 0.0; };
  sets.push_back(q);
  // A real lens (lens-correction.json, lens-estimate.json): barrel k1 = -0.2, uncorrected or
  // corrected with an estimate drawn per trial (k1_hat in [-0.45, 0.05], strong enough to fold
  // the map for some pixels: no preimage, NaN), a third of the trials with tangential terms and
  // k2 (the general arithmetic in the same lanes as the radial one), a sixth without a lens but
  // with an estimate; the desired image from the model, a 30 Hz camera, 0.5 px noise.
  OptionSet n{"lens k1 -0.2 with estimates per trial, tangential, 30 Hz, 0.5 px noise", {}, {}};
  n.o.desired_image = DesiredImage::model;
  n.fx.frame_rate_hz = 30;
  n.fx.pixel_noise_px = 0.5;
  n.fx.lens.k1 = -0.2;
  n.per_trial = [](int i, LoopEffects& fx) {
    if (i % 4 != 0) fx.lens_hat.k1 = -0.45 + 0.5 * ((7 * i) % 24) / 23.0;
    if (i % 3 == 1) {
      fx.lens.k2 = 0.05;
      fx.lens.p1 = 1e-3;
      fx.lens_hat.p2 = -5e-4;
    }
    if (i % 6 == 5) fx.lens = Lens{};
  };
  sets.push_back(n);
  // The same lenses with the image taught through them, latency, quantization and fov fail.
  OptionSet t = n;
  t.name = "lens with estimates, taught image, latency 1, quantized, fov fail";
  t.o.desired_image = DesiredImage::taught;
  t.o.pixel_quantization = true;
  t.o.fov = FovPolicy::fail;
  t.fx.latency_frames = 1;
  sets.push_back(t);
  // The axis-angle laws ((38) with theta_hat u_hat, or theta u of R_hat or of its nearest
  // rotation) beside the paper's in the same lanes, with noise, continuity and a lens.
  OptionSet w{"axis-angle laws per trial, 0.3 px noise, continuity, bad frames zero", {}, {}};
  w.o.sign = SignPolicy::continuity;
  w.o.bad_frame = BadFramePolicy::zero;
  w.fx.pixel_noise_px = 0.3;
  w.per_trial = [](int i, LoopEffects& fx) { fx.lens.k1 = i % 5 == 2 ? -0.1 : 0.0; };
  w.law = [](int i) {
    const ControllerKind kinds[4] = {ControllerKind::axis_angle, ControllerKind::quaternion,
                                     ControllerKind::axis_angle_thetau,
                                     ControllerKind::thetau_orthonormal};
    return kinds[i % 4];
  };
  sets.push_back(w);
  // A practitioner's target (lab-checkerboard.json): N points and M directions with the DLT
  // (odd counts: a set's last draw of noise half used), each set's method its own (the DLT on
  // nine points beside the minimal solution on four), the DLT on the paper's four.
  OptionSet g{"9 points, 5 directions, DLT, 30 Hz, 0.5 px noise, latency 0 to 2", {}, {}};
  g.scene = scene_of(9, 5);
  g.o.homography = g.o.vanishing_homography = HomographyMethod::dlt;
  g.fx.frame_rate_hz = 30;
  g.fx.pixel_noise_px = 0.5;
  g.per_trial = [](int i, LoopEffects& fx) { fx.latency_frames = i % 3; };
  sets.push_back(g);
  OptionSet h{"7 points DLT, the paper's 4 directions minimal, quantized, bad frames zero", {}, {}};
  h.scene = scene_of(7, 4);
  h.o.homography = HomographyMethod::dlt;
  h.o.pixel_quantization = true;
  h.o.bad_frame = BadFramePolicy::zero;
  h.fx.pixel_noise_px = 0.3;
  h.fx.lens.k1 = -0.1;
  sets.push_back(h);
  OptionSet d4{"the paper's 4 + 4 with the DLT, continuity, fov fail", {}, {}};
  d4.o.homography = HomographyMethod::dlt;
  d4.o.vanishing_homography = HomographyMethod::dlt;
  d4.o.sign = SignPolicy::continuity;
  d4.o.fov = FovPolicy::fail;
  sets.push_back(d4);
  // The laws with their own callbacks (image-based, decomposed), lane by lane beside the
  // paper's, with noise, a 30 Hz camera, latency, a lens and N points.
  OptionSet ib{
      "ibvs, homography_2d, pbvs, 2half_d per trial, 0.3 px noise, 30 Hz, latency 1", {}, {}};
  ib.o.bad_frame = BadFramePolicy::zero;
  ib.fx.pixel_noise_px = 0.3;
  ib.fx.frame_rate_hz = 30;
  ib.fx.latency_frames = 1;
  ib.per_trial = [](int i, LoopEffects& fx) { fx.lens.k1 = i % 5 == 2 ? -0.1 : 0.0; };
  ib.law = [](int i) {
    const ControllerKind kinds[5] = {ControllerKind::ibvs, ControllerKind::homography_2d,
                                     ControllerKind::pbvs, ControllerKind::two_half_d,
                                     ControllerKind::quaternion};
    return kinds[i % 5];
  };
  sets.push_back(ib);
  OptionSet ibn = ib;
  ibn.name = "the same laws on 9 points and 5 directions with the DLT";
  ibn.scene = scene_of(9, 5);
  ibn.o.homography = ibn.o.vanishing_homography = HomographyMethod::dlt;
  sets.push_back(ibn);
  for (OptionSet& s : sets) {
    s.o.measurement = MeasurementMode::image;
    s.o.dt = 0.002;
  }
  return sets;
}

}  // namespace

TEST_CASE("step_lanes: every lane is observe() + advance() to the bit, step by step", "[lanes]") {
  std::mt19937_64 g(20261220);
  const std::uint64_t max_steps = 1500;  // 3 s at dt = 2 ms
  std::map<int, int> statuses;           // over all option sets
  std::map<int, long> rejections;
  long nan_undistorted = 0, decomposed = 0;
  for (const OptionSet& set : option_sets()) {
    std::vector<TrialSpec> trials;
    for (int i = 0; i < 24; ++i) {
      LoopEffects fx = set.fx;
      if (set.per_trial) set.per_trial(i, fx);
      trials.push_back(draw_trial(g, set.o, fx, static_cast<std::uint64_t>(i),
                                  set.law ? set.law(i) : ControllerKind::quaternion, set.scene));
    }
    for (const TrialSpec& t : trials) REQUIRE(lanes_pack::fast_path(t.L));
    INFO("option set: " << set.name);
    Counts c1, c2, c4, c4a;
    check_runs<1>(
        trials, max_steps, [](auto& S, auto& s, auto& stop) { step_lanes<1>(S, s, stop); }, c1);
    check_runs<2>(
        trials, max_steps, [](auto& S, auto& s, auto& stop) { step_lanes<2>(S, s, stop); }, c2);
    check_runs<4>(
        trials, max_steps, [](auto& S, auto& s, auto& stop) { step_lanes<4>(S, s, stop); }, c4);
#ifdef VSROBUST_LANES_AVX2
    if (avx2())
      check_runs<4>(
          trials, max_steps, [](auto& S, auto& s, auto& stop) { step_lanes4_avx2(&S, &s, stop); },
          c4a);
#endif
    std::string seen;
    for (const auto& [st, n] : c1.statuses)
      seen += (st < 0 ? std::string("running") : name_of(static_cast<Status>(st))) + " " +
              std::to_string(n) + ", ";
    for (const auto& [r, n] : c1.rejections)
      seen += std::string("rejected ") + name_of(static_cast<Rejection>(r)) + " " +
              std::to_string(n) + ", ";
    if (c1.nan_undistorted > 0)
      seen += "corrections without preimage " + std::to_string(c1.nan_undistorted) + ", ";
    if (c1.decomposed > 0)
      seen += "steps after a decomposed frame " + std::to_string(c1.decomposed) +
              ", after a switch " + std::to_string(c1.switches) + ", ";
    decomposed += c1.decomposed;
    WARN(set.name << ": " << c1.steps << " steps; " << seen);
    CHECK(c2.steps == c1.steps);
    CHECK(c4.steps == c1.steps);
    for (const auto& [st, n] : c1.statuses) statuses[st] += n;
    for (const auto& [r, n] : c1.rejections) rejections[r] += n;
    nan_undistorted += c1.nan_undistorted;
  }
  // The runs met these (others, diverged, numerical and the rejections not_finite and
  // not_similar, they did not).
  for (const Status st : {Status::depth, Status::fov, Status::degenerate, Status::lost})
    CHECK(statuses[static_cast<int>(st)] > 0);
  CHECK(statuses[-1] > 0);
  for (const Rejection r : {Rejection::degenerate, Rejection::depth_ratio})
    CHECK(rejections[static_cast<int>(r)] > 0);
  CHECK(nan_undistorted > 0);  // (the lens sets: a correction without preimage, in the lanes too)
  CHECK(decomposed > 0);       // (pbvs and 2half_d: their counters, in the lanes too)
}

TEST_CASE("fast_path: default-deny, every loop option the lanes do not implement runs scalar",
          "[lanes]") {
  // (fast_path names every field of the setup: a new one does not compile until listed. Here
  // each option off the fast path, alone, takes a trial off it, and the options the lanes
  // implement keep it on.)
  const Scene scene = paper_scene();
  auto setup = [&](SimulationOptions o, LoopEffects fx,
                   ControllerKind law = ControllerKind::quaternion) {
    o.measurement = MeasurementMode::image;
    const Vector3d gn = paper_gains(1);
    return make_loop_setup(scene, paper_A_hat(1), Gains{gn(0), gn(1), gn(2)}, o, fx, law,
                           NoiseKey{1, 0});
  };
  CHECK(lanes_pack::fast_path(setup({}, {})));
  {  // implemented: saturation, the sign policies, fov, bad frames, the calibrated law
    LoopEffects fx;
    fx.v_max = 0.1;
    fx.omega_max = 0.2;
    SimulationOptions o;
    o.sign = SignPolicy::continuity;
    o.initial_branch = Branch::minus;
    o.fov = FovPolicy::fail;
    o.bad_frame = BadFramePolicy::zero;
    CHECK(lanes_pack::fast_path(setup(o, fx)));
    CHECK(lanes_pack::fast_path(setup({}, {}, ControllerKind::calibrated_quaternion)));
    fx = {};
    fx.frame_rate_hz = 1000;  // dt = 1 ms: a frame every period
    CHECK(lanes_pack::fast_path(setup({}, fx)));
    // the camera of a real loop: noise, a 30 Hz camera, latency, quantization
    fx.pixel_noise_px = 0.5;
    fx.frame_rate_hz = 30;
    fx.latency_frames = kMaxLatencyFrames;
    o = {};
    o.pixel_quantization = true;
    CHECK(lanes_pack::fast_path(setup(o, fx)));
    // an extrinsic error
    fx.extrinsic_R = Eigen::AngleAxisd(1e-3, Vector3d::UnitX()).toRotationMatrix();
    fx.extrinsic_t = Vector3d(0, 0, 1e-3);
    CHECK(lanes_pack::fast_path(setup(o, fx)));
    // a lens and its estimate, radial and tangential
    fx.lens = Lens{-0.1, 0.01, 0.0, 1e-4};
    fx.lens_hat = Lens{-0.05, 0.0, 1e-4, 0.0};
    CHECK(lanes_pack::fast_path(setup(o, fx)));
  }
  auto off_with = [&](auto change) {
    LoopEffects fx;
    SimulationOptions o;
    change(o, fx);
    return !lanes_pack::fast_path(setup(o, fx));
  };
  CHECK(off_with([](SimulationOptions&, LoopEffects& fx) { fx.outlier_rate = 0.01; }));
  CHECK(off_with([](SimulationOptions&, LoopEffects& fx) { fx.robot.time_constant_s = 0.05; }));
  CHECK(off_with([](SimulationOptions&, LoopEffects& fx) { fx.robot.max_accel_mps2 = 2; }));
  CHECK(off_with([](SimulationOptions&, LoopEffects& fx) { fx.robot.max_angular_accel_rps2 = 8; }));
  // the DLT on either set is in the lanes (each lane calling the scalar estimate), RANSAC not
  CHECK_FALSE(
      off_with([](SimulationOptions& o, LoopEffects&) { o.homography = HomographyMethod::dlt; }));
  CHECK_FALSE(off_with(
      [](SimulationOptions& o, LoopEffects&) { o.vanishing_homography = HomographyMethod::dlt; }));
  const auto ransac = [&](bool targets) {  // (five points at least)
    SimulationOptions o;
    o.measurement = MeasurementMode::image;
    (targets ? o.homography : o.vanishing_homography) = HomographyMethod::ransac;
    (targets ? o.vanishing_homography : o.homography) = HomographyMethod::dlt;
    return lanes_pack::fast_path(make_loop_setup(scene_of(6, 6), paper_A_hat(1), Gains{1, 1, 1}, o,
                                                 LoopEffects{}, ControllerKind::quaternion,
                                                 NoiseKey{1, 0}));
  };
  CHECK_FALSE(ransac(true));
  CHECK_FALSE(ransac(false));
  // every law that runs is in the lanes: the axis-angle ones as (38) with another rotation
  // feature, the image-based and decomposed ones and a user's by their callbacks, lane by lane
  for (const ControllerKind law :
       {ControllerKind::axis_angle, ControllerKind::axis_angle_thetau,
        ControllerKind::thetau_orthonormal, ControllerKind::ibvs, ControllerKind::homography_2d,
        ControllerKind::pbvs, ControllerKind::two_half_d})
    CHECK(lanes_pack::fast_path(setup({}, {}, law)));
  LoopSetup L = setup({}, {}, ControllerKind::axis_angle);
  ControlLaw users = *L.law;  // (the same omega, a law of its own: its callback lane by lane)
  L.law = &users;
  CHECK(lanes_pack::fast_path(L));
  users.foreign = true;  // (a law known by name only cannot run)
  CHECK_FALSE(lanes_pack::fast_path(L));
  L = setup({}, {});
  L.options.measurement = MeasurementMode::oracle;
  CHECK_FALSE(lanes_pack::fast_path(L));
  // N target points and M directions (the DLT by default above four) up to kLanePoints each
  const Vector3d gn = paper_gains(1);
  const auto with = [&](int n, int m) {
    SimulationOptions o;
    o.measurement = MeasurementMode::image;
    o.homography = default_homography_method(n);
    o.vanishing_homography = default_homography_method(m);
    return lanes_pack::fast_path(make_loop_setup(scene_of(n, m), paper_A_hat(1),
                                                 Gains{gn(0), gn(1), gn(2)}, o, LoopEffects{},
                                                 ControllerKind::quaternion, NoiseKey{1, 0}));
  };
  CHECK(with(5, 4));
  CHECK(with(4, 5));
  CHECK(with(kLanePoints, kLanePoints));
  CHECK_FALSE(with(kLanePoints + 1, 4));
  CHECK_FALSE(with(4, kLanePoints + 1));
}

namespace {
// Every number of a run's result, the same bits (or both NaN).
void require_same_run(const RunResult& a, const RunResult& b) {
  CHECK(a.status == b.status);
  CHECK(a.converged == b.converged);
  CHECK(a.steps == b.steps);
  CHECK(a.sign_flips == b.sign_flips);
  CHECK(a.frames_rejected == b.frames_rejected);
  CHECK(a.max_rejected_run == b.max_rejected_run);
  CHECK(a.path.fov_exit == b.path.fov_exit);
  CHECK(a.path.vp_exit == b.path.vp_exit);
  auto numbers = [](const RunResult& r) {
    return std::array<double, 29>{r.t_conv,
                                  r.final_qv_norm,
                                  r.final_e_norm,
                                  r.max_qv_after_conv,
                                  r.max_V_increase,
                                  r.max_Vp_increase,
                                  r.Vp_increase_ratio,
                                  r.decay_rate,
                                  r.max_pixel_error,
                                  r.t_end,
                                  r.t_settle,
                                  r.steady.angle_deg_rms,
                                  r.steady.angle_deg_p95,
                                  r.steady.e_rms,
                                  r.steady.e_p95,
                                  r.steady.e_bias,
                                  r.steady.position_mm_p95,
                                  r.steady.pixel_rms,
                                  r.steady.frac_inside,
                                  r.path.feature_excursion_px,
                                  r.path.t_fov_exit,
                                  r.path.path_length_m,
                                  r.path.path_ratio,
                                  r.path.line_excursion_m,
                                  r.path.retreat_m,
                                  r.path.rotation_travelled_deg,
                                  r.path.rotation_ratio,
                                  r.path.peak_v,
                                  r.path.peak_omega};
  };
  const auto xa = numbers(a), xb = numbers(b);
  for (std::size_t i = 0; i < xa.size(); ++i) {
    INFO("number " << i);
    CHECK(same_bits_or_nan(xa[i], xb[i]));
  }
}
}  // namespace

TEST_CASE("simulate_lanes: every result is simulate()'s to the bit, whatever it is paired with",
          "[lanes]") {
  // Each option set's trials through simulate_lanes (so its policies run in lanes: fov fail,
  // bad frames zeroed or failing, continuity, saturation), mixed with trials off the fast path
  // (a robot's lag: run one by one), with per-trial camera effects (noise, latency, frame rate,
  // a lens, in the lanes) and with per-trial options the lanes do not share (stop on
  // convergence or not, practical convergence); runs of 2 s, some ending early, so that trials
  // with a frame rate are drawn out of phase with the lanes' frames and wait for theirs
  // (run_in_lanes, "the frames in phase").
  std::mt19937_64 g(7);
  std::map<int, int> statuses;
  for (const OptionSet& base : option_sets()) {
    INFO("option set: " << base.name);
    std::vector<TrialSpec> trials;
    for (int i = 0; i < 14; ++i) {
      OptionSet set = base;
      set.o.t_max = 2.0;
      set.o.stop_on_convergence = i % 4 != 0;
      if (i % 5 == 3) set.o.convergence = Convergence::practical;
      if (i % 6 == 5) set.fx.pixel_noise_px = 0.05;
      if (i % 7 == 6) set.fx.latency_frames = 1;
      if (i % 4 == 2) set.fx.frame_rate_hz = 60;
      if (i % 9 == 4) set.fx.robot.time_constant_s = 0.02;        // (off the fast path)
      if (i % 9 == 7) set.fx.lens.k1 = -0.05;                     // (a lens, in the lanes)
      if (i % 3 == 1 && set.fx.v_max > 0.0) set.fx.v_max *= 0.5;  // (per trial, in the lanes)
      trials.push_back(draw_trial(g, set.o, set.fx, static_cast<std::uint64_t>(i),
                                  set.law ? set.law(i) : ControllerKind::quaternion));
    }
    std::vector<const LoopSetup*> setups;
    std::vector<RelativePose> poses;
    for (const TrialSpec& t : trials) {
      setups.push_back(&t.L);
      poses.push_back(t.pose);
    }
    std::vector<RunResult> lanes(trials.size());
    detail::simulate_lanes(setups.data(), poses.data(), lanes.data(), trials.size());
    for (std::size_t i = 0; i < trials.size(); ++i) {
      INFO("trial " << i);
      const RunResult ref = simulate(trials[i].L, trials[i].pose);
      require_same_run(lanes[i], ref);
      ++statuses[static_cast<int>(ref.status)];
    }
  }
  CHECK(statuses.size() >= 3);
}

TEST_CASE("inverse_cbrt_of: on lanes detail::inverse_cbrt's bits in every lane", "[lanes]") {
  std::mt19937_64 g(3);
  std::uniform_real_distribution<double> u(-300.0, 300.0);
  const double inf = std::numeric_limits<double>::infinity(),
               nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> xs = {1.0, -1.0,   2.0,    4.0,    8.0,
                            0.5, 1e-300, -1e300, 0.0,    -0.0,
                            inf, -inf,   nan,    5e-324, 2.2250738585072014e-308,
                            1.5, 3.0,    27.0,   -27.0,  0.125};
  for (int i = 0; i < 4000; ++i) xs.push_back((i % 2 ? -1.0 : 1.0) * std::pow(10.0, u(g) / 10.0));
  for (std::size_t i = 0; i + 4 <= xs.size(); i += 4) {
    Lane<4> x;
    for (int l = 0; l < 4; ++l) x[l] = xs[i + static_cast<std::size_t>(l)];
    const Lane<4> y = inverse_cbrt_of(x);
    Lane<2> x2 = {x[0], x[1]};
    const Lane<2> y2 = inverse_cbrt_of(x2);
    for (int l = 0; l < 4; ++l) {
      INFO("x = " << x[l]);
      CHECK(same_bits_or_nan(y[l], detail::inverse_cbrt(x[l])));
      if (l < 2) CHECK(same_bits_or_nan(y2[l], detail::inverse_cbrt(x[l])));
    }
  }
}

TEST_CASE("frame_map_lanes: local_stability's frame map, each run observe() + advance()'s bits",
          "[lanes]") {
  // The map of FrameMap (src/theory/local_stability.cpp) on runs of one setup, in lanes (K of
  // them at a time, the last batch partial), against the same schedule one run at a time: the
  // slots' poses observed at their steps, slot 0 observed and advanced over a frame. Some runs
  // stop (depth, fov, a rejected frame): the status and the observe() calls until then match.
  if (detail::loop_lanes() == 0) return;  // (VSROBUST_LANES=off: nothing runs in lanes)
  std::mt19937_64 g(11);
  std::map<int, int> statuses;
  for (int lat = 0; lat <= 3; ++lat) {
    SimulationOptions o;
    o.measurement = MeasurementMode::image;
    o.fov = lat % 2 ? FovPolicy::fail : FovPolicy::ignore;
    o.sign = SignPolicy::resolved;
    LoopEffects fx;
    fx.frame_rate_hz = 30;
    fx.latency_frames = lat;
    const LoopSetup L = draw_trial(g, o, fx).L;
    REQUIRE(lanes_pack::fast_path(L));
    const std::size_t n = 7, slots = static_cast<std::size_t>(lat) + 1;
    std::vector<Matrix3d> R(n * slots);
    std::vector<Vector3d> x(n * slots);
    std::vector<detail::MapRun> runs(n);
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = 0; j < slots; ++j) {  // near the goal, or (every third) anywhere
        std::uniform_real_distribution<double> u(-1.0, 1.0);
        const RelativePose far = draw_trial(g, o, fx).pose;
        const double angle = 0.1 * u(g);
        R[i * slots + j] = i % 3 == 2 ? far.R : so3_exp(angle * random_unit(g));
        x[i * slots + j] = i % 3 == 2 ? far.x_f : Vector3d{0.03 * u(g), 0.03 * u(g), 0.03 * u(g)};
      }
      runs[i].R = &R[i * slots];
      runs[i].x_f = &x[i * slots];
    }
    REQUIRE(detail::frame_map_lanes(L, runs.data(), n));
    const std::uint64_t P = L.frame_period_steps, f0 = static_cast<std::uint64_t>(lat);
    for (std::size_t i = 0; i < n; ++i) {
      INFO("latency " << lat << ", run " << i);
      LoopState s = initial_state(L, RelativePose{});
      std::uint64_t observes = 0;
      int status = -1;
      const auto observed = [&] {
        ++observes;
        const std::optional<Status> st = observe(L, s);
        if (st)
          status = static_cast<int>(*st);
        else if (s.rejected)
          status = static_cast<int>(Status::degenerate);
        return status < 0;
      };
      bool ok = true;
      for (int j = lat; j >= 1 && ok; --j) {
        s.R = R[i * slots + static_cast<std::size_t>(j)];
        s.x_f = x[i * slots + static_cast<std::size_t>(j)];
        s.k = (f0 - static_cast<std::uint64_t>(j)) * P;
        ok = observed();
      }
      if (ok) {
        s.R = R[i * slots];
        s.x_f = x[i * slots];
        s.k = f0 * P;
        for (std::uint64_t k = 0; k < P && ok; ++k) {
          ok = observed();
          if (ok) advance(L, s);
        }
      }
      CHECK(runs[i].status == status);
      CHECK(runs[i].observes == observes);
      if (status < 0) {
        CHECK(same_bits_or_nan(runs[i].R_out, s.R));
        CHECK(same_bits_or_nan(runs[i].x_f_out, s.x_f));
      }
      ++statuses[status];
    }
  }
  CHECK(statuses[-1] > 0);      // runs that completed the frame
  CHECK(statuses.size() >= 2);  // and runs that stopped
}
