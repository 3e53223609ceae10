#include "vsrobust/controller.hpp"

#include <Eigen/SVD>
#include <cmath>
#include <deque>
#include <limits>
#include <mutex>
#include <stdexcept>

#include "maths/eigenvalues.hpp"
#include "maths/elementary.hpp"
#include "maths/step_kernel.hpp"
#include "vsrobust/controller_decomposed.hpp"

namespace vsrobust {

// The paper's law: step_kernel.hpp's arithmetic, the same the loop and its lanes run.
Vector3d translation_error_estimate(double z_ratio, const Vector3d& m_hat_1,
                                    const Vector3d& m_hat_1_star) {
  const double ms[3] = {m_hat_1_star.x(), m_hat_1_star.y(), m_hat_1_star.z()};
  double e[3];
  translation_error_estimate_of(z_ratio, m_hat_1.x(), m_hat_1.y(), m_hat_1.z(), ms, e);  // (42)
  return Vector3d(e[0], e[1], e[2]);
}

Vector3d angular_velocity(const Gains& g, const Vector3d& q_hat_v) {
  const double q[3] = {q_hat_v.x(), q_hat_v.y(), q_hat_v.z()};
  double w[3];
  angular_velocity_of(-g.k_omega, q, w);  // (38)
  return Vector3d(w[0], w[1], w[2]);
}

Vector3d angular_velocity_axis_angle(const Gains& g, double theta_hat, const Vector3d& u_hat) {
  const double u[3] = {u_hat.x(), u_hat.y(), u_hat.z()};
  double w[3];
  angular_velocity_axis_angle_of(-g.k_omega, theta_hat, u, w);
  return Vector3d(w[0], w[1], w[2]);
}

Vector3d linear_velocity(const Gains& g, const Vector3d& e_hat) {
  const double e[3] = {e_hat.x(), e_hat.y(), e_hat.z()};
  double v[3];
  linear_velocity_of(g.k_v1 + g.k_v2, e, v);  // (41)
  return Vector3d(v[0], v[1], v[2]);
}

Vector3d theta_u_visp(const Eigen::Matrix3d& R) {
  constexpr double kMinimum = 1e-4;     // vpThetaUVector::minimum
  constexpr double kAngMinSinc = 1e-8;  // vpMath::ang_min_sinc
  constexpr double kEps = std::numeric_limits<double>::epsilon();
  auto sign = [](double x) { return std::abs(x) < kEps ? 0 : (x < 0 ? -1 : 1); };  // vpMath::sign
  const double s = std::sqrt((R(1, 0) - R(0, 1)) * (R(1, 0) - R(0, 1)) +
                             (R(2, 0) - R(0, 2)) * (R(2, 0) - R(0, 2)) +
                             (R(2, 1) - R(1, 2)) * (R(2, 1) - R(1, 2))) /
                   2.0;
  const double c = (R(0, 0) + R(1, 1) + R(2, 2) - 1.0) / 2.0;
  const double theta = elementary::atan2(s, c);
  if (1 + c > kMinimum) {
    const double sinc = std::abs(theta) < kAngMinSinc ? 1.0 - theta * theta / 6.0 : s / theta;
    return Vector3d(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1)) / (2.0 * sinc);
  }
  // theta near pi: the axis from the symmetric part.
  double x = R(0, 0) - c > kEps ? std::sqrt((R(0, 0) - c) / (1 - c)) : 0.0;
  double y = R(1, 1) - c > kEps ? std::sqrt((R(1, 1) - c) / (1 - c)) : 0.0;
  double z = R(2, 2) - c > kEps ? std::sqrt((R(2, 2) - c) / (1 - c)) : 0.0;
  if (x > y && x > z) {
    if (R(2, 1) - R(1, 2) < 0) x = -x;
    if (sign(x) * sign(y) != sign(R(0, 1) + R(1, 0))) y = -y;
    if (sign(x) * sign(z) != sign(R(0, 2) + R(2, 0))) z = -z;
  } else if (y > z) {
    if (R(0, 2) - R(2, 0) < 0) y = -y;
    if (sign(y) * sign(x) != sign(R(1, 0) + R(0, 1))) x = -x;
    if (sign(y) * sign(z) != sign(R(1, 2) + R(2, 1))) z = -z;
  } else {
    if (R(1, 0) - R(0, 1) < 0) z = -z;
    if (sign(z) * sign(x) != sign(R(2, 0) + R(0, 2))) x = -x;
    if (sign(z) * sign(y) != sign(R(2, 1) + R(1, 2))) y = -y;
  }
  return theta * Vector3d(x, y, z);
}

Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& R_hat) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R_hat, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d U = svd.matrixU();
  if ((U * svd.matrixV().transpose()).determinant() < 0) U.col(2) = -U.col(2);
  return U * svd.matrixV().transpose();
}

