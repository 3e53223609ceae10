#pragma once
// The closed loop of the paper: camera kinematics under a zero-order hold, the measurement
// pipeline of docs/paper.md and the controller (38), (41); stop rules and per-run statistics.
//
// One step is observe() then advance(): observe() projects the true state into the image,
// corrupts the pixels (noise, quantization), measures R_hat and z1/z1* and computes the
// commands; advance() applies them over one control period. Neither allocates.
#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "vsrobust/controller.hpp"
#include "vsrobust/estimator.hpp"
#include "vsrobust/lens.hpp"
#include "vsrobust/names.hpp"
#include "vsrobust/robot.hpp"
#include "vsrobust/scene.hpp"

namespace vsrobust {

/// image: the projected pixels (plus the modelled noise); oracle: the true state; rendered: each
/// frame rendered at the true pose and measured by a corner and blob detector (docs/rendered.md;
/// only in a build with VSROBUST_RENDERED).
#define VSROBUST_MEASUREMENT_MODES(X) X(image) X(oracle) X(rendered)
VSROBUST_ENUM(MeasurementMode, VSROBUST_MEASUREMENT_MODES)
#define VSROBUST_SIGN_POLICIES(X) X(resolved) X(continuity)
VSROBUST_ENUM(SignPolicy, VSROBUST_SIGN_POLICIES)
#define VSROBUST_BRANCHES(X) X(plus) X(minus)
VSROBUST_ENUM(Branch, VSROBUST_BRANCHES)
#define VSROBUST_FOV_POLICIES(X) X(ignore) X(fail)
VSROBUST_ENUM(FovPolicy, VSROBUST_FOV_POLICIES)
/// The desired image (experiment key scene.desired_image): "taught" is the image the camera
/// delivers at the desired pose (teach by showing: through the true lens, then undistorted by
/// the controller's lens estimate like every frame); "model" is the pinhole projection of the
/// desired pose through the true A without any lens (a goal image rendered from a model), used
/// as it is.
#define VSROBUST_DESIRED_IMAGES(X) X(taught) X(model)
VSROBUST_ENUM(DesiredImage, VSROBUST_DESIRED_IMAGES)
/// What the loop does with a rejected frame (docs/real-loop.md, "bad frames"): keep the last
/// command, stop the camera, or end the trial (status degenerate).
#define VSROBUST_BAD_FRAME_POLICIES(X) X(hold) X(zero) X(fail)
VSROBUST_ENUM(BadFramePolicy, VSROBUST_BAD_FRAME_POLICIES)
/// What a rendered frame shows of the target (experiment key render.target): a checkerboard
/// whose inner corners are the target points.
#define VSROBUST_RENDER_TARGETS(X) X(checkerboard)
VSROBUST_ENUM(RenderTarget, VSROBUST_RENDER_TARGETS)
/// asymptotic: converged once ||q_v||, ||e|| stay below the tolerances for dwell_s (the
/// theorem's limit); practical: the loop runs to t_max and has converged when the state stays
/// inside the ball for the whole steady window (a ball, not a limit: under noise).
#define VSROBUST_CONVERGENCE_MODES(X) X(asymptotic) X(practical)
VSROBUST_ENUM(Convergence, VSROBUST_CONVERGENCE_MODES)
/// Why a frame's measurement was rejected.
/// (not_detected: measurement rendered, the detector found no target or lost a feature.)
#define VSROBUST_REJECTIONS(X) \
  X(degenerate) X(depth_ratio) X(not_similar) X(not_finite) X(not_detected)
VSROBUST_ENUM(Rejection, VSROBUST_REJECTIONS)

/// The K_omega of the axis-angle laws: "matched" runs them at K_omega / 2, the small-angle
/// gain of (38) (q_hat_v ~ theta_hat u_hat / 2), so that a comparison compares
/// parameterizations at one loop bandwidth (at A~ = I); "same" at the experiment's K_omega;
/// "matched_local" per trial at the gain whose linearised rotation loop at the goal decays as
/// fast as the quaternion law's at the trial's A~ (axis_angle_gain).
#define VSROBUST_AXIS_ANGLE_GAINS(X) X(matched) X(same) X(matched_local)
VSROBUST_ENUM(AxisAngleGain, VSROBUST_AXIS_ANGLE_GAINS)

/// The gain protocol of the laws (experiment key simulation.gain_protocol, docs/laws.md):
/// "shared" runs every law at its fixed mapping of the experiment's K_omega, K_v1, K_v2 (with
/// axis_angle_k_omega); "matched_local" scales all three of a law's gains, per trial, by the one
/// factor at which its loop linearised at the goal decays as fast as the quaternion law's on the
/// same trial (decay_rate_local; match_decay_rate in local_stability.hpp).
#define VSROBUST_GAIN_PROTOCOLS(X) X(shared) X(matched_local)
VSROBUST_ENUM(GainProtocol, VSROBUST_GAIN_PROTOCOLS)

/// Outcome of one closed loop; the codes (the order of the list) are stored in the results
/// file, with the names in the attribute `names`.
///   converged   ||q_v|| < tol_qv and ||e|| < tol_e held for dwell_s
///   timeout     t_max reached without convergence (or not converged at t_max)
///   depth       a target point with z <= depth_min_m (the paper's delta_1)
///   fov         a target point left the image (fov = fail only)
///   diverged    ||e|| > diverge_e
///   degenerate  a rejected frame with bad_frame = fail (e.g. an ill-conditioned homography)
///   numerical   NaN or Inf in the state or the commands
///   lost        more than max_rejected_frames consecutive frames were rejected
///   not_started the start could not be drawn or posed as the experiment asks (no draw that can
///               start within initial_pose.max_redraws; a pose with a feature outside the image
///               under fov = fail, or behind the camera): not simulated, in no rate's denominator
#define VSROBUST_STATUSES(X) \
  X(converged)               \
  X(timeout) X(depth) X(fov) X(diverged) X(degenerate) X(numerical) X(lost) X(not_started)
VSROBUST_ENUM(Status, VSROBUST_STATUSES)

/// The rendered camera (experiment key "render", measurement "rendered"; docs/rendered.md).
struct RenderOptions {
  RenderTarget target = RenderTarget::checkerboard;
  double sensor_noise = 0;   // standard deviation of the sensor noise, grey levels (of 255)
  double blur_px = 0;        // defocus: sigma of a Gaussian point-spread function, px
  double blob_sigma_px = 2;  // the distant features: Gaussian blobs of this sigma, px
  double exposure_s = 0;     // motion blur: the exposure ending at the frame's time, s (0: none)
};

/// The fixed options of the loop (experiment key "simulation"): the same for every trial.
struct SimulationOptions {
  double dt = 0.001;  // control period, s
  double t_max = 30;  // s
  MeasurementMode measurement = MeasurementMode::image;
  SignPolicy sign = SignPolicy::resolved;
  Branch initial_branch = Branch::plus;  // for sign = continuity
  double tol_qv = 1e-6;                  // the ball: ||q_v|| < tol_qv
  double tol_e = 1e-6;                   // and ||e|| < tol_e
  double tol_angle_deg =
      0;  // > 0: the rotation test is the true angle < tol_angle_deg instead, deg
  double tol_pixel_px =
      0;  // > 0: the translation test is max_i ||p_i - p_i*|| < tol_pixel_px instead, px
  double dwell_s = 1.0;             // asymptotic: held for this long, s
  bool stop_on_convergence = true;  // asymptotic: end the run at convergence
  Convergence convergence = Convergence::asymptotic;
  double steady_window_s = 5.0;  // practical: the ball must hold over the last steady_window_s, s
  FovPolicy fov = FovPolicy::ignore;
  double depth_min_m = 1e-3;        // delta_1 of (2), m
  double diverge_e = 1e3;           // ||e|| beyond which the loop has diverged
  double degenerate_tol = 1e-9;     // smallest admissible homography conditioning
  bool pixel_quantization = false;  // measured pixels rounded to whole pixels (after noise)
  // Bad frames: a measurement that is physically impossible is rejected.
  BadFramePolicy bad_frame = BadFramePolicy::hold;
  int max_rejected_frames = 30;  // more consecutive rejected frames: status lost
  double depth_ratio_max = 10;   // z1/z1* outside [1/depth_ratio_max, depth_ratio_max]: rejected
  double similarity_tol = 0.5;  // the similarity defect above which R_hat is no rotation's likeness
  AxisAngleGain axis_angle_k_omega = AxisAngleGain::matched;
  GainProtocol gain_protocol = GainProtocol::shared;
  // The homography estimators (image mode): from the target points (H_hat, hence z1/z1*) and
  // from the vanishing points (R_hat). Experiments default them by the counts: minimal for 4,
  // dlt above (default_homography_method).
  HomographyMethod homography = HomographyMethod::minimal;
  HomographyMethod vanishing_homography = HomographyMethod::minimal;
  RansacOptions ransac;  // homography "ransac": its threshold and iterations (simulation.ransac)
  DesiredImage desired_image = DesiredImage::taught;  // experiment key scene.desired_image
  LawOptions laws;       // the built-in laws' settings (experiment key "ibvs")
  RenderOptions render;  // experiment key render (rendered only)
};

/// Real-loop effects of one trial (sampled per trial; defaults: the paper's ideal loop).
struct LoopEffects {
  double pixel_noise_px = 0;        // Gaussian sigma on every measured pixel coordinate, px
  double frame_rate_hz = 0;         // camera frames per second; 0: a frame every control period
  int latency_frames = 0;           // the controller sees the image of this many frames ago
  double v_max = 0, omega_max = 0;  // saturation of |v_c| (m/s), |w_c| (rad/s); 0: none
  Matrix3d extrinsic_R = Matrix3d::Identity();  // camera-to-effector rotation error
  Vector3d extrinsic_t = Vector3d::Zero();      // lever-arm error, m
  Lens lens;      // the true camera's lens (scene.distortion): distort_pixel with A
  Lens lens_hat;  // the controller's estimate (calibration.distortion): undistort_pixel with
                  // A_hat on every measured pixel; zero: no correction
  Robot robot;    // the robot's velocity loop (experiment key robot): the applied twist's lag
  // The vanishing features' distance from the desired camera centre, m (scene.
  // vanishing_distance_m): infinity, exact directions; finite, landmarks with parallax.
  double vanishing_distance_m = std::numeric_limits<double>::infinity();
  // Gross pixel errors (simulation.outliers): in each frame each target and vanishing pixel is,
  // with probability outlier_rate, displaced by outlier_magnitude_px in a uniform direction.
  double outlier_rate = 0, outlier_magnitude_px = 0;
};

constexpr int kMaxLatencyFrames = 15;

/// The K_omega an axis-angle law runs at (LoopSetup::law_gains) for the experiment's k_omega:
/// same: k_omega; matched: k_omega / 2; matched_local: the K at which the law's rotation loop
/// decays at the goal as fast as (38)'s at k_omega (ControlLaw::local_decay), K = k_omega
/// local_decay_(38)(A~) / local_decay_law(A~): k_omega / (2 min Re lambda(M)) for the theta u
/// laws, k_omega / 2 for axis_angle; k_omega / 2 where the law has no local_decay or either
/// rate is <= 0 (no gain equalises them). Other laws: k_omega.
double axis_angle_gain(const ControlLaw& law, AxisAngleGain gain, double k_omega,
                       const Matrix3d& A_tilde);

/// Control periods per camera frame: round(1 / (frame_rate_hz dt)), at least 1 (1 for a
/// frame rate of 0: a frame every control period).
std::uint64_t frame_period_steps(double frame_rate_hz, double dt);

/// Where the pixel noise of a run comes from (counter-based: see random.hpp).
struct NoiseKey {
  std::uint64_t seed = 0;
  std::uint64_t trial = 0;
};

/// Everything fixed for one closed loop, computed once before the first step.
struct LoopSetup {
  Matrix3d A, A_hat, A_tilde, A_tilde_inv;
  Points x_star;        // target points in F* (N of them)
  Points O;             // the same in the target frame I (z = 0): the rendered board's plane
  Pose desired;         // F* <- I (scene.desired): x* = R2 O + x_f2
  int reg = 0;          // the regulated point (scene.regulated_point): e, z1*, m1* are its
  Directions m_v_star;  // vanishing directions in F*
  Points x_v_star;      // the vanishing landmarks in F* (vanishing_landmarks); empty: directions
  PixelSet p_star;      // desired pixels p_i* (6)
  DesiredView view;     // A_hat^-1 and the desired normalised estimates
  Vector3d m1_star;     // true m_1*
  double z1_star = 0;   // true z_1*
  Depths z_star;        // z_i* of every target point (what an image-based law is taught)
  Vector3d n_star_over_d_star = Vector3d::Zero();  // n* / d*, the plane pi in F* (11)
  double width = 0, height = 0;
  Gains gains;
  Gains law_gains;  // what the law uses: K_omega / 2 for axis-angle laws when matched
  double vp_allowance =
      0;  // (G dt)^2, G = max(K_omega, (K_v1 + K_v2) sigma_max(A~) / z1*): O(dt^2) of V'
  // The weight c of V_c the run checks: half of lyap_weight_max (conditions.hpp) for the loop's
  // A~ and law gains with the true z1*, ||m1*||; NaN where (47) fails (docs/theory.md).
  double lyap_weight = 0;
  SimulationOptions options;
  LoopEffects effects;
  bool extrinsic_exact = true;  // effects.extrinsic_R = I and extrinsic_t = 0 (set from effects)
  bool robot_exact = true;      // effects.robot.ideal(): the command is applied as it is
  ControllerKind controller = ControllerKind::quaternion;
  const ControlLaw* law = nullptr;
  NoiseKey noise;
  std::uint64_t frame_period_steps = 1;  // round(1 / (frame_rate_hz dt)), at least 1
  // Thresholds derived from the options once (make_loop_setup), for the same tests without a
  // division or a square root per step: ||e|| <= diverge_e exactly when ||e||^2 <= diverge_e2,
  // and 1 / depth_ratio_max.
  double diverge_e2 = 0;
  double depth_ratio_min = 0;
};

/// The smallest x with std::sqrt(x) >= b. As the correctly rounded square root is monotonic,
/// for every s >= 0 or NaN, std::sqrt(s) < b exactly when s < sqrt_threshold(b): the loop's
/// tests on norms (||q_v|| < tol_qv, ||e|| <= diverge_e, ...) are made on squared norms, the
/// same decisions without a square root.
double sqrt_threshold(double b);

/// The largest x with std::sqrt(x) <= b (+inf for b = +inf): for every s >= 0 or NaN,
/// std::sqrt(s) <= b exactly when s <= sqrt_at_most(b).
double sqrt_at_most(double b);

/// The true rotation angle of a unit quaternion from ||q_v||^2 = qv2 (q0 >= 0, (25)), in
/// degrees, as the loop's ball and steady window compute it: rad2deg(2 asin(min(1, sqrt(qv2)))),
/// msun's asin.
double true_angle_deg(double qv2);

/// Where the test true_angle_deg(qv2) < tol_deg is decided without the asin: below `below` it
/// holds, above `above` it fails, in between (a window of relative width ~1e-11 about
/// sin^2(tol_deg pi / 360)) the angle decides. For tol_deg in (0, kAngleBracketMaxDeg]
/// (the derivation beside its definition, src/loop/simulator.cpp); elsewhere below = 0 and above =
/// +inf: the angle decides every s >= 0 (a NaN, neither, too).
struct AngleBracket {
  double below, above;
};
constexpr double kAngleBracketMaxDeg = 80;
AngleBracket true_angle_bracket(double tol_deg);
/// true_angle_deg(qv2) < tol_deg, decided by b = true_angle_bracket(tol_deg) where it can be
/// (the ball's rotation test under simulation.tol_angle_deg).
bool true_angle_below(const AngleBracket& b, double qv2, double tol_deg);

/// What one camera frame gave the controller (image mode: pixels; oracle: the state).
struct Snapshot {
  PixelSet p, p_v;
  bool at_infinity = false;  // a vanishing point at infinity: nothing to measure
  bool detected = true;      // measurement rendered: the detector found every feature
  Matrix3d R = Matrix3d::Identity();
  Vector3d x1 = Vector3d::Zero();
};
constexpr std::size_t kFrameRing = kMaxLatencyFrames + 1;

/// The loop measures with A_hat (calibrated_quaternion: the caller passes the true A) and
/// applies `law`'s rotation command.
LoopSetup make_loop_setup(const Scene& scene, const Matrix3d& A_hat, const Gains& gains,
                          const SimulationOptions& options, const LoopEffects& effects = {},
                          ControllerKind law = ControllerKind::quaternion, NoiseKey noise = {});

/// The evolving state and what was observed at the current step (before its control acts).
struct LoopState {
  // state
  Matrix3d R = Matrix3d::Identity();  // F* -> F
  Vector3d x_f = Vector3d::Zero();
  std::uint64_t k = 0;                     // step index, t = k dt
  Vector3d u_prev = Vector3d::Zero();      // last resolvable applied u_hat (continuity)
  Vector4d q_cont = Vector4d(1, 0, 0, 0);  // true quaternion kept continuous in time
  // The twist the robot applies at step k (effects.robot: it lags the command; at rest at the
  // start), in the controller's frame like the command; unused when the robot is exact.
  Vector3d v_applied = Vector3d::Zero(), omega_applied = Vector3d::Zero();
  std::uint64_t accel_limited_steps = 0;  // periods over which an acceleration limit bound
  // observed at step k
  Vector4d q = Vector4d(1, 0, 0, 0);                        // true quaternion, q0 >= 0 (25)
  Vector4d q_hat = Vector4d(1, 0, 0, 0);                    // [q_hat0, q_hat_v] as applied
  Vector3d e = Vector3d::Zero();                            // (23), i = 1
  Vector3d v = Vector3d::Zero(), omega = Vector3d::Zero();  // commands (41), (38)
  FixedVector<Eigen::Vector2d, kMaxPoints> pixels;          // true target pixels (N)
  // The camera's target pixels of the frame taken at step measured_step (image mode): through
  // the true lens, the noise and the rounding, before the controller's undistortion with its
  // lens estimate; measured_step = k: a frame was taken at this step (none between frames, at
  // a stop before the image, in oracle mode).
  FixedVector<Eigen::Vector2d, kMaxPoints> pixels_measured;
  std::uint64_t measured_step = std::numeric_limits<std::uint64_t>::max();
  bool targets_outside = false;    // a true target pixel is outside the image
  bool vanishing_outside = false;  // a true vanishing point is outside the image (or at infinity)
  double V = 0;                    // (50), or Remark 1's form on the minus branch
  double Vp = 0;                   // V' (the proof's (51)), the same branch
  int branch = 1;                  // +1: applied q_hat_v = +gamma A~ q_v (45); -1: the minus branch
  double sign_strength = 0;        // how well the branch is resolved at this step
  std::optional<Rejection> rejected;  // this step's frame was rejected (bad_frame hold or zero)
  std::uint64_t frames_rejected = 0;  // frames rejected so far
  int rejected_run = 0, max_rejected_run = 0;  // consecutive rejected frames: now, and the longest
  std::uint64_t outliers = 0;  // pixels displaced by gross errors so far (effects.outlier_rate)
  // A law that reports its homography decomposition (LawTrace): the frames it did, the frames
  // whose solution was not the previous one's continuation (decomposition_switched), and the
  // normal of the last frame's selected solution (0: none yet, or normals not resolved).
  std::uint64_t decomposed_frames = 0, decomposition_switches = 0;
  Vector3d n_selected = Vector3d::Zero();
  std::array<Snapshot, kFrameRing> frames;  // the last frames, for latency (latency_frames > 0)
  // measurement rendered: the detector's last detections (its seeds at the next frame)
  PixelSet detected_p, detected_p_v;
  bool tracking = false;  // the last frame's detection succeeded (else: search the whole frame)
  // advance's exponential exp(-xi^ dt) = (S, t) of the camera's twist xi = (v, w) over dt,
  // kept while a camera slower than the loop holds the command (an exact robot; computed again
  // when any of v, w, dt has other bits: docs/performance.md, "The held twist's exponential")
  struct HeldExponential {
    double S[3][3] = {}, t[3] = {}, v[3] = {}, w[3] = {}, dt = 0;
    bool valid = false;
  } held;
};

/// Observe the state, measure, compute the commands. Returns the terminal status when the
/// step cannot be completed (depth, fov, diverged, degenerate, numerical), nothing while the
/// loop runs. Does not move the camera. No heap allocation.
std::optional<Status> observe(const LoopSetup& setup, LoopState& s);
/// Apply the commands of the last observe over one period (exact SE(3) update). With the robot's
/// velocity loop (effects.robot not ideal) the applied twist follows the held command by
/// lag_period() (robot.hpp: exact for the first-order lag and its acceleration limit under the
/// zero-order hold), and the pose advances by the exact SE(3) update of its mean over the period
/// (exact where the twist keeps its direction over the period, second order in dt otherwise).
void advance(const LoopSetup& setup, LoopState& s);

/// The true pixels at a relative pose as observe() takes them (6): p_i = A x_i of the target
/// points and p_vi ~ A R m_vi* of the vanishing directions (A (R x_vi* + x_f) of landmarks at a
/// finite distance), through the true lens (effects.lens). Returns whether a vanishing point is
/// at infinity in the image (then p_v is not through the lens, nor measurable).
bool true_pixels(const LoopSetup& L, const RelativePose& pose, PixelSet& p, PixelSet& p_v);

/// The noise-free frame at a pose as the controller measures it: true_pixels, undistorted with
/// the lens estimate, then R_hat and z1/z1* (measure_image). Nothing when a vanishing point is
/// at infinity in the image.
std::optional<Measurement> exact_frame(const LoopSetup& L, const RelativePose& pose);

/// Initialise the state at a relative pose.
LoopState initial_state(const LoopSetup& setup, const RelativePose& pose);

// The pieces of a step, each on its own so that it can be tested at a hand-made state.

/// V_c = ||q_v||^2 + (1 - q0)^2 + (c/2) ||e||^2, the weighted function of Theorem 1 under (47)
/// alone (docs/theory.md), on a quaternion q kept continuous in time; on the minus branch
/// Remark 1's (1 + q0)^2, whose minimum is q0 = -1, the same rotation reached the long way
/// round. c = 2 is V of (50), c = 1 is V' (what (51) differentiates).
double lyapunov_Vc(const Vector4d& q, const Vector3d& e, Branch branch, double c);

/// V of (50), V = ||q_v||^2 + (1 - q0)^2 + ||e||^2 (Remark 1's on the minus branch): V_c, c = 2.
inline double lyapunov_V(const Vector4d& q, const Vector3d& e, Branch branch) {
  return lyapunov_Vc(q, e, branch, 2.0);
}

/// Pixel corruption of one frame: Gaussian noise of sigma px on every coordinate of the N
/// target and M vanishing pixels, drawn from (noise key, step), then rounding to whole pixels
/// if asked. With sigma = 0 and no quantization the pixels are left as they are. Draw j (four
/// normals) covers target pixels 2j, 2j + 1 for j < ceil(N/2), then vanishing pixels alike;
/// its counter is step D + j with D = ceil(N/2) + ceil(M/2) (for the paper's 4 + 4: 4 step + j,
/// as before N was a parameter).
/// Gross errors of one frame (simulation.outliers): each of the N target and M vanishing pixels
/// is, with probability rate, displaced by magnitude_px in a uniform direction. Pixel i (the
/// targets first, then the vanishing points) draws one uniform4 of (noise key, Stream::
/// kOutliers, counter step (N + M) + i): u0 < rate makes it an outlier, 2 pi u1 its direction.
/// Returns the number displaced; rate = 0 leaves the pixels as they are and draws nothing.
int add_outliers(PixelSet& p, PixelSet& p_v, double rate, double magnitude_px,
                 const NoiseKey& noise, std::uint64_t step);

void corrupt_pixels(PixelSet& p, PixelSet& p_v, double sigma_px, bool quantize,
                    const NoiseKey& noise, std::uint64_t step);

/// The branch of u_hat the controller applies (docs/paper.md): `resolved` takes u_+ every step;
/// `continuity` takes the initial branch at t = 0, then keeps u_hat continuous against the
/// last u_hat whose sign was resolvable (u_prev, updated here).
Vector3d choose_axis(const QuaternionEstimate& qh, SignPolicy policy, Branch initial_branch,
                     bool first_step, Vector3d& u_prev);

/// V' = ||q_v||^2 + (1 - q0)^2 + (1/2) ||e||^2 (Remark 1: (1 + q0)^2 on the minus branch): the
/// function whose derivative the proof of Theorem 1 computes in (51) (a factor 1/2 on the e
/// term against V of (50)): V_c, c = 1.
inline double lyapunov_Vp(const Vector4d& q, const Vector3d& e, Branch branch) {
  return lyapunov_Vc(q, e, branch, 1.0);
}

/// The twist of a law at a frame: the law's twist, or omega_c (the law's, or (38)) and v_c (the
/// law's, or (41)).
Twist control_commands(const ControlLaw& law, const ControlInput& in);

/// The checks of one measured frame (docs/real-loop.md, bad frames): a degenerate homography
/// (conditioning below degenerate_tol), non-finite values, a depth ratio z1/z1* outside
/// [1/depth_ratio_max, depth_ratio_max] (z1/z1* <= 0 is a target behind the camera), and an
/// R_hat whose similarity defect |c2(R_hat) - tr R_hat| exceeds similarity_tol (no rotation
/// is similar to it). Returns why the frame is rejected, or nothing.
std::optional<Rejection> check_frame(const Measurement& m, const SimulationOptions& o);

/// Saturation by uniform scaling of the twist (direction kept): |v| <= v_max, |w| <= omega_max
/// (0: no limit).
void saturate_twist(Vector3d& v, Vector3d& omega, double v_max, double omega_max);

struct Trajectory {
  std::vector<double> t;
  std::vector<Vector4d> q, q_hat;
  std::vector<Vector3d> e, v, omega;
  std::vector<std::vector<Eigen::Vector2d>> pixels;  // each row: the N target pixels
  // each row: the N pixels the camera delivered at t (LoopState::pixels_measured), or none
  // where no frame was taken at that step
  std::vector<std::vector<Eigen::Vector2d>> pixels_measured;
  std::vector<double> V;
  void clear();
  std::size_t size() const { return t.size(); }
};

/// The decay rate of V: the least-squares slope of -ln V over the last quarter of the run,
/// in constant memory. Samples are kept in a buffer of kCapacity; when it is full every other
/// sample is dropped and the stride doubles, so runs of up to kCapacity steps are fitted on
/// every sample and longer ones on every stride-th (the fit then moves by the subsampling).
class DecayFit {
 public:
  static constexpr std::size_t kCapacity = std::size_t{1} << 16;
  /// Ready for a run of about `expected_samples` (reserves at most kCapacity, once).
  void start(std::uint64_t expected_samples);
  /// One sample of V per step, in order. The logarithm, ln max(V, 1e-300), is taken in fit()
  /// and only of the samples it reads (the last quarter): a log per step was a tenth of the
  /// bookkeeping's cost.
  void add(double V);
  struct Fit {
    double rate;     // -slope of ln V over the last quarter of the samples added, 1/s (NaN
                     // with fewer than two)
    double scatter;  // the RMS deviation of ln V from that line over the same samples (in
                     // e-folds of V; NaN where the slope is): how far V scatters about it
  };
  /// The least-squares line of ln V over the last quarter: one pass for the sums (and the
  /// logarithms, taken once), one for the residuals.
  Fit fit(double dt) const;

