#pragma once
// calibration.covariance (docs/calibration.md, "Correlated uncertainties"): a covariance matrix
// over some of calibration.from's nine parameters (fx, fy, cx, cy, skew, k1, k2, p1, p2), its
// rules, and the correlated draw of the true camera. Each named parameter keeps its marginal
// Gaussian (the file's value, sd = std_scale sqrt(Sigma_ii), truncated at 6 sd): a sampled
// dimension drawn as the independent path draws it, whose standard normal z_i = (x_i - mu_i) /
// sd_i the draw then correlates, x_i = mu_i + sd_i (C^1/2 z)_i with C^1/2 the symmetric square
// root of the correlation matrix C = D^-1 Sigma D^-1, D = diag(sqrt(Sigma_ii)).
#include <string>
#include <vector>

#include "vsrobust/experiment.hpp"
#include "vsrobust/sampling.hpp"

namespace vsrobust {

/// Symmetric within this of sqrt(Sigma_ii Sigma_jj), and the correlation matrix's eigenvalues
/// >= minus this: a matrix printed to 7 significant digits passes, a wrong one does not
/// (relative: the entries' units differ, px^2 for the camera, 1 for the lens).
inline constexpr double kCovarianceTolerance = 1e-6;

/// The square root of a covariance's correlation matrix over its parameters of positive
/// variance (a variance of 0 is a parameter not drawn).
struct CorrelationRoot {
  std::vector<int> parameters;  // indices into kCalibrationParameters, those with Sigma_ii > 0
  std::vector<double> root;     // C^1/2, row-major, negative eigenvalues (rounding) set to 0
  double min_eigenvalue = 1;    // C's smallest eigenvalue (before that)
};
CorrelationRoot correlation_root(const CalibrationSpec::Covariance& c);

/// Throws ConfigError naming path (".../covariance"), the entry, its value and the rule the
/// matrix breaks: its size against the parameters, finite entries, variances >= 0, symmetry,
/// a zero variance's row zero, every correlation in [-1, 1], positive semi-definite
/// (kCovarianceTolerance).
void check_covariance(const CalibrationSpec::Covariance& c, const std::string& path);

/// With calibration.covariance: the named parameters of `in` (drawn independently from their
/// marginals by the sampled-parameter table) correlated as above, each clamped to its
/// marginal's 6-sd range (parameters and root: a CorrelationRoot's). Without one, `in` is left
/// as it is.
void correlate_calibration(const Experiment& e, const std::vector<int>& parameters,
                           const std::vector<double>& root, TrialInputs& in);

}  // namespace vsrobust
