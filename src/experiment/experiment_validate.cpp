// The rules that relate several keys of an experiment (validate) and the warnings about
// an experiment that is valid but probably not meant (experiment_warnings).
#include <algorithm>
#include <cmath>

#include "experiment/experiment_fields.hpp"
#include "loop/rendered.hpp"
#include "vsrobust/homography.hpp"

namespace vsrobust {

using nlohmann::json;

namespace decl {
// The smallest DLT conditioning (sigma_8 / sigma_1 of the normalised system) of an admissible
// scene of N > 4 points or M > 4 directions: a degenerate set has ~1e-8 (the rounding of the
// Gram matrix's eigenvalues), a checkerboard seen at the desired pose ~0.1.
constexpr double kDegenerateDlt = 1e-6;
}  // namespace decl

namespace {
using decl::as_json;
using decl::fail;
using decl::fmt;
using decl::is_default;
// The extreme values a distribution takes (an untruncated normal: mean +- 4 sd).
std::vector<double> extremes(const Distribution& d) {
  switch (d.kind) {
    case Distribution::Kind::fixed:
      return {d.value};
    case Distribution::Kind::values:
      return {*std::min_element(d.values.begin(), d.values.end()),
              *std::max_element(d.values.begin(), d.values.end())};
    case Distribution::Kind::normal:
      if (!d.truncated) return {d.mean - 4 * d.sd, d.mean + 4 * d.sd};
      [[fallthrough]];
    default:
      return {d.min, d.max};
  }
}

// Every lens a DistortionSpec can draw (at the corners of its coefficients' ranges) must be
// invertible over the image of the scene's camera: on a 17 x 17 grid of pixels (corners and
// edges included) the undistortion converges, distorts back onto the pixel and the map's
// Jacobian there is positive. Otherwise a pixel of the image has no (or no unique) preimage.
void check_lens(const DistortionSpec& d, const Scene& scene, const std::string& path) {
  if (!d.active()) return;
  constexpr int kGrid = 17;
  const Matrix3d A_inv = scene.A.inverse();
  for (double k1 : extremes(d.k1))
    for (double k2 : extremes(d.k2))
      for (double p1 : extremes(d.p1))
        for (double p2 : extremes(d.p2)) {
          const Lens lens{k1, k2, p1, p2};
          for (int i = 0; i < kGrid; ++i)
            for (int j = 0; j < kGrid; ++j) {
              const Vector3d q(scene.image_width * i / (kGrid - 1.0),
                               scene.image_height * j / (kGrid - 1.0), 1.0);
              const Vector3d u = undistort_pixel(scene.A, lens, q);
              const Vector3d n = A_inv * u;
              Eigen::Matrix2d J;
              distort_normalised(lens, n.head<2>(), &J);
              if (!u.allFinite() || !(J.determinant() > 0.0) ||
                  !((distort_pixel(scene.A, lens, u) - q).norm() < 1e-6))
                fail(path, as_json(d),
                     "the lens (k1 = " + fmt(k1) + ", k2 = " + fmt(k2) + ", p1 = " + fmt(p1) +
                         ", p2 = " + fmt(p2) + ") is not invertible over the image: the pixel (" +
                         fmt(q.x()) + ", " + fmt(q.y()) +
                         ") is the image of no point where the distortion map is one-to-one");
            }
        }
}
}  // namespace

void validate(const Experiment& e) {
  const SimulationOptions& o = e.simulation;
  check_lens(e.distortion, e.scene, "/scene/distortion");
  check_lens(e.calibration.distortion, e.scene, "/calibration/distortion");
  // The loop.
  if (o.dt > o.t_max) fail("/simulation/dt", o.dt, "must be <= t_max = " + fmt(o.t_max));
  if (o.t_max / o.dt > 1e9)
    fail("/simulation/t_max", o.t_max, "must be <= 1e9 control periods (dt = " + fmt(o.dt) + ")");
  if (o.measurement == MeasurementMode::oracle && o.pixel_quantization)
    fail("/simulation/pixel_quantization", true, "needs measurement \"image\"");
  const Distribution& noise = e.effects.pixel_noise_px;
  if (o.measurement == MeasurementMode::oracle && (noise.sampled() || noise.value > 0))
    fail("/simulation/pixel_noise_px", decl::distribution_json(noise),
         "must be 0 with measurement \"oracle\" (noise applies to the image mode only)");
  const Distribution& outlier_rate = e.effects.outliers.rate;
  if (o.measurement != MeasurementMode::image && (outlier_rate.sampled() || outlier_rate.value > 0))
    fail("/simulation/outliers/rate", decl::distribution_json(outlier_rate),
         "must be 0 unless measurement is \"image\" (gross errors are drawn on the projected "
         "pixels)");
  if (o.measurement == MeasurementMode::rendered) {
    if (!detail::rendered_available())
      fail("/simulation/measurement", "rendered",
           "needs a build with OpenCV (CMake option VSROBUST_RENDERED; libopencv-dev): this "
           "build has none");
    if (o.pixel_quantization)
      fail("/simulation/pixel_quantization", true,
           "needs measurement \"image\" (rendered frames have 8-bit grey levels: "
           "render.sensor_noise)");
    if (noise.sampled() || noise.value > 0)
      fail("/simulation/pixel_noise_px", decl::distribution_json(noise),
           "must be 0 with measurement \"rendered\" (the detector's error is the measured "
           "pixels' noise: render.sensor_noise, render.blur_px)");
    detail::BoardGrid grid;
    const std::string why = detail::board_grid(e.scene.O, grid);
    if (!why.empty()) {
      json points = json::array();
      for (const auto& x : e.scene.O) points.push_back({x.x(), x.y(), x.z()});
      fail("/scene/points", points, why + " (render.target \"checkerboard\")");
    }
    // The blob detector's threshold below the blurred blob's depth (rendered.hpp).
    const RenderOptions& ro = o.render;
    const double var = ro.blob_sigma_px * ro.blob_sigma_px + ro.blur_px * ro.blur_px;
    const double D = detail::kBlobDepth * ro.blob_sigma_px * ro.blob_sigma_px / var;
    if (!(3 * ro.sensor_noise < detail::kMaxBlobThreshold * D))
      fail("/render/sensor_noise", ro.sensor_noise,
           "must be < " + fmt(detail::kMaxBlobThreshold * D / 3) +
               " grey levels with blob_sigma_px = " + fmt(ro.blob_sigma_px) +
               " and blur_px = " + fmt(ro.blur_px) +
               ": the blob detector's threshold, 3 sensor_noise, must stay below half the "
               "blurred blob's depth 150 sb^2 / (sb^2 + blur^2) = " +
               fmt(D) + ", or isolated blobs fail its spread test (docs/rendered.md)");
    // Motion blur: the exposure lies within the hold of one command (docs/rendered.md).
    if (o.render.exposure_s > 0) {
      const Distribution& f = e.effects.frame_rate_hz;
      double f_max = f.value;  // the highest frame rate: the shortest frame period
      if (f.kind == Distribution::Kind::values)
        f_max = *std::max_element(f.values.begin(), f.values.end());
      else if (f.sampled())
        f_max = f.max;
      const std::uint64_t steps = frame_period_steps(f_max, o.dt);
      const double T = o.dt * static_cast<double>(steps);
      if (!(o.render.exposure_s <= T))
        fail("/render/exposure_s", o.render.exposure_s,
             "must be <= the frame period, " + fmt(T) + " s (" +
                 (f_max > 0 ? std::string(f.sampled() ? "the shortest, " : "") +
                                  "simulation.frame_rate_hz = " + fmt(f_max) + " at dt = " +
                                  fmt(o.dt) + " s: " + std::to_string(steps) + " control periods"
                            : "a frame every control period, dt = " + fmt(o.dt) + " s") +
                 ")");
    }
  } else if (!is_default(o.render)) {
    fail("/render", as_json(o.render), "needs measurement \"rendered\"");
  }
  if (o.convergence == Convergence::practical && !(o.steady_window_s < o.t_max))
    fail("/simulation/steady_window_s", o.steady_window_s,
         "must be < t_max = " + fmt(o.t_max) + " (practical convergence)");
  if (e.initial_pose.preset == PosePreset::paper && e.scene_preset == ScenePreset::lab)
    fail("/initial_pose/preset", "paper",
         std::string("is Section 8's initial pose for the paper's scene; with scene \"") +
             name_of(e.scene_preset) + "\" give random poses (initial_pose.model)");
  // calibration.from: its keys only with it; the true focal lengths positive; no boundary search
  // (its directions move A_tilde, not the true camera).
  const CalibrationSpec& c = e.calibration;
  if (c.mode != CalibrationMode::from) {
    if (std::any_of(c.std.begin(), c.std.end(), [](double x) { return x == x; }))
      fail("/calibration/std", decl::CalibrationStdCodec{}.write(c.std),
           "needs /calibration/from (the calibration whose uncertainty it is)");
    if (c.std_scale != 1) fail("/calibration/std_scale", c.std_scale, "needs /calibration/from");
    if (c.covariance.given())
      fail("/calibration/covariance", decl::CalibrationCovarianceCodec{}.write(c.covariance),
           "needs /calibration/from (the calibration whose uncertainty it is)");
    for (const Distribution* d :
         {&c.camera.fx, &c.camera.fy, &c.camera.cx, &c.camera.cy, &c.camera.skew})
      if (decl::given(*d))
        fail("/calibration/camera", decl::distribution_json(*d), "needs /calibration/from");
  } else {
    if (e.sampler == SamplerKind::boundary)
      fail("/sampler", "boundary",
           "is not available with /calibration/from (the boundary search moves A_tilde along "
           "directions; calibration.from draws the true camera)");
    for (const auto& [d, name] : {std::pair{&c.camera.fx, "fx"}, std::pair{&c.camera.fy, "fy"}})
      for (double x : extremes(*d))
        if (!(x > 0))
          fail(std::string("/calibration/camera/") + name, decl::distribution_json(*d),
               std::string("the true ") + name + " must stay > 0; it reaches " + fmt(x) +
                   " (a Gaussian default reaches 6 sd: calibration.std x std_scale)");
  }
  // The calibration: phi + offset in (0, 180) deg with the scene's phi.
  if (e.calibration.mode == CalibrationMode::intrinsics) {
    const double phi = rad2deg(intrinsics_of(e.scene.A).phi);
    decl::check_support(e.calibration.phi_offset_deg, "/calibration/phi_offset_deg",
                        decl::Rule{-phi, 180 - phi, true, true});
  }
  // The sampler and what only some samplers take.
  if (e.sampler != SamplerKind::boundary && !is_default(e.boundary))
    fail("/boundary", as_json(e.boundary), "needs \"sampler\": \"boundary\"");
  if (e.sampler != SamplerKind::points && !is_default(e.points))
    fail("/points", as_json(e.points), "needs \"sampler\": \"points\"");
  if (e.sampler == SamplerKind::points) {
    if (e.points.unit.empty())
      fail("/points/unit", json::array(), "must be a non-empty array of points");
    const std::size_t d = sampled_dimensions(e).size();
    for (std::size_t i = 0; i < e.points.unit.size(); ++i)
      if (e.points.unit[i].size() != d)
        fail("/points/unit/" + std::to_string(i), e.points.unit[i],
             "must have one coordinate per sampled quantity (" + std::to_string(d) + ")");
  }
  if (e.sampler == SamplerKind::boundary && e.boundary.tol >= e.boundary.max_error)
    fail("/boundary/tol", e.boundary.tol, "must be < max_error = " + fmt(e.boundary.max_error));
  if (e.stop.ci_half_width > 0 &&
      (e.sampler == SamplerKind::lhs || e.sampler == SamplerKind::grid ||
       e.sampler == SamplerKind::saltelli))
    fail("/stop", json{{"ci_half_width", e.stop.ci_half_width}},
         std::string("needs sampler \"random\" or \"sobol\" (a prefix of an ") +
             name_of(e.sampler) + " design is not a sample of it)");
  const std::vector<Dimension> dims = sampled_dimensions(e);
  if (e.sampler == SamplerKind::saltelli) {
    if (dims.empty())
      throw ConfigError(
          "/sampler = \"saltelli\": needs at least one sampled parameter (a distribution)");
    const auto per = static_cast<std::int64_t>(dims.size()) + 2;
    if (e.trials > kMaxTrials / per)
      throw ConfigError("/trials = " + std::to_string(e.trials) +
                        ": with sampler \"saltelli\" the sweep runs trials x (d + 2) = " +
                        "more than " + std::to_string(kMaxTrials) + " closed loops");
  }
  if (e.sampler == SamplerKind::grid) {
    std::int64_t cells = 1;
    bool axis = false;
    for (const Dimension& d : dims)
      if (d.distribution->kind == Distribution::Kind::values) {
        axis = true;
        const auto n = static_cast<std::int64_t>(d.distribution->values.size());
        if (cells > kMaxTrials / n)
          throw ConfigError("/sampler = \"grid\": more than " + std::to_string(kMaxTrials) +
                            " cells");
        cells *= n;
      }
    if (!axis)
      throw ConfigError("/sampler = \"grid\": needs at least one {\"values\": [...]} axis");
  }
  // The scene as seen from the desired pose: in front, inside the image, not degenerate.
  const Scene& s = e.scene;
  const Points xs = points_in_desired(s);
  for (int i = 0; i < xs.size(); ++i)
    if (!(xs[i].z() > 0))
      fail("/scene/desired_pose", "point " + std::to_string(i + 1),
           "every target point must be in front of the desired camera (z* > 0)");
  auto inside = [&](const Vector3d& p) {
    return p.x() >= 0 && p.x() <= s.image_width && p.y() >= 0 && p.y() <= s.image_height;
  };
  for (int i = 0; i < xs.size(); ++i) {
    const Vector3d p = project(s.A, xs[i]);
    if (!inside(p))
      fail("/scene/desired_pose",
           "point " + std::to_string(i + 1) + " at (" + fmt(p.x()) + ", " + fmt(p.y()) + ") px",
           "every target point must be inside the " + fmt(s.image_width) + " x " +
               fmt(s.image_height) + " px image at the desired pose (scene.image_size)");
  }
  for (int i = 0; i < s.m_v_star.size(); ++i) {
    const Vector3d p = project(s.A, s.m_v_star[i]);
    if (!inside(p))
      fail("/scene/vanishing/" + std::to_string(i),
           "at (" + fmt(p.x()) + ", " + fmt(p.y()) + ") px",
           "every vanishing point must be inside the image at the desired pose (the method "
           "measures them every "
           "frame; scene.image_size)");
  }
  if (s.regulated_point >= s.O.size())
    fail("/scene/regulated_point", s.regulated_point,
         "must be < N = " + std::to_string(s.O.size()) + " (an index, from 0, into scene.points)");
  Points m(xs.size());
  for (int i = 0; i < xs.size(); ++i) m[i] = normalise(xs[i]);
  const Directions& mv = s.m_v_star;
  if (s.O.size() == 4) {
    const std::array<Vector3d, 4> m4{m[0], m[1], m[2], m[3]};
    if (!(detail::four_point_conditioning(m4) > 1e-9))
      fail("/scene/points", decl::PointsCodec{}.write(s.O),
           "degenerate scene: three of the four points are collinear or coincide");
  } else if (!(homography_dlt_n(m, m).conditioning > decl::kDegenerateDlt)) {
    fail("/scene/points", decl::PointsCodec{}.write(s.O),
         "degenerate scene: the points lie on one line, or all but one do (the homography is not "
         "defined)");
  }
  if (mv.size() == 4) {
    const std::array<Vector3d, 4> mv4{mv[0], mv[1], mv[2], mv[3]};
    if (!(detail::four_point_conditioning(mv4) > 1e-9))
      fail("/scene/vanishing", decl::DirectionsCodec{}.write(s.m_v_star),
           "degenerate: three of the four vanishing points are collinear or coincide");
  } else if (!(homography_dlt_n(mv, mv).conditioning > decl::kDegenerateDlt)) {
    fail("/scene/vanishing", decl::DirectionsCodec{}.write(s.m_v_star),
         "degenerate: the vanishing points lie on one line, or all but one do (R_hat is not "
         "defined; directions of "
         "line families in the target plane all lie on its horizon)");
  }
  if (o.homography == HomographyMethod::minimal && s.O.size() != 4)
    fail("/simulation/homography", "minimal",
         "needs exactly 4 target points (scene.points has " + std::to_string(s.O.size()) +
             "): use \"dlt\"");
  if (o.vanishing_homography == HomographyMethod::minimal && mv.size() != 4)
    fail("/simulation/vanishing_homography", "minimal",
         "needs exactly 4 vanishing points (scene.vanishing has " + std::to_string(mv.size()) +
             "): use \"dlt\"");
  if (o.homography == HomographyMethod::ransac && s.O.size() < 5)
    fail("/simulation/homography", "ransac",
         "needs at least 5 target points (scene.points has " + std::to_string(s.O.size()) +
             "; with four every subset is the whole set): use \"minimal\"");
  if (o.vanishing_homography == HomographyMethod::ransac && mv.size() < 5)
    fail("/simulation/vanishing_homography", "ransac",
         "needs at least 5 vanishing points (scene.vanishing has " + std::to_string(mv.size()) +
             "; with four every subset is the whole set): use \"minimal\"");
}

std::vector<std::string> experiment_warnings(const Experiment& e) {
  std::vector<std::string> w;
  const Vector3d x1 = points_in_desired(e.scene)[e.scene.regulated_point];
  const double z1 = x1.z(), m1 = normalise(x1).norm();
  if (z1 > e.bounds.z1_star_max || m1 > e.bounds.m1_star_norm_max)
    w.push_back(
        "/bounds: z1_star_max = " + fmt(e.bounds.z1_star_max) +
        ", m1_star_norm_max = " + fmt(e.bounds.m1_star_norm_max) +
        " do not bound the scene (z1* = " + fmt(z1) + " m, ||m1*|| = " + fmt(m1) +
        "): cond_49 and cond_49_sum never hold with them (bounds_hold = 0); bounds that hold: "
        "z1_star_max >= " +
        fmt(z1) + ", m1_star_norm_max >= " + fmt(m1));
  return w;
}

}  // namespace vsrobust