 private:
  struct Sums {  // the least-squares sums over the last quarter's samples j0 ...
    std::size_t j0 = 0;
    double n = 0, st = 0, sy = 0, stt = 0, sty = 0;
    bool fitted = false;  // at least two samples
  };
  Sums sums(double dt, std::vector<double>& y) const;  // y: the samples' ln V
  double time_of(std::size_t j, double dt) const;
  std::vector<double> y_;  // V at indices 0, stride, 2 stride, ... (reserved once)
  std::uint64_t n_ = 0;    // samples added
  std::uint64_t stride_ = 1;
};

/// The steady-state statistics of a practical run over its steady window (the last
/// steady_window_s before t_max), from one sample per camera frame, in bounded memory. RMS,
/// bias and frac_inside are exact; the p95 are exact over windows of up to kCapacity frames
/// and taken over every stride-th frame of a longer one (the stride doubles as it fills).
struct SteadyStats {
  double angle_deg_rms = NaN(), angle_deg_p95 = NaN();  // true rotation error angle, deg
  double e_rms = NaN(), e_p95 = NaN();                  // ||e||
  double e_bias = NaN();                                // ||mean e||
  double pixel_rms = NaN();        // RMS over frames and target points of ||p_i - p_i*||, px
  double position_mm_p95 = NaN();  // camera position error ||x_f|| (the centre of F in F*), mm
  double frac_inside = NaN();      // fraction of the window's frames inside the ball
  static constexpr double NaN() { return std::numeric_limits<double>::quiet_NaN(); }
};
class SteadyWindow {
 public:
  static constexpr std::size_t kCapacity = std::size_t{1} << 16;
  /// Ready for about `expected_frames` samples (reserves at most kCapacity, once).
  void start(std::uint64_t expected_frames);
  /// One frame: the true rotation angle (deg), e, the mean squared pixel error (px^2), the
  /// camera position error (mm), and whether the state is inside the ball.
  void add(double angle_deg, const Vector3d& e, double pixel_err2_mean, double position_mm,
           bool inside);
  SteadyStats stats() const;

