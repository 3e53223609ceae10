// The eigenvalues (and eigenvectors) of a general real matrix: Eigen's EigenSolver, instantiated
// once, in eigenvalues.cpp. Its templates cost about 10 s of compile time in each file that
// instantiates them, at any optimisation level (docs/ci.md); these are its only callers'
// entry points. The results are EigenSolver's own, bit for bit.
#pragma once

#include <Eigen/Core>
#include <complex>
#include <optional>

namespace vsrobust {

// EigenSolver<Matrix3d>(M, false).eigenvalues().
Eigen::Vector3cd eigenvalues(const Eigen::Matrix3d& M);

// EigenSolver<Matrix3d>(M) (with eigenvectors): the values and the unit eigenvectors (columns).
struct EigenDecomposition3 {
  Eigen::Vector3cd values;
  Eigen::Matrix3cd vectors;
};
EigenDecomposition3 eigen_decomposition(const Eigen::Matrix3d& M);

// EigenSolver<MatrixXd>(M, false).eigenvalues(); nullopt where its QR iteration did not
// converge (info() != Success).
std::optional<Eigen::VectorXcd> eigenvalues(const Eigen::MatrixXd& M);

}  // namespace vsrobust
