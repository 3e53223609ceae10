// calibration.covariance: its rules and the correlated draw (calibration_covariance.hpp).
#include "experiment/calibration_covariance.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "experiment/experiment_archive.hpp"
#include "experiment/sampled_parameters.hpp"

namespace vsrobust {

namespace {
double entry(const CalibrationSpec::Covariance& c, std::size_t i, std::size_t j) {
  return c.matrix[i * c.parameters.size() + j];
}
const char* name_of(const CalibrationSpec::Covariance& c, std::size_t i) {
  return kCalibrationParameters[static_cast<std::size_t>(c.parameters[i])];
}
// The sampled parameter (its column) that draws calibration parameter i of
// kCalibrationParameters: camera_fx ... camera_skew, distortion_k1 ... distortion_p2.
const SampledParameter& drawn_by(int i) {
  const std::string name = std::string(i < 5 ? "camera_" : "distortion_") +
                           kCalibrationParameters[static_cast<std::size_t>(i)];
  for (const SampledParameter& q : sampled_parameters())
    if (name == q.name) return q;
  throw std::logic_error("calibration.covariance: no sampled parameter " + name);
}
}  // namespace

CorrelationRoot correlation_root(const CalibrationSpec::Covariance& c) {
  CorrelationRoot r;
  std::vector<std::size_t> at;  // the positive variances' rows
  for (std::size_t i = 0; i < c.parameters.size(); ++i)
    if (entry(c, i, i) > 0) {
      at.push_back(i);
      r.parameters.push_back(c.parameters[i]);
    }
  const auto n = static_cast<Eigen::Index>(at.size());
  if (n == 0) return r;
  Eigen::MatrixXd C(n, n);  // C = D^-1 Sigma D^-1 of the symmetric part of Sigma
  for (Eigen::Index a = 0; a < n; ++a)
    for (Eigen::Index b = 0; b < n; ++b) {
      const std::size_t i = at[static_cast<std::size_t>(a)], j = at[static_cast<std::size_t>(b)];
      C(a, b) = a == b ? 1.0
                       : 0.5 * (entry(c, i, j) + entry(c, j, i)) /
                             (std::sqrt(entry(c, i, i)) * std::sqrt(entry(c, j, j)));
    }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(C);
  const Eigen::VectorXd lambda = eig.eigenvalues();
  r.min_eigenvalue = lambda.minCoeff();
  const Eigen::MatrixXd& V = eig.eigenvectors();
  const Eigen::MatrixXd root =
      V * lambda.cwiseMax(0.0).cwiseSqrt().asDiagonal() * V.transpose();  // C^1/2 C^1/2 = C
  r.root.resize(static_cast<std::size_t>(n * n));
  for (Eigen::Index a = 0; a < n; ++a)
    for (Eigen::Index b = 0; b < n; ++b) r.root[static_cast<std::size_t>(a * n + b)] = root(a, b);
  return r;
}

void check_covariance(const CalibrationSpec::Covariance& c, const std::string& path) {
  const std::size_t n = c.parameters.size();
  auto at = [&](std::size_t i, std::size_t j) {
    return path + "/matrix/" + std::to_string(i) + "/" + std::to_string(j);
  };
  for (std::size_t i = 0; i < n; ++i)
    if (!(entry(c, i, i) >= 0))
      decl::fail(at(i, i), entry(c, i, i),
                 std::string("must be >= 0 (the variance of ") + name_of(c, i) + ")");
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const double scale = std::sqrt(entry(c, i, i)) * std::sqrt(entry(c, j, j));
      if (std::abs(entry(c, i, j) - entry(c, j, i)) > kCovarianceTolerance * scale)
        decl::fail(at(i, j), entry(c, i, j),
                   "must equal " + at(j, i) + " = " + decl::fmt(entry(c, j, i)) + " within " +
                       decl::fmt(kCovarianceTolerance) +
                       " sqrt(Sigma_ii Sigma_jj) = " + decl::fmt(kCovarianceTolerance * scale) +
                       " (a covariance matrix is symmetric)");
    }
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j)
      if (j != i && entry(c, i, i) == 0 && entry(c, i, j) != 0)
        decl::fail(at(i, j), entry(c, i, j),
                   std::string("must be 0: the variance of ") + name_of(c, i) +
                       " is 0 (positive semi-definite: |Sigma_ij| <= sqrt(Sigma_ii Sigma_jj))");
  // Every 2 x 2 principal minor >= 0: a correlation in [-1, 1] (which also keeps C finite).
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const double bound = std::sqrt(entry(c, i, i)) * std::sqrt(entry(c, j, j));
      if (std::abs(entry(c, i, j)) > (1 + kCovarianceTolerance) * bound)
        decl::fail(at(i, j), entry(c, i, j),
                   "must be at most sqrt(Sigma_ii Sigma_jj) = " + decl::fmt(bound) +
                       " in magnitude (positive semi-definite: the correlation of " +
                       name_of(c, i) + " and " + name_of(c, j) + " in [-1, 1])");
    }
  const CorrelationRoot r = correlation_root(c);
  if (!(r.min_eigenvalue >= -kCovarianceTolerance)) {
    decl::json m = decl::json::array();
    for (std::size_t i = 0; i < n; ++i) {
      m.push_back(decl::json::array());
      for (std::size_t j = 0; j < n; ++j) m.back().push_back(entry(c, i, j));
    }
    decl::fail(path + "/matrix", m,
               "must be positive semi-definite: its correlation matrix has the eigenvalue " +
                   decl::fmt(r.min_eigenvalue) + " < -" + decl::fmt(kCovarianceTolerance));
  }
}

void correlate_calibration(const Experiment& e, const std::vector<int>& parameters,
                           const std::vector<double>& root, TrialInputs& in) {
  const std::size_t n = parameters.size();
  if (!e.calibration.covariance.given() || n == 0) return;
  // The independent draws' standard normals, z_i = (x_i - mu_i) / sd_i, each in [-6, 6].
  std::vector<double> z(n);
  std::vector<const SampledParameter*> q(n);
  for (std::size_t a = 0; a < n; ++a) {
    q[a] = &drawn_by(parameters[a]);
    const Distribution& d = q[a]->distribution(e);
    if (!d.sampled()) return;  // std_scale 0: nothing is drawn
    z[a] = (q[a]->load(in) - d.mean) / d.sd;
  }
  for (std::size_t a = 0; a < n; ++a) {
    const Distribution& d = q[a]->distribution(e);
    double w = 0;  // (C^1/2 z)_a
    for (std::size_t b = 0; b < n; ++b) w += root[a * n + b] * z[b];
    q[a]->store(in, std::clamp(d.mean + d.sd * w, d.min, d.max));
  }
}

}  // namespace vsrobust
