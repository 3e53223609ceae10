#pragma once
// The four-point homography as it was before issue 18 (T^-1 B(T y) to_basis, the inverse of T
// applied to B's rows): the reference for the closed form, shared by the homography and the
// estimator tests, which must agree with it to a few ulp.
#include <algorithm>
#include <array>

#include "vsrobust/homography.hpp"

namespace vsrobust::test {

inline HomographyEstimate reference_homography_4pt(const HomographySource& x,
                                                   const std::array<Vector3d, 4>& y) {
  const Matrix3d Ty = hartley_normalisation(y);
  const double s = Ty(0, 0), tx = Ty(0, 2), ty = Ty(1, 2);
  std::array<Vector3d, 4> yn;
  for (int i = 0; i < 4; ++i)
    yn[i] << s * y[i].x() + tx * y[i].z(), s * y[i].y() + ty * y[i].z(), y[i].z();
  HomographyEstimate h;
  double cy = 0;
  Matrix3d B = detail::from_projective_basis(yn, cy);
  h.conditioning = std::min(x.conditioning, cy);
  B.row(0) = (B.row(0) - tx * B.row(2)) / s;
  B.row(1) = (B.row(1) - ty * B.row(2)) / s;
  h.G.noalias() = B * x.to_basis;
  return h;
}

}  // namespace vsrobust::test