 private:
  struct Sample {
    double angle_deg, e_norm, pixel_err2, position_mm;
  };
  std::vector<Sample> samples_;        // every stride-th frame, for the p95 (reserved once)
  Vector3d e_sum_ = Vector3d::Zero();  // over every frame: the bias and the RMS are exact
  double angle2_sum_ = 0, e2_sum_ = 0, pixel2_sum_ = 0;
  std::uint64_t n_ = 0, inside_ = 0, stride_ = 1;
};

/// Path metrics of one run (docs/path-metrics.md): how the loop got where it went, after Gans,
/// Hutchinson and Corke (IJRR 2003), measured on the true state at every control step. c is the
/// camera centre in F*, c = -R' x_f (c* = 0); the straight line is the segment from c(0) to c*.
struct PathStats {
  double feature_excursion_px =
      NaN();                     // max over steps and target points of ||p_i - image centre||, px
  bool fov_exit = false;         // a target point left the image
  double t_fov_exit = NaN();     // first time a target point was outside the image, s (NaN: never)
  bool vp_exit = false;          // a vanishing point left the image (or went to infinity)
  double path_length_m = NaN();  // sum of ||c(k+1) - c(k)||, m
  double path_ratio =
      NaN();  // path_length_m / ||c(0)|| (NaN when the start is at the goal position)
  double line_excursion_m = NaN();  // max distance of c from the segment [c(0), c*], m
  double retreat_m =
      NaN();  // max depth of the target centre beyond max(start depth, goal depth), >= 0, m
  double rotation_travelled_deg =
      NaN();  // sum of the geodesic angles between consecutive orientations, deg
  double rotation_ratio =
      NaN();                  // rotation_travelled_deg / initial rotation angle (NaN at angle 0)
  double peak_v = NaN();      // max ||v_c||, m/s
  double peak_omega = NaN();  // max ||w_c||, rad/s
  static constexpr double NaN() { return std::numeric_limits<double>::quiet_NaN(); }
};

namespace detail {
/// PathMetrics' state over a number type T: double for one trial, a vector of K doubles for K
/// trials side by side in the sweep's SIMD lanes. src/loop/path_kernel.hpp adds a sample to
/// either (one source, one written order of the operations). Every member is a T (the flags 0
/// or 1), so one lane of it is its entries in order.
template <class T>
struct PathAccumulator {
  T o_star[3], centre[2], goal_depth;  // set by start(): the target centre, the image centre
  T started;                           // 1 once a sample was added
  T c0[3], c_prev[3], q0[4], q_prev[4];
  T start_depth, max_depth, length, rotation;
  T line2, excursion2, v2, omega2;  // maxima of squared norms
  T fov_exit, t_fov_exit, vp_exit;
};

/// RunRecorder's numbers of a step over a number type T, like PathAccumulator (one source,
/// src/loop/path_kernel.hpp's record_add_of, for one trial and for the sweep's lanes): the
/// pixel errors, ||q_v||^2, ||e||^2, V' and V_c, and their increases from step to step. Every
/// member is a T.
template <class T>
struct RecorderNumbers {
  T lyap_weight, lyap_floor;  // set by RunRecorder: c of V_c (not finite: (47) fails), the floor
  T lyap_minus;               // 1: V' and V_c on the minus branch (read at step 0), else 0
  T prev_V, prev_Vp, prev_Vc;
  T max_V_increase, max_Vp_increase, max_Vc_increase;
  T max_pixel2;  // the largest squared pixel error so far
  // this step's: ||q_v||^2, ||e||^2, the largest squared pixel error and the mean one
  T qv2, e2, pixel_max2, pixel_err2;
};
}  // namespace detail

/// Accumulates PathStats sample by sample in constant memory (no allocation): one sample per
/// control step, the state before that step's command acts, with the command.
class PathMetrics {
 public:
  /// target_centre_star: the centre of the target points in F* (its depth along the current
  /// optical axis is the depth of retreat_m); image_centre: (width / 2, height / 2), px.
  void start(const Vector3d& target_centre_star, const Eigen::Vector2d& image_centre);
  /// One sample: the pose (R, x_f), its quaternion q (any sign), the true target pixels,
  /// whether a target / vanishing point is outside the image, and the twist commanded.
  void add(double t, const Matrix3d& R, const Vector3d& x_f, const Vector4d& q,
           const FixedVector<Eigen::Vector2d, kMaxPoints>& pixels, bool targets_outside,
           bool vanishing_outside, const Vector3d& v, const Vector3d& omega);
  PathStats stats() const;
  /// The state itself, for a driver that adds the samples of many trials at once (the sweep's
  /// lanes: src/loop/simulate_lanes.cpp).
  detail::PathAccumulator<double>& accumulator() { return a_; }

