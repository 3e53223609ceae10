#pragma once
// Helpers of the closed loop's measurement that its scalar code (estimator.cpp, simulator.cpp),
// its SIMD lanes (lanes_step.hpp) and their tests share; not public API.
#include <cstdint>

#include "vsrobust/estimator.hpp"
#include "vsrobust/geometry.hpp"
#include "vsrobust/simulator.hpp"

namespace vsrobust::detail {

/// x^(-1/3) within one ulp, without a division and several times faster than 1 / std::cbrt
/// (the scale of R_hat in measure_image; estimator.cpp).
double inverse_cbrt(double x);

/// |w_z| <= 1e-12 ||w||: the vanishing point whose image is w lies at infinity in the image
/// (observe(); simulator.cpp).
bool at_infinity_of(const Vector3d& w);

/// One set's homography by its method, as measure_image estimates it where the two sets are not
/// both the paper's four with the minimal solution: set 0 the vanishing points
/// (view.vanishing_method), 1 the target points (view.targets_method), minimal or dlt, on their
/// n normalised points (u_i, v_i); G row-major; det where it is not null. The arrays are the
/// lanes' own, of K lanes: entry j of lane l at j * K + l. view is a `const DesiredView*`: the
/// lanes call it lane by lane, the AVX2 object by its external name and without the type, whose
/// Eigen members are aligned to 32 bytes there and to 16 in the baseline's objects (UBSan's
/// alignment check, sanitize.sh).
void homography_of_set(const void* view, int set, const double* u, const double* v, int n, int K,
                       int l, double* G, double* det, double* conditioning);

/// The law's twist at a good frame (observe(), SPEC §3): control_commands with the image-based
/// view of the frame (ImageFrame: the pixels p, p_v it was measured from, m_hat, H_hat) for a
/// law with image_based, counting a decomposed frame and its switch of solution (LoopState's
/// decomposed_frames, decomposition_switches, n_selected); without the frame for the others.
/// For observe() and, through law_twist_lane, each lane of a law the lanes do not write out.
Twist law_twist(const LoopSetup& L, const Measurement& m, const QuaternionEstimate& qh,
                const Vector3d& u, double t, const PixelSet& p, const PixelSet& p_v,
                const Matrix3d& H_hat, std::uint64_t& decomposed_frames,
                std::uint64_t& decomposition_switches, Vector3d& n_selected);

/// The lanes' frames for law_twist, in their own arrays of K lanes (entry j of a quantity for
/// lane l at j * K + l; matrices row-major): the measurement (m_hat_1 = (u, v, 1); m_hat_1* is
/// the setup's), the quaternion estimate, the applied axis u, G_p and t det_v, mu' of
/// H_hat = G_p t det_v / mu', the pixels (u, v, z) of the target points and the vanishing
/// points, the step k (t = k dt); the decomposition's counters in and out (a lane's at l, n
/// selected's at i * K + l); the twist out.
struct LaneLaw {
  int K, n_p, n_v;
  const double *R_hat, *z_ratio, *m_hat_1, *conditioning;
  const double *q0, *half_chord, *u_plus, *sign_strength, *u;
  const double *G_p, *t_det_v, *mu_prime;
  const double *p[3], *p_v[3];
  const std::uint64_t* k;
  double dt;
  std::uint64_t *decomposed_frames, *decomposition_switches;
  double *n_selected, *v, *w;
};

/// law_twist for lane l of x; setup is its `const LoopSetup*` (not the type in the lanes' AVX2
/// object: see homography_of_set). Not inline: the AVX2 object calls it by its external name.
void law_twist_lane(const void* setup, const LaneLaw& x, int l);

}  // namespace vsrobust::detail
