#pragma once
// Worst cases over a box rather than samples (docs/theory.md, "Worst cases"):
//   - conditions_box: over the box of an experiment's sampled calibration (and gain) ranges,
//     the smallest lambda0 of (47), the largest bounds of (49) and of the sum condition, where,
//     and what the box's corners give;
//   - worst_search: over the unit cube of every sampled quantity of an experiment, the trial
//     with the worst value of an objective; each evaluated point is a trial of the "points"
//     sampler, so the evaluations are a results file like a sweep's.
// Both search the unit cube deterministically: NLopt's DIRECT-L, then a local BOBYQA polish
// from its best point (maximise_on_box).
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vsrobust/experiment.hpp"
#include "vsrobust/trial.hpp"

namespace vsrobust {

/// The share of a budget that DIRECT-L gets; BOBYQA gets the rest (when that is at least
/// 2d + 2 evaluations, its initial interpolation set and one step; else DIRECT-L gets all).
inline constexpr double kDirectShare = 0.8;

/// Where a maximisation over [0, 1]^d ended.
struct BoxMaximum {
  std::vector<double> u;  // the best point found
  double value = 0;       // f there
  int direct_evaluations = 0, bobyqa_evaluations = 0;
};

/// Maximise f over [0, 1]^d with at most `budget` evaluations: DIRECT-L (NLOPT_GN_DIRECT_L,
/// deterministic) for ceil(kDirectShare budget) of them, then BOBYQA (NLOPT_LN_BOBYQA) from
/// DIRECT-L's best point, initial step 0.1, for the rest. Deterministic: the same f gives the
/// same points in the same order. `f` must not return NaN. d = 0: f at the empty point, once.
BoxMaximum maximise_on_box(std::size_t d,
                           const std::function<double(const std::vector<double>&)>& f, int budget);

/// BOBYQA alone from `start`, at most `budget` evaluations (f at `start` once when d < 2 or
/// the budget is below 2d + 2).
BoxMaximum polish_on_box(std::size_t d, const std::function<double(const std::vector<double>&)>& f,
                         const std::vector<double>& start, int budget);

/// The experiment whose unit cube the searches cover: `e` with each untruncated normal
/// distribution truncated at mean +- 4 sd (every other distribution as it is: uniform and
/// loguniform over min..max, a truncated normal over its truncation, {"values"} its listed
/// values, and with `values_hull` instead the uniform over min..max of the list). Same
/// dimensions in the same order as e's.
Experiment box_experiment(const Experiment& e, bool values_hull);

/// A dimension of a box: its name (the sampled quantity's column), its ends and how they were
/// set ("uniform", "loguniform", "normal truncation", "normal +-4 sd", "values hull").
struct BoxDimension {
  std::string name;
  double lo = 0, hi = 0;
  std::string support;
};

/// The extreme of one closed-form quantity over the box, and the extreme over its corners.
struct BoxExtreme {
  double value = 0;               // the box's: the search's, or from the best corner on
  std::vector<double> at;         // the parameters there (BoxDimension order)
  double corner_value = 0;        // over the 2^d corners (NaN when d > kMaxCornerDims)
  std::vector<double> corner_at;  // the corner
  int evaluations = 0;
};
inline constexpr std::size_t kMaxCornerDims = 16;

/// (47)-(49) over the box of the experiment's sampled calibration and gain quantities.
struct ConditionsBox {
  std::vector<BoxDimension> dims;
  BoxExtreme lambda0_min;       // min lambda0 (47)
  BoxExtreme kv_sum_bound_max;  // max kv_sum_bound (the sum condition's bound, the bounds')
  BoxExtreme kv1_bound_max, kv2_bound_max;  // max of the (49) bounds
  // max rho_local (local_stability.hpp) over the same box, every other sampled quantity (the
  // gains K_v1, K_v2, the loop's effects) at its middle (quantile 0.5); not computed: 0
  BoxExtreme rho_local_max;
  bool cond_47 = false;      // lambda0 > 0 on the whole box (its minimum found > 0)
  bool bounds_hold = false;  // z1* <= z1_star_max and ||m1*|| <= m1_star_norm_max (the scene's)
  double kv1_min = 0, kv2_min = 0, kv_sum_min = 0;  // the box's smallest gains
  bool cond_49_sum = false;  // cond_47, bounds_hold and kv_sum_min > kv_sum_bound_max
  bool cond_49 = false;  // cond_47, bounds_hold, kv1_min > kv1_bound_max, kv2_min > kv2_bound_max
};

/// The box search of (47)-(49): each extreme by maximise_on_box with `budget` evaluations of
/// trial_conditions at the box's points, and the 2^d corners; where a corner is more extreme
/// than the search, BOBYQA from that corner too (its share of the budget), and the extreme is
/// the more extreme of the two. The bounds are +inf where lambda0 <= 0: when
/// cond_47 fails their maxima are +inf at lambda0's minimum (no search).
ConditionsBox conditions_box(const Experiment& e, int budget = 4000);
nlohmann::json conditions_box_json(const ConditionsBox& b);
std::string conditions_box_markdown(const ConditionsBox& b, const std::string& title);

/// An objective of worst_search: how bad a trial is (larger is worse), defined for every row
/// (a run that fails or never starts scores too). The table is the one list of objectives:
/// an objective is one line in worst.cpp (kObjectives).
struct WorstObjective {
  const char* name;
  const char* description;
  bool practical_only;  // needs simulation.convergence = "practical"
  double (*badness)(const Experiment& e, const TrialRow& row);
};
const std::vector<WorstObjective>& worst_objectives();
/// The objective of that name (ConfigError "--objective X: must be one of ..." otherwise, or
/// when it needs practical convergence and e does not have it).
const WorstObjective& worst_objective(const std::string& name, const Experiment& e);

/// The converged margin: converged rows in (-1, 0] (-(1 - t_conv / t_max): the slower the
/// worse), timeouts >= 0 (log10 of the distance from the ball at the end, max(||q_v|| / tol_qv,
/// ||e|| / tol_e), at most 99), other statuses (failures) 100 + (1 - t_end / t_max).
double converged_margin(const Experiment& e, const TrialRow& row);

/// The row of `rows` with the largest badness (the first of equals).
std::size_t worst_row_index(const Experiment& e, const WorstObjective& objective,
                            const std::vector<TrialRow>& rows);

struct WorstOptions {
  std::string objective = "converged";
  int budget = 1000;
  ControllerKind controller = ControllerKind::quaternion;
  // The trial whose other random draws every point takes (run_worst: < 0, the sweep's worst).
  std::int64_t stream_trial = 0;
};

struct WorstResult {
  Experiment experiment;       // box_experiment(e) with sampler "points": every evaluated point
  std::vector<TrialRow> rows;  // row k = trial k of `experiment`
  std::size_t worst = 0;       // the row with the largest badness
  double worst_value = 0;
  int direct_evaluations = 0, bobyqa_evaluations = 0;
};

/// The worst trial of `e` over the unit cube of its sampled quantities (box_experiment, values
/// as listed) for one controller: maximise_on_box of the objective's badness, every evaluated
/// point a trial (simulate_trial of sample_at(k, u, stream_trial)). Not for the boundary sampler.
WorstResult worst_search(const Experiment& e, const WorstOptions& o);

/// The result's rows as a results file (the sweep's writer and format): `simulate OUT.h5
/// --trial k` and `summarize` read it like any other.
void write_worst(const WorstResult& w, const std::string& path, bool force);

/// The worst search beside a sweep's worst row: the objective, each sampled quantity at both,
/// their status and values (md or json).
struct WorstComparison {
  std::string objective;
  std::vector<std::string> names;
  std::vector<double> search_at, sweep_at;
  TrialRow search_row, sweep_row;
  double search_value = 0, sweep_value = 0;
  std::int64_t sweep_trials = 0, evaluations = 0;
  int direct_evaluations = 0, bobyqa_evaluations = 0;
};
WorstComparison compare_worst(const Experiment& e, const WorstResult& w,
                              const std::vector<TrialRow>& sweep_rows,
                              const std::string& objective);
nlohmann::json worst_json(const WorstComparison& c);
std::string worst_markdown(const WorstComparison& c, const std::string& title);

/// The rows of controller c of a Monte-Carlo sweep of e with `trials` trials, in memory
/// (compute_block: the same rows whatever the number of OpenMP threads).
std::vector<TrialRow> sweep_rows(const Experiment& e, ControllerKind c, std::int64_t trials);
/// The rows of controller c of a results file (ConfigError when the file's experiment is not
/// e's, its trials, controllers and record aside).
std::vector<TrialRow> results_rows(const std::string& path, const Experiment& e, ControllerKind c);

/// `vsrobust worst`: the sweep's rows (results_rows of `against`, else sweep_rows of
/// sweep_trials), stream_trial their worst trial's when o.stream_trial < 0, the search, its
/// results file (when `output` is not empty), and the comparison.
struct WorstRun {
  WorstResult result;
  WorstComparison comparison;
};
WorstRun run_worst(const Experiment& e, WorstOptions o, std::int64_t sweep_trials,
                   const std::string& against, const std::string& output, bool force);

}  // namespace vsrobust
