// PBVS and 2 1/2-D servoing from the homography decomposition: controller_decomposed.hpp.
#include "vsrobust/controller_decomposed.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "maths/elementary.hpp"

namespace vsrobust {

Vector3d plane_normal(const Points& x) {
  Vector3d c = Vector3d::Zero();
  for (int i = 0; i < x.size(); ++i) c += x[i];
  c /= x.size();
  Matrix3d scatter = Matrix3d::Zero();
  for (int i = 0; i < x.size(); ++i) scatter += (x[i] - c) * (x[i] - c).transpose();
  const Eigen::SelfAdjointEigenSolver<Matrix3d> es(scatter);
  const Vector3d n = es.eigenvectors().col(0);
  return n.dot(c) >= 0 ? n : Vector3d(-n);
}

Twist pbvs_twist(const Gains& g, const HomographyMotion& m) {
  Twist tw;
  tw.v = (g.k_v1 + g.k_v2) * m.t;            // v_c = -lambda R c*t_c = lambda d* t
  tw.omega = g.k_omega * theta_u_visp(m.R);  // omega_c = -lambda theta u(R')
  return tw;
}

Eigen::Matrix3d extended_interaction_omega(double x, double y) {
  Matrix3d L;
  L.topRows<2>() = interaction_matrix(x, y, 1.0).rightCols<3>();  // (x, y): (11)
  L.row(2) << -y, x, 0;                                           // d/dt log Z = (-y, x, 0) omega
  return L;
}

Twist two_half_d_twist(const Gains& g, const HomographyMotion& m, const Vector3d& m_hat_1,
                       const Vector3d& m_hat_1_star, double z_ratio, double z1_star_hat) {
  const double x = m_hat_1.x() / m_hat_1.z(), y = m_hat_1.y() / m_hat_1.z();
  const double x_star = m_hat_1_star.x() / m_hat_1_star.z(),
               y_star = m_hat_1_star.y() / m_hat_1_star.z();
  const Vector3d e_v(x - x_star, y - y_star,
                     elementary::log(z_ratio));  // (x - x*, y - y*, log Z/Z*)
  Twist tw;
  tw.omega = g.k_omega * theta_u_visp(m.R);  // omega_c = -lambda theta u(R')
  Matrix3d M;
  M << 1, 0, x, 0, 1, y, 0, 0, 1;  // L_v^-1 = -Z M
  // v_c = Z M (lambda_v e_v + L_omega omega_c), Z = z_ratio z1*, lambda_v z1* = K_v1 + K_v2
  tw.v = z_ratio * M *
         ((g.k_v1 + g.k_v2) * e_v + z1_star_hat * extended_interaction_omega(x, y) * tw.omega);
  return tw;
}

}  // namespace vsrobust

namespace vsrobust {

HomographyMotion decompose_frame(const ImageFrame& f, LawTrace* trace) {
  Points x_star(f.desired.m_hat_star.size());
  for (int i = 0; i < x_star.size(); ++i)
    x_star[i] = f.z_star[i] * f.desired.m_hat_star[i] / f.desired.m_hat_star[i].z();
  const HomographyDecomposition d = decompose_homography(f.H_hat);
  const int selected = select_by_normal(d, plane_normal(x_star));
  if (trace) {
    trace->decomposition = d;
    trace->selected = selected;
  }
  return d.solutions[selected];
}

std::vector<ControlLaw> decomposed_laws() {
  std::vector<ControlLaw> laws;
  ControlLaw p;
  p.name = "pbvs";
  p.version = "1";
  p.description =
      "Chaumette & Hutchinson 2006 PBVS on s = (c*t_c, theta u): v = (K_v1 + K_v2) t, omega = "
      "-K_omega theta u, (R, t = x_f / d*) from the Malis-Vargas decomposition of H_hat "
      "disambiguated by the taught plane's normal";
  p.image_based = true;
  p.axis_angle = true;
  p.twist = [](const ControlInput& in) {
    return pbvs_twist(in.gains, decompose_frame(in.image(), in.trace));
  };
  laws.push_back(p);
  ControlLaw h;
  h.name = "2half_d";
  h.version = "1";
  h.description =
      "Malis, Chaumette & Boudet 1999 2 1/2-D: omega = -K_omega theta u of the decomposed "
      "rotation, v from e_v = (x - x*, y - y*, log Z/Z*) of the regulated point with Z* its "
      "taught depth";
  h.image_based = true;
  h.axis_angle = true;
  h.twist = [](const ControlInput& in) {
    const ImageFrame& f = in.image();
    const Measurement& m = in.measurement;
    return two_half_d_twist(in.gains, decompose_frame(f, in.trace), m.m_hat_1, m.m_hat_1_star,
                            m.z_ratio, f.z_star[f.desired.regulated]);
  };
  laws.push_back(h);
  return laws;
}

}  // namespace vsrobust
