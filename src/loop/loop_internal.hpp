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

/// The bad-frame policy (SimulationOptions::bad_frame) on a frame rejected for `why`, for
/// observe() and each lane of the lanes' step alike: with fail the run ends (Status::numerical
/// where the frame was not finite, else degenerate); otherwise the frame counts in
/// frames_rejected and in the run of consecutive rejections (and its longest), more than
/// max_rejected_frames in a row ends the run (lost), and with zero the command is zeroed
/// (zero_command). Returns the Status that ends the run, as an int, or -1. (Not inline: the
/// lanes' AVX2 object calls it by its external name.)
int rejected_frame(BadFramePolicy policy, Rejection why, int max_rejected_frames,
                   std::uint64_t& frames_rejected, int& rejected_run, int& max_rejected_run,
                   bool& zero_command);

/// One set's homography by its method, as measure_image estimates it where the two sets are not
/// both the paper's four with the minimal solution: set 0 the vanishing points
/// (view.vanishing_method), 1 the target points (view.targets_method), minimal or dlt, on their
/// n normalised points (u_i, v_i); G row-major. view is a `const DesiredView*`: the lanes call
/// it lane by lane, the AVX2 object by its external name and without the type, whose Eigen
/// members are aligned to 32 bytes there and to 16 in the baseline's objects (UBSan's
/// alignment check, sanitize.sh).
void homography_of_set(const void* view, int set, const double* u, const double* v, int n,
                       double (&G)[9], double& det, double& conditioning);

}  // namespace vsrobust::detail
