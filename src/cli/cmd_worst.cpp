// vsrobust worst: the worst trial over the box of an experiment's sampled quantities,
// beside the worst of a Monte-Carlo sweep (docs/theory.md, "Worst cases").
#include <omp.h>

#include <iostream>
#include <memory>

#include "cli.hpp"
#include "vsrobust/experiment.hpp"
#include "vsrobust/worst.hpp"

namespace vsrobust::cli {

namespace {
struct WorstArgs {
  std::string file, objective = "converged", output, against, controller, format = "md";
  std::vector<std::string> sets;
  int budget = 1000, threads = 0;
  std::int64_t trials = 1000, stream_trial = -1;
  bool force = false;
};

int worst_cmd(const WorstArgs& a) {
  check_format(a.format, {"md", "json"});
  const Experiment e = load_experiment(experiment_json(a.file, "", a.sets));
  WorstOptions o;
  o.objective = a.objective;
  o.budget = a.budget;
  o.stream_trial = a.stream_trial;
  o.controller = e.controllers.front();
  if (!a.controller.empty()) {
    const auto c = enum_from_name<ControllerKind>(a.controller);
    if (!c) throw ConfigError("--controller " + a.controller + ": not a control law");
    o.controller = *c;
  }
  worst_objective(o.objective, e);  // a bad name fails before the sweep
  if (a.threads > 0) omp_set_num_threads(a.threads);
  const WorstRun w = run_worst(e, o, a.trials, a.against, a.output, a.force);
  std::cout << (a.format == "json" ? worst_json(w.comparison).dump(2) + "\n"
                                   : worst_markdown(w.comparison, e.name));
  return kExitOk;
}
}  // namespace

Subcommand add_worst(CLI::App& app) {
  auto a = std::make_shared<WorstArgs>();
  CLI::App* c = app.add_subcommand(
      "worst", "the worst trial over the box of the sampled quantities (DIRECT-L, then BOBYQA)");
  c->add_option("experiment", a->file, "experiment JSON (or a results file: its experiment)")
      ->required();
  std::string names;
  for (const WorstObjective& o : worst_objectives())
    names += std::string(names.empty() ? "" : ", ") + o.name;
  c->add_option("--objective", a->objective, "what is worse: " + names);
  c->add_option("--budget", a->budget, "closed loops the search may run (default 1000)")
      ->check(CLI::Range(1, 10000000));
  c->add_option("-o,--output", a->output, "write every evaluated trial (HDF5 results file)")
      ->required();
  c->add_flag("--force", a->force, "overwrite an existing output file");
  c->add_option("--against", a->against,
                "compare with this results file of the experiment instead of running a sweep");
  c->add_option("--trials", a->trials, "trials of the sweep compared with (default 1000)")
      ->check(CLI::Range(std::int64_t{1}, kMaxTrials));
  c->add_option("--stream-trial", a->stream_trial,
                "the trial whose other random draws every point takes (default: the sweep's "
                "worst)")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--controller", a->controller,
                "the law searched (default: the experiment's first)");
  c->add_option("--threads", a->threads, "OpenMP threads of the sweep (the search is serial)")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--set", a->sets, "override a key (repeatable)");
  c->add_option("--format", a->format, "md or json");
  return {c, [a] { return worst_cmd(*a); }};
}

}  // namespace vsrobust::cli
