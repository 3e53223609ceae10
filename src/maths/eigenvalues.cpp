#include "maths/eigenvalues.hpp"

#include <Eigen/Eigenvalues>

namespace vsrobust {

Eigen::Vector3cd eigenvalues(const Eigen::Matrix3d& M) {
  return Eigen::EigenSolver<Eigen::Matrix3d>(M, /*computeEigenvectors=*/false).eigenvalues();
}

EigenDecomposition3 eigen_decomposition(const Eigen::Matrix3d& M) {
  const Eigen::EigenSolver<Eigen::Matrix3d> es(M);
  return {es.eigenvalues(), es.eigenvectors()};
}

std::optional<Eigen::VectorXcd> eigenvalues(const Eigen::MatrixXd& M) {
  const Eigen::EigenSolver<Eigen::MatrixXd> es(M, /*computeEigenvectors=*/false);
  if (es.info() != Eigen::Success) return std::nullopt;
  return es.eigenvalues();
}

}  // namespace vsrobust
