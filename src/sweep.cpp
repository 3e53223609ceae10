#include "vsrobust/sweep.hpp"

#include <omp.h>

#include <atomic>
#include <chrono>

#include "vsrobust/controller.hpp"
#include "vsrobust/sampling.hpp"
#include "vsrobust/stats.hpp"

namespace vsrobust {

namespace {
double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

ResultsWriter open_results(const Experiment& e, const TrialSampler& sampler,
                           const std::string& config_json, const RunOptions& opt) {
  const auto nc = static_cast<std::int64_t>(e.controllers.size());
  const std::string provenance = sweep_provenance(e);
  const ResultsExtent extent = sweep_extent(e, sampler);
  ResultsWriter w =
      opt.resume
          ? ResultsWriter::resume(opt.output, config_json, opt.block * nc, provenance, extent)
          : ResultsWriter::create(opt.output, config_json, e.seed, sampler.trials(), opt.force,
                                  opt.block * nc, provenance, extent);
  if (w.rows_committed() % nc != 0)
    throw FileError(opt.output + ": rows_committed is not a whole number of trials x controllers");
  // The sampled parameters in sampler order (the d of Saltelli's scheme, for readers).
  w.set_text_attribute("sampled_parameters", nlohmann::json(sampler.dimension_names()).dump());
  return w;
}
}  // namespace

std::string sweep_provenance(const Experiment& e) {
  nlohmann::json laws = nlohmann::json::array();
  for (ControllerKind c : e.controllers) {
    const ControlLaw& law = control_law(c);
    laws.push_back(law.name + "@" + law.version);
  }
  return nlohmann::json{{"sampling_scheme", kSamplingScheme}, {"control_laws", laws}}.dump();
}

ResultsExtent sweep_extent(const Experiment& e, const TrialSampler& sampler) {
  const auto nc = static_cast<std::int64_t>(e.controllers.size());
  ResultsExtent x;
  x.rows = sampler.trials() * nc;
  const std::int64_t recorded = std::min<std::int64_t>(e.record.trajectories, sampler.trials());
  for (std::int64_t k = 0; k < recorded; ++k)
    for (std::size_t c = 0; c < e.controllers.size(); ++c)
      x.trajectory_name_bytes +=
          static_cast<std::int64_t>(trajectory_name(k, e.controllers[c], c == 0).size());
  x.trajectory_groups = recorded * nc;
  return x;
}

std::int64_t block_length(std::int64_t first, std::int64_t block, std::int64_t total) {
  return std::min(block - first % block, total - first);
}

void compute_block(const Experiment& e, const TrialSampler& sampler, std::int64_t first,
                   std::int64_t n, std::vector<TrialRow>& rows,
                   std::vector<Trajectory>& trajectories) {
  const std::int64_t n_traj = std::min<std::int64_t>(e.record.trajectories, sampler.trials());
  const auto nc = static_cast<std::int64_t>(e.controllers.size());
  rows.assign(static_cast<std::size_t>(n * nc), TrialRow{});
  const std::int64_t n_tr = std::max<std::int64_t>(0, std::min(n, n_traj - first));
  trajectories.assign(static_cast<std::size_t>(n_tr * nc), Trajectory{});
  if (e.sampler == SamplerKind::boundary) {
#pragma omp parallel for schedule(dynamic, 1)
    for (std::int64_t j = 0; j < n * nc; ++j) {  // row j: trial first + j / nc, controller j % nc
      const std::int64_t i = j / nc;
      Trajectory* tr = i < n_tr ? &trajectories[static_cast<std::size_t>(j)] : nullptr;
      rows[static_cast<std::size_t>(j)] =
          run_trial(e, sampler, first + i, tr, e.controllers[static_cast<std::size_t>(j % nc)]);
    }
    return;
  }
  // The rows with a trajectory one by one, then every thread draws the others from a shared
  // counter through the loop's lanes (simulate_rows): the same rows, whoever runs them.
  const std::int64_t traj_rows = n_tr * nc;
  std::atomic<std::int64_t> next_row{traj_rows};
#pragma omp parallel
  {
#pragma omp for schedule(dynamic, 1) nowait
    for (std::int64_t j = 0; j < traj_rows; ++j)
      rows[static_cast<std::size_t>(j)] =
          run_trial(e, sampler, first + j / nc, &trajectories[static_cast<std::size_t>(j)],
                    e.controllers[static_cast<std::size_t>(j % nc)]);
    simulate_rows(e, sampler, first, next_row, n * nc, rows.data());
  }
}

std::string trajectory_name(std::int64_t trial, ControllerKind c, bool first_controller) {
  return first_controller ? std::to_string(trial) : std::to_string(trial) + "_" + name_of(c);
}

double AdaptiveStop::half_width() const {
  const Interval w = wilson_interval(converged_, n_);
  return 0.5 * (w.hi - w.lo);
}

bool AdaptiveStop::add(const std::vector<TrialRow>& rows) {
  for (std::size_t j = 0; j < rows.size(); j += nc_) {
    ++n_;
    converged_ += rows[j].run.converged;
  }
  return enabled() && half_width() < half_width_;
}

void AdaptiveStop::add_committed(const ResultsReader& r) {
  if (!enabled()) return;
  const std::vector<double> c = r.column("converged");
  for (std::size_t j = 0; j < c.size(); j += nc_) {
    ++n_;
    converged_ += c[j] != 0;
  }
}

SweepCore::SweepCore(const Experiment& e, const std::string& config_json, const RunOptions& options)
    : e_(e),
      sampler_(e),
      options_(options),
      writer_((check_initial_poses(e, sampler_), open_results(e, sampler_, config_json, options))),
      rule_(e),
      total_(sampler_.trials()),
      t0_(now_s()) {
  if (options.resume && rule_.enabled()) rule_.add_committed(ResultsReader(options.output));
  if (options.threads > 0) omp_set_num_threads(options.threads);
  if (options_.progress) options_.progress(committed(), total_);  // where the sweep starts
}

std::int64_t SweepCore::committed() const {
  return writer_.rows_committed() / static_cast<std::int64_t>(e_.controllers.size());
}

std::vector<std::pair<std::int64_t, std::int64_t>> SweepCore::remaining_blocks() const {
  std::vector<std::pair<std::int64_t, std::int64_t>> blocks;
  for (std::int64_t first = committed(), n = 0; first < total_; first += n) {
    n = block_length(first, options_.block, total_);
    blocks.emplace_back(first, n);
  }
  return blocks;
}

bool SweepCore::commit(std::int64_t first, const std::vector<TrialRow>& rows,
                       const std::vector<Trajectory>& trajectories) {
  const PixelSet p_star = desired_pixels(e_.scene);
  const std::size_t nc = e_.controllers.size();
  for (std::size_t j = 0; j < trajectories.size(); ++j)
    writer_.write_trajectory(trajectory_name(first + static_cast<std::int64_t>(j / nc),
                                             e_.controllers[j % nc], j % nc == 0),
                             trajectories[j], p_star);
  writer_.append(rows);
  if (options_.progress) options_.progress(committed(), total_);
  if (rule_.add(rows)) stopped_early_ = true;
  return stopped_early_;
}

RunOutcome SweepCore::finish() {
  RunOutcome out;
  out.trials = committed();
  out.stopped_early = stopped_early_;
  out.interrupted = out.trials < total_ && !stopped_early_;
  if (!out.interrupted) writer_.set_complete();
  out.seconds = now_s() - t0_;
  return out;
}

RunOutcome run_sweep(const Experiment& e, const std::string& config_json,
                     const RunOptions& options) {
  SweepCore core(e, config_json, options);
  std::vector<TrialRow> rows;
  std::vector<Trajectory> trajectories;
  for (const auto& [first, n] : core.remaining_blocks()) {
    if (core.stop_requested()) break;
    compute_block(e, core.sampler(), first, n, rows, trajectories);
    if (core.commit(first, rows, trajectories)) break;
  }
  return core.finish();
}

}  // namespace vsrobust