void detail::theta_u_of(const double* R_hat, int K, int l, bool nearest, double* theta_u) {
  Eigen::Matrix3d R;
  for (int k = 0; k < 9; ++k) R(k / 3, k % 3) = R_hat[k * K + l];
  const Vector3d tu = theta_u_visp(nearest ? nearest_rotation(R) : R);
  for (int i = 0; i < 3; ++i) theta_u[i * K + l] = tu(i);
}

Vector3d vee_skew_part(const Eigen::Matrix3d& B) {
  return 0.5 * Vector3d(B(2, 1) - B(1, 2), B(0, 2) - B(2, 0), B(1, 0) - B(0, 1));
}

double min_real_eigenvalue(const Eigen::Matrix3d& N) { return eigenvalues(N).real().minCoeff(); }

Eigen::Matrix3d thetau_linearisation(const Eigen::Matrix3d& A_tilde) {
  const Eigen::Matrix3d A_tilde_inv = A_tilde.inverse();
  Eigen::Matrix3d M;
  for (int i = 0; i < 3; ++i)
    M.col(i) = vee_skew_part(A_tilde * skew(Vector3d::Unit(i)) * A_tilde_inv);
  return M;
}

const ImageFrame& ControlInput::image() const {
  if (frame == nullptr)
    throw std::logic_error(
        "ControlInput::image(): the law reads the image frame but does not set "
        "ControlLaw::image_based");
  return *frame;
}

const LawOptions& ControlInput::law_options() const {
  static const LawOptions defaults;
  return options != nullptr ? *options : defaults;
}

Eigen::Matrix<double, 2, 6> interaction_matrix(double x, double y, double Z) {
  Eigen::Matrix<double, 2, 6> L;
  L << -1.0 / Z, 0.0, x / Z, x * y, -(1.0 + x * x), y,  // (11)
      0.0, -1.0 / Z, y / Z, 1.0 + y * y, -x * y, -x;
  return L;
}

Twist ibvs_twist(const ImageFrame& frame, double lambda, IbvsInteraction interaction) {
  // v_c = -lambda L_hat^+ e (5), e = s - s* (1), L_hat^+ = (L' L)^-1 L' accumulated point by point
  // on fixed-size 6x6 and 6x1 sums (no 2N x 6 matrix, no allocation).
  using Vector6d = Eigen::Matrix<double, 6, 1>;
  Eigen::Matrix<double, 6, 6> LtL = Eigen::Matrix<double, 6, 6>::Zero();
  Vector6d Lte = Vector6d::Zero();
  for (int i = 0; i < frame.m_hat.size(); ++i) {
    const Vector3d& s = frame.m_hat[i];
    const Vector3d s_star = frame.desired.m_hat_star[i] / frame.desired.m_hat_star[i].z();
    const Eigen::Vector2d e(s.x() - s_star.x(), s.y() - s_star.y());  // (1)
    // L_e at s and the estimated depths; L_e* at s* and z_i*; their mean.
    const Eigen::Matrix<double, 2, 6> L =
        interaction == IbvsInteraction::current ? interaction_matrix(s.x(), s.y(), frame.depth(i))
        : interaction == IbvsInteraction::desired
            ? interaction_matrix(s_star.x(), s_star.y(), frame.z_star[i])
            : Eigen::Matrix<double, 2, 6>(
                  0.5 * (interaction_matrix(s.x(), s.y(), frame.depth(i)) +
                         interaction_matrix(s_star.x(), s_star.y(), frame.z_star[i])));
    LtL.noalias() += L.transpose() * L;
    Lte.noalias() += L.transpose() * e;
  }
  const Vector6d twist = -lambda * LtL.ldlt().solve(Lte);  // (5)
  Twist t;
  t.v = twist.head<3>();
  t.omega = twist.tail<3>();
  return t;
}