 private:
  detail::PathAccumulator<double> a_{};
};

/// A timeout is still converging when V falls by more than this many e-folds over a time as long
/// as the run: decay_rate * t_end > kStillDecayingFolds, i.e. V's e-folding time 1 / decay_rate
/// is shorter than the horizon t_max (= t_end of a timeout), and over the run's last quarter,
/// where decay_rate is measured, V fell by more than a factor e^(1/4) = 1.28. Relative to the
/// horizon, not an absolute rate: a slow loop of a long run is slow, not stuck
/// (docs/theory.md, "Censored settling times"). At t_max = 10 s the threshold is 0.1/s.
constexpr double kStillDecayingFolds = 1.0;
/// The decay rate (1/s) above which a timeout at t_end is still decaying.
inline double still_decaying_rate(double t_end) { return kStillDecayingFolds / t_end; }
/// Under a noisy measurement a decay is visible when V's fall over the fitted window,
/// decay_rate * t_end / 4 e-folds (the last quarter of the run), exceeds this many times
/// decay_scatter, the RMS deviation of ln V about the fitted line (equivalently: the line's
/// R^2 > 1/4). A loop at its noise floor scatters ln V by ~1.3 e-folds with a fitted fall
/// below 1 (noise-sweep.json); a noise-free decay scatters by rounding, or by its own ringing,
/// which is why the test applies to noisy measurements only (has_noise_floor): docs/theory.md,
/// "Still decaying, relative to the horizon".
constexpr double kVisibleDecay = 2.0;
struct LoopSetup;
/// Whether the loop's measurement has a noise floor V settles on: pixel noise, quantization, or
/// rendered frames (their sensor noise and detector).
bool has_noise_floor(const LoopSetup& L);
/// Right-censored: the run timed out at t_end while V still decays (decay_rate >
/// still_decaying_rate(t_end)), slow rather than stuck (the finite horizon t_max), and, where
/// decay_scatter is given (not NaN: a noisy measurement), visibly above that scatter
/// (kVisibleDecay). The one home of the rule: the `censored` column, which every summary reads
/// (a file from before the column: the rule on decay_rate alone).
inline bool is_censored(Status status, double decay_rate, double t_end, double decay_scatter) {
  return status == Status::timeout && decay_rate * t_end > kStillDecayingFolds &&
         !(decay_rate * t_end / 4 <= kVisibleDecay * decay_scatter);
}

/// The relative increases of a Lyapunov function below which steps are not checked: a step
/// counts only where V(k) exceeds kLyapunovFloorFactor (eps / allowance)^2, i.e. where one
/// ulp-sized perturbation of the state (an absolute error ~eps in q and e, which moves V by
/// ~2 eps sqrt(V)) is below allowance / kLyapunovFloorFactor^(1/2) relative to V
/// (docs/theory.md, "Checking V_c along the runs").
constexpr double kLyapunovFloorFactor = 1e6;
/// The band of t_settle_2pct: 2 % of the initial ||q_v|| and ||e|| (the textbook's settling).
constexpr double kSettleBand = 0.02;

struct RunResult {
  Status status = Status::timeout;
  bool converged = false;
  double t_conv = 0;  // NaN if never converged
  double final_qv_norm = 0, final_e_norm = 0;
  double max_qv_after_conv = 0;  // largest ||q_v|| after first convergence (NaN if never)
  int sign_flips = 0;            // changes of the applied branch (45) vs Remark 1
  double max_V_increase = 0;     // largest V(k+1) - V(k)
  double max_Vp_increase = 0;    // largest (V'(k+1) - V'(k)) / V'(k) above the floor
  double Vp_increase_ratio = 0;  // max_Vp_increase / (G dt)^2: above 1, beyond O(dt^2)
  double max_Vc_increase = 0;    // the same for V_c, c = lyap_weight (NaN where (47) fails)
  double Vc_increase_ratio = 0;  // max_Vc_increase / (G dt)^2 (NaN where (47) fails)
  bool censored = false;         // is_censored(status, decay_rate, t_end, decay_scatter)
  double decay_rate = 0;         // slope of -ln V over the last quarter of the run, 1/s
  double decay_scatter = 0;      // RMS of ln V about that line (DecayFit::scatter)
  double max_pixel_error = 0;    // largest ||p_i - p_i*||, px
  double t_end = 0;              // time at which the run stopped, s
  std::uint64_t steps = 0;
  std::uint64_t frames_rejected = 0;  // frames whose measurement was rejected
  int max_rejected_run = 0;           // the longest run of consecutive rejected frames
  std::uint64_t outliers = 0;         // pixels displaced by gross errors (simulation.outliers)
  // Frames at which the law's homography decomposition took another solution than the previous
  // frame's continuation (LoopState::decomposition_switches); NaN where the law reported none.
  double decomposition_switches = std::numeric_limits<double>::quiet_NaN();
  double t_settle = std::numeric_limits<double>::quiet_NaN();  // practical: the state stays in the
                                                               // ball from here to t_max
  // The last exit from the 2 % band, ||q_v|| <= 0.02 ||q_v(0)|| and ||e|| <= 0.02 ||e(0)|| (a
  // norm that starts at 0 is not tested); NaN if the run does not end inside it.
  double t_settle_2pct = std::numeric_limits<double>::quiet_NaN();
  SteadyStats steady;  // practical: over the steady window
  PathStats path;      // path metrics (docs/path-metrics.md)
};

/// Run one closed loop from `pose`. When `trajectory` is given, records every
/// `record_every` steps and the final state.
RunResult simulate(const LoopSetup& setup, const RelativePose& pose,
                   Trajectory* trajectory = nullptr, int record_every = 10);

/// The bookkeeping of one run, a step at a time, for a driver that steps the loop itself:
/// simulate() is
///
///     LoopState s = initial_state(setup, pose);
///     RunRecorder run(setup, trajectory, record_every);
///     while (run.after_observe(s, observe(setup, s))) advance(setup, s);
///     return run.finish(s);
///
/// after_observe() reads the state observe() left (its step s.k) and returns false when the
/// run ends there (a status, convergence with stop_on_convergence, or t_max); finish() gives
/// the result from the state of that last step. The setup must outlive the recorder.
class RunRecorder {
 public:
  RunRecorder(const LoopSetup& setup, Trajectory* trajectory = nullptr, int record_every = 10);
  bool after_observe(const LoopState& s, std::optional<Status> stop);
  RunResult finish(const LoopState& s);
  /// For a driver that takes the path metrics' samples itself (the sweep's lanes,
  /// src/loop/simulate_lanes.cpp): after_observe() no longer adds them, and the driver keeps
  /// the returned metrics current until finish() reads them.
  PathMetrics& take_path_metrics() {
    path_outside_ = true;
    return path_;
  }
  /// For a driver that computes the step's numbers itself (the sweep's lanes, with
  /// path_kernel.hpp's record_add_of): after_observe() no longer computes them but reads this
  /// step's (qv2, e2, pixel_max2, pixel_err2), and finish() the rest; the driver keeps them
  /// current. Of the state, after_observe() then reads only k, V, e, x_f, sign_strength, branch,
  /// frames_rejected, max_rejected_run, decomposed_frames and decomposition_switches (outliers: a
  /// driver without gross errors), and finish() none (no trajectory).
  detail::RecorderNumbers<double>& take_numbers() {
    numbers_outside_ = true;
    return n_;
  }

