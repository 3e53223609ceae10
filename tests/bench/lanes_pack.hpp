// Trials into the lane functions' arrays (lanes.hpp) and out of them, for the benchmark and the
// test: entry e of lane l of W lanes at a[e * W + l]; matrices row-major. Not included by the
// AVX2 instantiation (its object must define nothing but its entry points).
#pragma once

#include "lanes.hpp"
#include "vsrobust/geometry.hpp"
#include "vsrobust/homography.hpp"

namespace {  // (lanes.hpp's names are internal: so are these)
namespace lanes_pack {

using vsrobust::Matrix3d;
using vsrobust::Vector3d;

inline void put(double* a, int W, int l, int entry, const Matrix3d& M) {
  for (int k = 0; k < 9; ++k) a[(entry + k) * W + l] = M(k / 3, k % 3);
}
inline void put(double* a, int W, int l, int entry, const Vector3d& v) {
  for (int k = 0; k < 3; ++k) a[(entry + k) * W + l] = v(k);
}

/// Lane l of pose_update_zoh_soa's state of K lanes: R, x, v, w.
inline void put_pose(double* state, int K, int l, const Matrix3d& R, const Vector3d& x,
                     const Vector3d& v, const Vector3d& w) {
  put(state, K, l, 0, R);
  put(state, K, l, 9, x);
  put(state, K, l, 12, v);
  put(state, K, l, 15, w);
}

/// Lane l of homography_4pt_pair_soa's 2 K lanes: the prepared side and the moving points.
inline void put_homography(double* h, int W, int l, const vsrobust::HomographySource& x,
                           const vsrobust::PlanarPoints& y) {
  for (int j = 0; j < 4; ++j) {
    h[(kHu + j) * W + l] = y.u[j];
    h[(kHv + j) * W + l] = y.v[j];
  }
  put(h, W, l, kHX, x.to_basis);
  h[kHDetToBasis * W + l] = x.det_to_basis;
  h[kHConditioningSrc * W + l] = x.conditioning;
}

/// Lane l's result of homography_4pt_pair_soa.
inline vsrobust::HomographyEstimate homography_out(const double* h, int W, int l) {
  vsrobust::HomographyEstimate e;
  for (int k = 0; k < 9; ++k) e.G(k / 3, k % 3) = h[(kHG + k) * W + l];
  e.det = h[kHDet * W + l];
  e.conditioning = h[kHConditioning * W + l];
  return e;
}

}  // namespace lanes_pack
}  // namespace
