#pragma once
// What a trial is, below both the sweep and the boundary search: its inputs (sampled by
// sampling.hpp), the conditions (47)-(49) at those inputs, one closed loop, and the row of
// /trials that composes them. The column table (name, unit, type, description and the field
// of the row it reads) is declared once, in trial.cpp.
#include <atomic>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "vsrobust/conditions.hpp"
#include "vsrobust/sampling.hpp"
#include "vsrobust/simulator.hpp"

namespace vsrobust {

/// (47)-(49) at a trial's inputs, and what they are computed from.
struct TrialConditions {
  double at11 = 0, at12 = 0, at13 = 0, at22 = 0, at23 = 0;  // A_tilde (10)
  ConditionReport report;                                   // (47)-(49)
  double z1_star = 0, m1_star_norm = 0;                     // the true values, m and 1
  // The target's out-of-plane spread (scene.planar): the points' RMS distance to their best-fit
  // plane (plane_rms_distance), m, and that over their mean depth in the desired view.
  double target_plane_rms_m = 0, target_plane_rms_rel = 0;
  // Theorem 1 is for continuous time; under a zero-order hold the translation loop's step
  // factor is dt (K_v1 + K_v2) sigma_max(A~) / z1*, and the sampled loop is unstable well
  // before that reaches 2 whatever (47)-(49) say.
  double dt_gain = 0;
};

/// Boundary search ("sampler": "boundary"; NaN / 0 otherwise): the largest calibration
/// error s at which the loop was not unstable (boundary_outcome) and at which it converged,
/// and at which (47)-(49) held with the bounds and with the true values, and (47) alone.
struct BoundaryEdges {
  double empirical = std::numeric_limits<double>::quiet_NaN();  // not unstable
  double slow = std::numeric_limits<double>::quiet_NaN();       // converged within t_max
  double guaranteed_47 = std::numeric_limits<double>::quiet_NaN();
  double guaranteed = std::numeric_limits<double>::quiet_NaN();
  double guaranteed_true = std::numeric_limits<double>::quiet_NaN();
  double guaranteed_sum =
      std::numeric_limits<double>::quiet_NaN();  // the sharper condition, bounds
  double guaranteed_sum_true =
      std::numeric_limits<double>::quiet_NaN();  // the sharper condition, true values
  bool censored = false;  // not unstable up to max_error: the edge lies beyond it
  int runs = 0;           // closed loops the bisection used
};

/// The loop of trial inputs `in` under `controller` (the calibrated ideal measures with the true A,
/// A_tilde = I, and corrects the true lens): what simulate() runs and local_stability() linearises.
/// Under simulation.gain_protocol = "matched_local" a law other than the paper's runs at its
/// gains times the factor of match_decay_rate (the quaternion law's decay_rate_local on the same
/// trial as its target), written to *gain_scale when given (1 otherwise).
LoopSetup trial_setup(const Experiment& e, const TrialInputs& in, ControllerKind controller,
                      double* gain_scale = nullptr);

/// The loop linearised at its equilibrium over one camera frame (local_stability.hpp), noise
/// off: NaN where the trial did not run or the map could not be evaluated.
struct LocalColumns {
  double rho = std::numeric_limits<double>::quiet_NaN();         // spectral radius
  double decay_rate = std::numeric_limits<double>::quiet_NaN();  // -2 ln(rho) / T, 1/s
  double gain_scale = std::numeric_limits<double>::quiet_NaN();  // on the gains (gain_protocol)
};

/// The parallax of vanishing features at a finite distance (scene.vanishing_distance_m) at the
/// initial pose, noise off: what it adds to R_hat (14) and to the angle read from it (29).
/// 0 for directions (infinite distance); NaN where the trial did not run or a vanishing point is
/// at infinity in the image.
struct ParallaxColumns {
  double R_hat_bias = 0;      // ||R_hat - R_hat_inf||_F, R_hat_inf that of exact directions
  double angle_bias_deg = 0;  // theta_hat - theta_hat_inf, deg
};

/// One row of /trials: one trial with one controller.
struct TrialRow {
  std::int64_t trial = 0;
  ControllerKind controller = ControllerKind::quaternion;
  TrialInputs in;
  TrialConditions cond;
  RunResult run;
  BoundaryEdges edges;
  LocalColumns local;
  ParallaxColumns parallax;
  bool in_theorem_scope = false;  // see in_theorem_scope()
};

#define VSROBUST_COLUMN_TYPES(X) X(i64) X(i32) X(u8) X(f64)
VSROBUST_ENUM(ColumnType, VSROBUST_COLUMN_TYPES)
/// A column's stored type as NumPy and h5py name it ("int64", "int32", "uint8", "float64").
const char* column_dtype(ColumnType t);
struct Column {
  const char* name;
  const char* unit;
  ColumnType type;
  const char* description;
  int since;  // the results-format version that introduced the column
};
/// Every column of /trials, in file order.
const std::vector<Column>& trial_columns();
/// The index of a column by name, or -1.
int column_index(const std::string& name);
/// The names of an enum column's codes (index = code): status and controller; empty for the
/// others. JSON and CSV outputs print these names, as the HDF5 `names` attributes give them.
std::vector<std::string> column_code_names(const std::string& column);
/// A code of an enum column by name ("?" outside the list).
std::string column_code_name(const std::string& column, double code);
/// A row's value of a column as a double (for summaries, comparisons and MPI messages:
/// every column's values are exactly representable as doubles).
double column_value(const TrialRow& r, std::size_t column_index);
void set_column_value(TrialRow& r, std::size_t column_index, double value);

/// Theorem 1's scope (docs/theory.md): the paper's law (38), (41), in continuous time, with exact
/// pixels, no latency, a measurement every period, no saturation, exact extrinsics, one consistent
/// sign branch: no noise, no quantization, frame rate = control rate, latency 0, no saturation, no
/// extrinsic error, no lens (neither scene.distortion nor calibration.distortion), no rejected
/// frame, no sign flip, and dt_gain <= 1 (the sampled loop close to
/// the continuous one). Depths above delta_1 and visibility are assumptions too: a depth or fov
/// failure violates them (the summary reports those apart).
bool in_theorem_scope(const Experiment& e, const TrialRow& row);

/// What the boundary search reads from a closed loop at error s: converged, slow (a timeout
/// still decaying: is_censored), or unstable — diverged, lost, stuck (a timeout no longer
/// decaying), numerical, or a violated assumption (depth, fov, degenerate). One place decides
/// "unstable" (boundary_outcome).
enum class BoundaryOutcome { converged, slow, unstable };
BoundaryOutcome boundary_outcome(const TrialRow& row);

/// (47)-(49) at trial inputs (the conditions do not depend on the controller).
TrialConditions trial_conditions(const Experiment& e, const TrialInputs& in);

/// A row with the inputs and the conditions filled in, without simulating.
TrialRow condition_row(const Experiment& e, const TrialInputs& in);

/// One closed loop at the given inputs with one controller (the calibrated controller
/// measures with the true A). A failed trial is a status, never a throw.
TrialRow simulate_trial(const Experiment& e, const TrialInputs& in, ControllerKind controller,
                        Trajectory* trajectory = nullptr);

/// Rows of a block whose first trial is `first` (row j: trial first + j / nc, controller j % nc
/// of the experiment's nc controllers), without trajectories, into rows[j]: row after row
/// j = next_row++ while j < end (threads calling it at once share the counter), each
/// simulate_trial's row to the bit, with the runs stepped side by side in SIMD lanes where the
/// loop allows it (docs/performance.md, "The whole step in lanes"). Not for the boundary
/// sampler.
/// With `stop` set and true, no further row is drawn: the rows drawn (next_row - 1 and
/// below, up to end) are all finished when it returns.
void simulate_rows(const Experiment& e, const TrialSampler& sampler, std::int64_t first,
                   std::atomic<std::int64_t>& next_row, std::int64_t end, TrialRow* rows,
                   const std::atomic<bool>* stop = nullptr);

/// Trial k as the sweep runs it: one closed loop at the sampled inputs, or, for the boundary
/// sampler, the bisection along trial k's direction (the row then describes the trial at its
/// empirical edge).
TrialRow run_trial(const Experiment& e, const TrialSampler& sampler, std::int64_t k,
                   Trajectory* trajectory = nullptr,
                   ControllerKind controller = ControllerKind::quaternion);

}  // namespace vsrobust
