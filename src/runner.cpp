#include "vsrobust/runner.hpp"

#include "vsrobust/boundary.hpp"
#include "vsrobust/summary.hpp"

#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

namespace vsrobust {

std::atomic<bool> g_stop_requested{false};

TrialRow condition_row(const Experiment& e, const TrialParams& p) {
  TrialRow row;
  row.trial = p.trial;
  row.k_omega = p.gains.k_omega;
  row.k_v1 = p.gains.k_v1;
  row.k_v2 = p.gains.k_v2;
  row.alpha_scale = p.alpha_scale;
  row.beta_scale = p.beta_scale;
  row.phi_offset_deg = p.phi_offset_deg;
  row.u0_offset_px = p.u0_offset_px;
  row.v0_offset_px = p.v0_offset_px;
  row.init_angle_deg = p.init_angle_deg;
  row.init_translation_m = p.init_translation_m;
  row.init_redraws = p.init_redraws;
  row.frame_rate_hz = p.frame_rate_hz;
  row.latency_frames = p.latency_frames;
  row.pixel_quantization = e.simulation.pixel_quantization;
  row.v_max = p.v_max;
  row.omega_max = p.omega_max;
  row.extrinsic_rotation_deg = p.extrinsic_rotation_deg;
  row.extrinsic_lever_arm_m = p.extrinsic_lever_arm_m;
  const Matrix3d A_tilde = calibration_error(p.A_hat, e.scene.A);  // (10)
  row.at11 = A_tilde(0, 0);
  row.at12 = A_tilde(0, 1);
  row.at13 = A_tilde(0, 2);
  row.at22 = A_tilde(1, 1);
  row.at23 = A_tilde(1, 2);
  const Vector3d x1_star = points_in_desired(e.scene)[0];
  row.z1_star = x1_star.z();
  row.m1_star_norm = normalise(x1_star).norm();
  const ConditionReport c = check_conditions(A_tilde, p.gains, e.bounds, row.z1_star, row.m1_star_norm);
  row.lambda0 = c.lambda0;
  row.lambda1 = c.lambda1;
  row.eig_min_AtA = c.eig_min_AtA;
  row.eig_max_AtA = c.eig_max_AtA;
  row.kv1_bound = c.kv1_bound;
  row.kv2_bound = c.kv2_bound;
  row.kv1_bound_true = c.kv1_bound_true;
  row.kv2_bound_true = c.kv2_bound_true;
  row.cond_47 = c.cond_47;
  row.cond_49 = c.cond_49;
  row.cond_49_true = c.cond_49_true;
  row.bounds_hold = c.bounds_hold;
  row.dt_gain = e.simulation.dt * (p.gains.k_v1 + p.gains.k_v2) * std::sqrt(c.eig_max_AtA) / row.z1_star;
  return row;
}

TrialRow run_trial(const Experiment& e, const TrialSampler& sampler, std::int64_t k,
                   Trajectory* trajectory, ControllerKind controller) {
  if (e.sampler == SamplerKind::boundary) return run_boundary_trial(e, sampler, k, controller);
  return simulate_trial(e, sampler.sample(k), k, controller, trajectory);
}

TrialRow simulate_trial(const Experiment& e, const TrialParams& p, std::int64_t k, ControllerKind controller,
                        Trajectory* trajectory) {
  TrialRow row = condition_row(e, p);
  row.controller = static_cast<int>(controller);
  SimulationOptions options = e.simulation;
  options.controller = controller;
  options.frame_rate_hz = p.frame_rate_hz;
  options.latency_frames = p.latency_frames;
  options.v_max = p.v_max;
  options.omega_max = p.omega_max;
  options.extrinsic_R = p.extrinsic_R;
  options.extrinsic_t = p.extrinsic_t;
  const LoopSetup L = make_loop_setup(e.scene, p.A_hat, p.gains, options,
                                      NoiseKey{e.seed, static_cast<std::uint64_t>(k)});
  if (!p.pose_visible) {  // no visible initial pose within max_redraws: a status, not a run
    constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
    row.status = static_cast<int>(Status::fov);
    row.converged = false;
    row.t_conv = row.final_qv_norm = row.final_e_norm = row.max_qv_after_conv = kNaN;
    row.decay_rate = row.max_pixel_error = kNaN;
    return row;
  }
  const RunResult r = simulate(L, p.pose, trajectory, e.record.every);
  row.status = static_cast<int>(r.status);
  row.converged = r.converged;
  row.t_conv = r.t_conv;
  row.final_qv_norm = r.final_qv_norm;
  row.final_e_norm = r.final_e_norm;
  row.max_qv_after_conv = r.max_qv_after_conv;
  row.sign_flips = r.sign_flips;
  row.max_V_increase = r.max_V_increase;
  row.decay_rate = r.decay_rate;
  row.max_pixel_error = r.max_pixel_error;
  row.t_end = r.t_end;
  return row;
}

void check_initial_poses(const Experiment& e, const TrialSampler& sampler) {
  if (e.initial_pose.paper) {
    const RelativePose pose = relative_pose(paper_initial_camera(), e.scene.desired);
    if (!all_features_visible(e.scene, pose, e.simulation.depth_min_m) && e.simulation.fov == FovPolicy::fail)
      throw ConfigError("/initial_pose = \"paper\": a feature is outside the image at the initial pose (fov = \"fail\")");
    return;
  }
  const std::int64_t n = std::min<std::int64_t>(sampler.trials(), 8);
  for (std::int64_t k = 0; k < n; ++k) {
    const TrialParams p = sampler.sample(k);
    if (!p.pose_visible)
      throw ConfigError("/initial_pose: trial " + std::to_string(k) + " (rotation " +
                        std::to_string(p.init_angle_deg) + " deg, offset " +
                        std::to_string(p.init_translation_m) + " m): no pose with every feature visible in " +
                        std::to_string(e.initial_pose.max_redraws) +
                        " draws (max_redraws); reduce the angle or offset, or enlarge the image");
  }
}

Progress::Progress(std::int64_t done, std::int64_t total, bool enabled)
    : start_done_(done), total_(total), enabled_(enabled && isatty(STDERR_FILENO)),
      t0_(std::chrono::steady_clock::now()) {}

void Progress::update(std::int64_t done) {
  if (!enabled_) return;
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  const double rate = el > 0 ? static_cast<double>(done - start_done_) / el : 0;
  const double eta = rate > 0 ? static_cast<double>(total_ - done) / rate : 0;
  const int width = 30;
  const int fill = total_ > 0 ? static_cast<int>(width * done / total_) : width;
  std::fprintf(stderr, "\r[%-*s] %lld/%lld  %.0f trials/s  ETA %.0f s ", width,
               std::string(static_cast<std::size_t>(fill), '#').c_str(), static_cast<long long>(done),
               static_cast<long long>(total_), rate, eta);
  std::fflush(stderr);
}

void Progress::finish() {
  if (enabled_) std::fprintf(stderr, "\n");
}

std::int64_t block_length(std::int64_t first, std::int64_t block, std::int64_t total) {
  return std::min(block - first % block, total - first);
}

void compute_block(const Experiment& e, const TrialSampler& sampler, std::int64_t first, std::int64_t n,
                   std::vector<TrialRow>& rows, std::vector<Trajectory>& trajectories) {
  const std::int64_t n_traj = std::min<std::int64_t>(e.record.trajectories, sampler.trials());
  const auto nc = static_cast<std::int64_t>(e.controllers.size());
  rows.assign(static_cast<std::size_t>(n * nc), TrialRow{});
  const std::int64_t n_tr = std::max<std::int64_t>(0, std::min(n, n_traj - first));
  trajectories.assign(static_cast<std::size_t>(n_tr * nc), Trajectory{});
#pragma omp parallel for schedule(dynamic, 1)
  for (std::int64_t j = 0; j < n * nc; ++j) {  // row j: trial first + j / nc, controller j % nc
    const std::int64_t i = j / nc;
    Trajectory* tr = i < n_tr ? &trajectories[static_cast<std::size_t>(j)] : nullptr;
    rows[static_cast<std::size_t>(j)] = run_trial(e, sampler, first + i, tr, e.controllers[static_cast<std::size_t>(j % nc)]);
  }
}

ResultsWriter open_results(const Experiment& e, const TrialSampler& sampler, const std::string& config_json,
                           const RunOptions& opt) {
  const auto nc = static_cast<std::int64_t>(e.controllers.size());
  ResultsWriter w = opt.resume ? ResultsWriter::resume(opt.output, config_json, opt.block * nc)
                               : ResultsWriter::create(opt.output, config_json, e.seed, sampler.trials(), opt.force,
                                                       opt.block * nc);
  if (w.rows_committed() % nc != 0)
    throw ConfigError(opt.output + ": rows_committed is not a whole number of trials x controllers");
  // The sampled parameters in sampler order (the d of Saltelli's scheme, for readers).
  w.set_text_attribute("sampled_parameters", nlohmann::json(sampler.dimension_names()).dump());
  return w;
}

std::int64_t trials_committed(const ResultsWriter& w, const Experiment& e) {
  return w.rows_committed() / static_cast<std::int64_t>(e.controllers.size());
}

std::string trajectory_name(std::int64_t trial, ControllerKind c, bool first_controller) {
  return first_controller ? std::to_string(trial) : std::to_string(trial) + "_" + controller_name(c);
}

void commit_block(ResultsWriter& w, const Experiment& e, std::int64_t first, const std::vector<TrialRow>& rows,
                  const std::vector<Trajectory>& trajectories) {
  const PixelSet p_star = desired_pixels(e.scene);
  const std::size_t nc = e.controllers.size();
  for (std::size_t j = 0; j < trajectories.size(); ++j)
    w.write_trajectory(trajectory_name(first + static_cast<std::int64_t>(j / nc), e.controllers[j % nc], j % nc == 0),
                       trajectories[j], p_star);
  w.append(rows);
}

double AdaptiveStop::half_width() const {
  const Interval w = wilson_interval(converged_, n_);
  return 0.5 * (w.hi - w.lo);
}

bool AdaptiveStop::add(const std::vector<TrialRow>& rows) {
  for (std::size_t j = 0; j < rows.size(); j += nc_) {
    ++n_;
    converged_ += rows[j].converged;
  }
  return enabled() && half_width() < half_width_;
}

void AdaptiveStop::add_committed(const std::string& path) {
  if (!enabled()) return;
  const ResultsReader r(path);
  const std::vector<double> c = r.column("converged");
  for (std::size_t j = 0; j < c.size(); j += nc_) {
    ++n_;
    converged_ += c[j] != 0;
  }
}

RunOutcome run_sweep(const Experiment& e, const std::string& config_json, const RunOptions& opt) {
  const TrialSampler sampler(e);
  check_initial_poses(e, sampler);
  const auto t0 = std::chrono::steady_clock::now();
  ResultsWriter w = open_results(e, sampler, config_json, opt);
  if (opt.threads > 0) omp_set_num_threads(opt.threads);
  const std::int64_t total = sampler.trials();
  RunOutcome out;
  Progress progress(trials_committed(w, e), total, opt.progress);
  AdaptiveStop stop(e);
  if (opt.resume) stop.add_committed(opt.output);
  std::vector<TrialRow> rows;
  std::vector<Trajectory> trajectories;
  for (std::int64_t first = trials_committed(w, e), n = 0; first < total; first += n) {
    if (g_stop_requested.load()) {
      out.interrupted = true;
      break;
    }
    n = block_length(first, opt.block, total);
    compute_block(e, sampler, first, n, rows, trajectories);
    commit_block(w, e, first, rows, trajectories);
    progress.update(trials_committed(w, e));
    if (stop.add(rows)) {
      out.stopped_early = true;
      break;
    }
  }
  progress.finish();
  out.trials = trials_committed(w, e);
  if (!out.interrupted && (out.trials == total || out.stopped_early)) w.set_complete();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace vsrobust