Homography2dError homography_2d_error(const Matrix3d& H_hat, const Vector3d& m_hat_star) {
  Homography2dError e;
  e.e_nu = H_hat * m_hat_star - m_hat_star;  // e_nu = (H - I) m*
  e.e_omega = 2.0 * vee_skew_part(H_hat);    // [e_omega]x = H - H'
  return e;
}

namespace {
// The built-in laws, declared once; their order is their id (ControllerKind).
std::deque<ControlLaw> builtin_laws() {
  std::deque<ControlLaw> laws;
  ControlLaw q;
  q.name = "quaternion";
  q.version = "1";
  q.description =
      "the paper's (38), omega_c = -K_omega q_hat_v, and (41), v_c = (K_v1 + K_v2) e_hat";
  q.paper_law = true;
  q.local_decay = [](const Eigen::Matrix3d& A_tilde) {
    return min_real_eigenvalue(A_tilde) > 0 ? 0.5 : -0.5;  // q_hat_v = q_v on A~'s slowest axis
  };
  laws.push_back(q);
  ControlLaw a;
  a.name = "axis_angle";
  a.version = "1";
  a.description =
      "[21]: omega_c = -K_omega theta_hat u_hat, theta_hat = 2 atan2(||q_hat_v||, q_hat0) and the "
      "axis of (29) with the sign policy; (41)";
  a.axis_angle = true;
  // theta_hat u_hat = 2 q_hat_v near the goal: twice (38)'s rate.
  a.local_decay = [](const Eigen::Matrix3d& A_tilde) {
    return min_real_eigenvalue(A_tilde) > 0 ? 1.0 : -1.0;
  };
  a.omega = [](const ControlInput& in) -> Vector3d {
    return angular_velocity_axis_angle(
        in.gains, rotation_angle_of(in.q_hat.half_chord, in.q_hat.q0), in.u_hat);
  };
  laws.push_back(a);
  ControlLaw c = q;
  c.name = "calibrated_quaternion";
  c.description = "the paper's law measured with the true A (A_tilde = I): the ideal";
  c.calibrated = true;
  c.paper_law = false;
  laws.push_back(c);
  ControlLaw t;
  t.name = "axis_angle_thetau";
  t.version = "1";
  t.description =
      "omega_c = -K_omega theta u with theta u extracted from R_hat as ViSP's vpThetaUVector does "
      "for a "
      "rotation matrix (its own sign, its own branch near pi); (41)";
  t.axis_angle = true;
  // ViSP's convention is R = exp([theta u]x); R_hat here maps F* to F as R = exp(-theta [u]x) (21),
  // so the practitioner's theta u is minus the (21) axis times the angle.
  t.omega = [](const ControlInput& in) -> Vector3d {
    return in.gains.k_omega * theta_u_visp(in.measurement.R_hat);
  };
  t.local_decay = [](const Eigen::Matrix3d& A_tilde) {
    return min_real_eigenvalue(thetau_linearisation(A_tilde));
  };
  laws.push_back(t);
  ControlLaw o = t;
  o.name = "thetau_orthonormal";
  o.version = "1";
  o.description =
      "omega_c = -K_omega theta u with theta u extracted as axis_angle_thetau does from the "
      "rotation nearest R_hat (its SVD polar factor, det +1); (41)";
  o.omega = [](const ControlInput& in) -> Vector3d {
    return in.gains.k_omega * theta_u_visp(nearest_rotation(in.measurement.R_hat));
  };
  laws.push_back(o);
  ControlLaw i;
  i.name = "ibvs";
  i.version = "1";
  i.description =
      "Chaumette & Hutchinson 2006: [v; omega] = -lambda L_hat^+ (s - s*) (5), (11) on the N "
      "points' normalised coordinates computed with A_hat, lambda = K_omega / 2, L_hat by "
      "ibvs.interaction";
  i.image_based = true;
  i.twist = [](const ControlInput& in) {
    return ibvs_twist(in.image(), 0.5 * in.gains.k_omega, in.law_options().ibvs_interaction);
  };
  laws.push_back(i);
  ControlLaw h;
  h.name = "homography_2d";
  h.version = "1";
  h.description =
      "Benhimane & Malis 2007: from H_hat without decomposition, v = (K_v1 + K_v2) e_nu, "
      "e_nu = (H_hat - I) m_hat_1*, omega = (K_omega / 4) e_omega, [e_omega]x = H_hat - H_hat'";
  h.image_based = true;
  h.twist = [](const ControlInput& in) {
    const ImageFrame& f = in.image();
    const Homography2dError e = homography_2d_error(f.H_hat, f.desired.m_hat_1_star);
    Twist t;
    t.v = (in.gains.k_v1 + in.gains.k_v2) * e.e_nu;
    t.omega = (0.25 * in.gains.k_omega) * e.e_omega;
    return t;
  };
  laws.push_back(h);
  for (ControlLaw& l : decomposed_laws()) laws.push_back(std::move(l));  // pbvs, 2half_d
  return laws;
}

struct Registry {
  std::mutex mutex;
  std::deque<ControlLaw> laws = builtin_laws();  // a deque: references stay valid as laws are added
};
Registry& registry() {
  static Registry r;
  return r;
}
}  // namespace

