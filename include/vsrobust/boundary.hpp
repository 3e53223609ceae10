#pragma once
// Boundary search ("sampler": "boundary"): for trial k, a direction in calibration-error space
// (or one named parameter), and bisection on the error size s for
//  - the largest s at which the loop converges within t_max (edge_slow: beyond it the loop is
//    slow, a timeout still decaying, or unstable),
//  - the largest s at which the loop is not unstable (empirical edge: converged or still
//    decaying; the first unstable point lies within tol above it), and
//  - the largest s at which (47)-(49) still hold, with the bounds and with the true values
//    (guaranteed edges), and where (47) alone holds (closed form, lambda0_edge),
// each to the stated tolerance, assuming one crossing on [0, max_error] (the first failure
// from s = 0 is bracketed). Their ratio says how conservative Theorem 1 is in that direction.
// This header holds the geometry of the search and the bisection; the trial layer
// (trial.hpp, run_trial) runs it.
#include <cstdint>
#include <optional>

#include "vsrobust/sampling.hpp"

namespace vsrobust {

/// Trial k's inputs at error size s along its direction.
TrialInputs boundary_inputs(const Experiment& e, const TrialInputs& base, std::int64_t k, double s);

/// The largest admissible s (A_tilde must keep a positive diagonal), below max_error.
double boundary_limit(const Experiment& e, std::int64_t k);

/// Trial k's direction as the matrix D of A_tilde = I + s D (A_tilde(1,1), (1,2), (1,3),
/// (2,2), (2,3) of the unit direction; row 3 zero); none for alpha_scale, whose A_tilde is not
/// linear in s.
std::optional<Matrix3d> boundary_direction(const Experiment& e, std::int64_t k);

/// The (47) edge along D: the smallest s > 0 with lambda0(I + s D) = 0. sym(I + s D) =
/// I + s sym(D), so lambda0(I + s D) = 1 + s lambda_min(sym D) for s >= 0, which reaches 0 at
/// s = -1 / lambda_min(sym D) when lambda_min(sym D) < 0; otherwise (47) holds for every
/// s >= 0 and the edge is +inf.
double lambda0_edge(const Matrix3d& D);

/// Bisection for the largest s in [lo, hi] with pred(s) true (one crossing): lo if pred(lo)
/// fails; hi, and censored, if pred(hi) holds.
template <class Pred>
double largest_true(Pred pred, double lo, double hi, double tol, int& evaluations, bool& censored) {
  censored = false;
  ++evaluations;
  if (!pred(lo)) return lo;
  ++evaluations;
  if (pred(hi)) {
    censored = true;  // holds over the whole range: the edge is beyond max_error
    return hi;
  }
  while (hi - lo > tol) {
    const double mid = 0.5 * (lo + hi);
    ++evaluations;
    (pred(mid) ? lo : hi) = mid;
  }
  return lo;
}
/// The same from lo = 0.
template <class Pred>
double largest_true(Pred pred, double hi, double tol, int& evaluations, bool& censored) {
  return largest_true(pred, 0.0, hi, tol, evaluations, censored);
}

}  // namespace vsrobust