 private:
  const LoopSetup& L_;
  const SimulationOptions& o_;
  bool practical_;
  bool noise_floor_;  // has_noise_floor(L): censored asks for a decay visible above the scatter
  Trajectory* trajectory_;
  RunResult r_;
  std::uint64_t n_steps_ = 0, dwell_steps_ = 0, every_ = 1, window_start_ = 0;
  PathMetrics path_;
  DecayFit decay_;
  SteadyWindow window_;
  std::int64_t last_outside_ = -1;  // the last step outside the ball
  // The step's numbers (path_kernel.hpp); lyap_minus: the branch of V', V_c, the applied one,
  // read at the first step; lyap_floor: V(k) below it, the step's increase is not checked.
  detail::RecorderNumbers<double> n_{};
  // The 2 % band (squared bounds; a negative bound: that norm is not tested) and the last step
  // outside it.
  double qv2_band_ = -1, e2_band_ = -1;
  std::int64_t last_outside_band_ = -1;
  bool inside_band_ = false;
  int branch_prev_ = 0;
  std::int64_t streak_start_ = -1, first_conv_ = -1;
  double qv2_tol_ = 0, e2_tol_ = 0, pixel2_tol_ = 0;
  AngleBracket angle_{0, 0};  // true_angle_bracket(tol_angle_deg)
  double streak_max_qv2_ = 0, max_qv2_after_conv_ = std::numeric_limits<double>::quiet_NaN();
  bool measured_ = false;  // a step reached the bookkeeping (else the final norms stay 0)
  bool recorded_last_ = false;
  bool path_outside_ = false;     // take_path_metrics()
  bool numbers_outside_ = false;  // take_numbers()
};

}  // namespace vsrobust