ControllerKind register_control_law(ControlLaw law) {
  Registry& r = registry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  if (law.name.empty()) throw std::invalid_argument("a control law needs a name");
  if (law.version.empty())
    throw std::invalid_argument("control law \"" + law.name + "\" needs a version string");
  for (const ControlLaw& l : r.laws)
    if (l.name == law.name)
      throw std::invalid_argument("a control law named \"" + law.name + "\" is registered already");
  r.laws.push_back(std::move(law));
  return static_cast<ControllerKind>(r.laws.size() - 1);
}

ControllerKind register_foreign_control_law(const std::string& name, const std::string& version) {
  Registry& r = registry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  if (name.empty()) throw std::invalid_argument("a control law needs a name");
  for (std::size_t i = 0; i < r.laws.size(); ++i)
    if (r.laws[i].name == name) return static_cast<ControllerKind>(i);
  ControlLaw law;
  law.name = name;
  law.version = version;
  law.description = "registered by the program that wrote the results file (not in this program)";
  law.foreign = true;
  r.laws.push_back(std::move(law));
  return static_cast<ControllerKind>(r.laws.size() - 1);
}

const ControlLaw& control_law(ControllerKind id) {
  Registry& r = registry();
  const auto i = static_cast<std::size_t>(id);
  if (i >= r.laws.size()) throw std::out_of_range("no control law with code " + std::to_string(i));
  return r.laws[i];
}

std::vector<std::string> control_law_names() {
  Registry& r = registry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<std::string> names;
  for (const ControlLaw& l : r.laws) names.push_back(l.name);
  return names;
}

template <>
const char* name_of<ControllerKind>(ControllerKind value) {
  const auto i = static_cast<std::size_t>(value);
  Registry& r = registry();
  return i < r.laws.size() ? r.laws[i].name.c_str() : "?";
}

std::string controller_name(int code) { return name_of(static_cast<ControllerKind>(code)); }

template <>
std::optional<ControllerKind> enum_from_name<ControllerKind>(std::string_view name) {
  Registry& r = registry();
  for (std::size_t i = 0; i < r.laws.size(); ++i)
    if (r.laws[i].name == name) return static_cast<ControllerKind>(i);
  return std::nullopt;
}

template <>
std::vector<std::string> enum_names<ControllerKind>() {
  return control_law_names();
}

}  // namespace vsrobust
