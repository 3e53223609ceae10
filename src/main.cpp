// vsrobust: the command line (CLI11). Exit codes: 0 ok, 1 internal error, 2 bad input,
// 130 interrupted.
#include <CLI/CLI.hpp>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>

#include "vsrobust/experiment.hpp"
#ifdef VSROBUST_HAVE_MPI
#include "vsrobust/mpi_runner.hpp"
#endif
#include "vsrobust/paper.hpp"
#include "vsrobust/report.hpp"
#include "vsrobust/runner.hpp"
#include "vsrobust/sensitivity.hpp"
#include "vsrobust/summary.hpp"
#include "vsrobust/version.hpp"

using namespace vsrobust;
using nlohmann::json;

namespace {

constexpr int kExitBadInput = 2;
constexpr int kExitInterrupted = 130;

void on_signal(int) { g_stop_requested.store(true); }

void check_format(const std::string& format, const std::vector<std::string>& allowed) {
  for (const auto& a : allowed)
    if (format == a) return;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  throw ConfigError("--format " + format + ": must be one of " + list);
}

// The experiment JSON from a file or a preset, with --trials and --set applied.
json experiment_json(const std::string& file, const std::string& preset, const std::vector<std::string>& sets) {
  // A preset with a file: the file's keys are merged over the preset's (RFC 7386 merge patch).
  json j = !preset.empty() ? preset_json(preset) : (!file.empty() ? read_json_file(file) : default_sweep_json());
  if (!preset.empty() && !file.empty()) j.merge_patch(read_json_file(file));
  for (const auto& s : sets) apply_override(j, s);
  return j;
}

std::string config_text(const Experiment& e) { return to_json(e).dump(); }

// A one-trial results file: /trials with one row, /trajectories/<trial>.
void write_single(const std::string& path, bool force, const Experiment& e, const TrialRow& row,
                  const Trajectory& tr) {
  ResultsWriter w = ResultsWriter::create(path, config_text(e), e.seed, 1, force);
  const PixelSet p_star = desired_pixels(e.scene);
  w.write_trajectory(std::to_string(row.trial), tr, p_star);
  w.append({row});
  w.set_complete();
}

// How this process takes part: alone, or as one rank of an MPI job (only `run` uses ranks).
struct Launch {
  int rank = 0, ranks = 1;
#ifdef VSROBUST_HAVE_MPI
  const MpiSession* mpi = nullptr;
#endif
  RunOutcome run(const Experiment& e, const std::string& config, const RunOptions& o) const {
#ifdef VSROBUST_HAVE_MPI
    if (ranks > 1) return run_sweep_mpi(e, config, o, *mpi);
#endif
    return run_sweep(e, config, o);
  }
};

int run_main(int argc, char** argv, const Launch& launch) {
  const int rank = launch.rank;
  CLI::App app{"vsrobust: Monte-Carlo robustness of quaternion visual servoing under calibration error "
               "(Hu, Gans, Dixon, IJRNC 2010)"};
  app.require_subcommand(0, 1);
  bool show_version = false;
  app.add_flag("--version", show_version, "print the version");

  std::vector<std::string> sets;
  std::string format = "md";

  // run
  auto* run = app.add_subcommand("run", "run a sweep from an experiment file (or the built-in default)");
  std::string run_file, run_out;
  RunOptions ro;
  std::int64_t run_trials = 0;
  bool quiet = false;
  run->add_option("experiment", run_file, "experiment JSON (default: the built-in sweep)");
  run->add_option("-o,--output", run_out, "results file (HDF5)")->required();
  run->add_option("--threads", ro.threads, "OpenMP threads (default: all cores)")->check(CLI::Range(1, 4096));
  run->add_option("--trials", run_trials, "override the number of trials")->check(CLI::Range(std::int64_t{1}, kMaxTrials));
  run->add_option("--set", sets, "override a key: --set simulation.dt=0.002 (repeatable)");
  run->add_option("--block", ro.block, "rows per committed block")->check(CLI::Range(std::int64_t{1}, std::int64_t{1} << 20));
  run->add_flag("--resume", ro.resume, "continue an interrupted sweep from its last committed block");
  run->add_flag("--force", ro.force, "overwrite an existing results file");
  run->add_flag("--quiet", quiet, "no progress bar and no summary");

  // summarize
  auto* sum = app.add_subcommand("summarize", "summary tables of a results file");
  std::string sum_file;
  SummaryOptions so;
  sum->add_option("results", sum_file, "results file (HDF5)")->required();
  sum->add_option("--by", so.by, "bin the rates by this column");
  sum->add_option("--bins", so.bins, "number of bins")->check(CLI::Range(1, 10000));
  sum->add_flag("--equal-width", so.equal_width, "equal-width bins (default: quantile bins)");
  sum->add_option("--format", format, "md, csv or json");

  // simulate
  auto* sim = app.add_subcommand("simulate", "one closed loop: a paper preset or trial K of an experiment");
  std::string sim_file, sim_preset, sim_out;
  std::int64_t sim_trial = 0;
  bool sim_force = false;
  sim->add_option("experiment", sim_file, "experiment JSON");
  sim->add_option("--preset", sim_preset, "paper-1, paper-2 or paper-3");
  sim->add_option("--trial", sim_trial, "trial index of the experiment")->check(CLI::NonNegativeNumber);
  std::string sim_controller;
  sim->add_option("--controller", sim_controller, "which of the experiment's controllers (default: its first)");
  sim->add_option("--set", sets, "override a key (repeatable)");
  sim->add_option("-o,--output", sim_out, "write the trial's row and trajectory (HDF5)");
  sim->add_flag("--force", sim_force, "overwrite an existing output file");
  sim->add_option("--format", format, "md or json");

  // conditions
  auto* cond = app.add_subcommand("conditions", "(47)-(49) without simulating");
  std::string cond_file, cond_preset;
  std::int64_t cond_trial = 0;
  cond->add_option("experiment", cond_file, "experiment JSON");
  cond->add_option("--preset", cond_preset, "paper-1, paper-2 or paper-3");
  cond->add_option("--trial", cond_trial, "trial index of the experiment")->check(CLI::NonNegativeNumber);
  cond->add_option("--set", sets, "override a key (repeatable)");
  cond->add_option("--format", format, "md or json");

  // sensitivity
  auto* sens = app.add_subcommand("sensitivity", "first-order and total Sobol indices of a saltelli sweep");
  std::string sens_file, sens_output = "converged";
  int sens_bootstrap = 500;
  sens->add_option("results", sens_file, "results file of a \"sampler\": \"saltelli\" sweep")->required();
  sens->add_option("--output", sens_output, "converged, t_conv or decay_rate");
  sens->add_option("--bootstrap", sens_bootstrap, "bootstrap resamples for the 95% intervals")->check(CLI::Range(0, 100000));
  sens->add_option("--format", format, "md or json");

  // paper, validate
  auto* paper = app.add_subcommand("paper", "Section 8 of the paper reproduced");
  auto* val = app.add_subcommand("validate", "check an experiment file and print it with every default");
  std::string val_file;
  val->add_option("experiment", val_file, "experiment JSON")->required();
  val->add_option("--set", sets, "override a key (repeatable)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }

  if (rank != 0 && !run->parsed()) return 0;  // under mpirun only `run` uses the other ranks
  if (show_version) {
#ifdef VSROBUST_HAVE_MPI
    std::cout << "vsrobust " << version() << " (MPI runner: yes)\n";
#else
    std::cout << "vsrobust " << version() << " (MPI runner: no)\n";
#endif
    return 0;
  }
  if (*run) {
    json j = experiment_json(run_file, "", sets);
    if (run_trials > 0) j["trials"] = run_trials;
    const Experiment e = load_experiment(j);
    ro.output = run_out;
    ro.progress = !quiet;
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    ro.progress = ro.progress && rank == 0;
    const RunOutcome out = launch.run(e, config_text(e), ro);
    if (rank != 0) return 0;
    if (out.interrupted) {
      std::cerr << "interrupted: " << out.trials << " trials committed to " << run_out << "; continue with\n  vsrobust run "
                << (run_file.empty() ? "" : run_file + " ") << "-o " << run_out << " --resume";
      for (const auto& s : sets) std::cerr << " --set " << s;
      if (run_trials > 0) std::cerr << " --trials " << run_trials;
      std::cerr << "\n";
      return kExitInterrupted;
    }
    if (!quiet) {
      const ResultsReader r(run_out);
      std::cout << "# " << e.name << "\n\n" << out.trials << " trials in " << out.seconds << " s ("
                << (out.seconds > 0 ? out.trials / out.seconds : 0) << " trials/s) -> " << run_out << "\n\n";
      if (out.stopped_early)
        std::cout << "Stopped early: the 95% Wilson half-width of the rate fell below stop.ci_half_width = "
                  << e.stop_ci_half_width << " after " << out.trials << " of at most " << e.trials << " trials.\n\n";
      std::cout
                << render_markdown(read_trial_table(r, ""), so);
    }
    return 0;
  }
  if (*sum) {
    check_format(format, {"md", "csv", "json"});
    const ResultsReader r(sum_file);
    const TrialTable t = read_trial_table(r, so.by);
    if (format == "json") std::cout << render_json(t, so).dump(2) << "\n";
    else if (format == "csv") std::cout << render_csv(t, so);
    else std::cout << render_markdown(t, so);
    return 0;
  }
  if (*sim || *cond) {
    check_format(format, {"md", "json"});
    const bool is_sim = sim->parsed();
    const std::string& file = is_sim ? sim_file : cond_file;
    const std::string& preset = is_sim ? sim_preset : cond_preset;
    const std::int64_t k = is_sim ? sim_trial : cond_trial;
    if (file.empty() && preset.empty()) throw ConfigError("give an experiment file or --preset paper-1|paper-2|paper-3");
    const Experiment e = load_experiment(experiment_json(file, preset, sets));
    const TrialSampler sampler(e);
    if (k >= sampler.trials())
      throw ConfigError("--trial " + std::to_string(k) + ": must be < trials = " + std::to_string(sampler.trials()));
    const std::string title = !preset.empty() ? preset : e.name + ", trial " + std::to_string(k);
    if (!is_sim) {
      const TrialRow row = condition_row(e, sampler.sample(k));
      std::cout << (format == "json" ? conditions_json(row).dump(2) + "\n" : conditions_markdown(row, title));
      return 0;
    }
    ControllerKind controller = e.controllers.front();
    if (!sim_controller.empty()) {
      bool found = false;
      std::string names;
      for (ControllerKind c : e.controllers) {
        names += std::string(names.empty() ? "" : ", ") + controller_name(c);
        if (sim_controller == controller_name(c)) {
          controller = c;
          found = true;
        }
      }
      if (!found) throw ConfigError("--controller " + sim_controller + ": the experiment's controllers are " + names);
    }
    Trajectory tr;
    const TrialRow row = run_trial(e, sampler, k, sim_out.empty() ? nullptr : &tr, controller);
    if (!sim_out.empty()) write_single(sim_out, sim_force, e, row, tr);
    std::cout << (format == "json" ? row_json(row).dump(2) + "\n" : row_markdown(row, title));
    return 0;
  }
  if (*sens) {
    check_format(format, {"md", "json"});
    if (sens_output != "converged" && sens_output != "t_conv" && sens_output != "decay_rate")
      throw ConfigError("--output " + sens_output + ": must be one of converged, t_conv, decay_rate");
    const ResultsReader r(sens_file);
    const Experiment e = load_experiment(parse_json_text(r.config(), sens_file + ":/config"));
    if (e.sampler != SamplerKind::saltelli)
      throw ConfigError(sens_file + ": sampler is \"" + std::string(name_of(e.sampler)) + "\"; Sobol indices need \"saltelli\"");
    const TrialSampler sampler(e);
    const std::size_t d = sampler.dimensions(), nc = e.controllers.size();
    const std::vector<double> y = r.column(sens_output), t_end = r.column("t_end");
    std::vector<double> f;  // first controller's rows; whole Saltelli groups only
    for (std::size_t j = 0; j < y.size(); j += nc) {
      double v = y[j];
      if (!std::isfinite(v)) v = sens_output == "t_conv" ? t_end[j] : 0.0;  // never converged: censored at t_end
      f.push_back(v);
    }
    f.resize(f.size() / (d + 2) * (d + 2));
    const auto groups = static_cast<std::int64_t>(f.size() / (d + 2));
    if (groups < 2) throw ConfigError(sens_file + ": fewer than 2 complete Saltelli groups of " + std::to_string(d + 2) + " trials");
    const auto idx = sobol_indices(f, d, sampler.dimension_names(), sens_bootstrap, e.seed);
    if (format == "json") std::cout << sensitivity_json(idx, sens_output, groups).dump(2) << "\n";
    else std::cout << sensitivity_markdown(idx, sens_output, groups);
    return 0;
  }
  if (*paper) {
    std::cout << paper_report();
    return 0;
  }
  if (*val) {
    const Experiment e = load_experiment(experiment_json(val_file, "", sets));
    const TrialSampler sampler(e);  // the sampler's own checks (grid axes)
    check_initial_poses(e, sampler);
    std::cout << to_json(e).dump(2) << "\n";
    return 0;
  }
  std::cout << app.help();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Launch launch;
#ifdef VSROBUST_HAVE_MPI
  MpiSession mpi(argc, argv);
  launch.rank = mpi.rank();
  launch.ranks = mpi.size();
  launch.mpi = &mpi;
#endif
  const int rank = launch.rank;
  try {
    return run_main(argc, argv, launch);
  } catch (const ConfigError& e) {
    if (rank == 0) std::cerr << "vsrobust: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const ResultsWriteError& e) {
    std::cerr << "vsrobust: error: " << e.what() << "\n";
#ifdef VSROBUST_HAVE_MPI
    if (launch.ranks > 1) mpi.abort(1);
#endif
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "vsrobust: internal error (rank " << rank << "): " << e.what() << "\n";
#ifdef VSROBUST_HAVE_MPI
    if (launch.ranks > 1) mpi.abort(1);  // a failing rank ends the job; committed blocks stay intact
#endif
    return 1;
  }
}
