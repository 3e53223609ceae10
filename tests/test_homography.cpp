#include <catch2/catch.hpp>
#include <random>

#include "tolerances.hpp"
#include "vsrobust/homography.hpp"

using namespace vsrobust;
using namespace vsrobust::test;

namespace {
Matrix3d normalised(const Matrix3d& G) { return G / G(2, 2); }
}  // namespace

TEST_CASE("the four-point homography equals the normalised DLT and recovers a known H", "[homography]") {
  std::mt19937_64 g(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    Matrix3d H = Matrix3d::Identity();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) H(i, j) += 0.3 * u(g);
    std::array<Vector3d, 4> x, y;
    for (int i = 0; i < 4; ++i) {
      x[i] = Vector3d(u(g), u(g), 1.0);
      y[i] = H * x[i];
    }
    const HomographyEstimate a = homography_4pt(x, y), b = homography_dlt<4>(x, y);
    CHECK((normalised(a.G) - normalised(H)).norm() < 1e-8);
    CHECK((normalised(b.G) - normalised(H)).norm() < 1e-8);
    CHECK(a.conditioning == Approx(b.conditioning).margin(kMachine));
  }
}

TEST_CASE("the DLT with more than four points recovers H from exact data", "[homography]") {
  std::mt19937_64 g(5);
  std::uniform_real_distribution<double> u(-1, 1);
  Matrix3d H;
  H << 1.1, 0.1, 0.2, -0.05, 0.9, 0.1, 0.02, -0.03, 1.0;
  std::array<Vector3d, 9> x, y;
  for (int i = 0; i < 9; ++i) {
    x[i] = Vector3d(u(g), u(g), 1);
    y[i] = 3.0 * H * x[i];
  }
  CHECK((normalised(homography_dlt<9>(x, y).G) - normalised(H)).norm() < 1e-9);
}

TEST_CASE("collinear points have a homography conditioning of zero", "[homography]") {
  std::array<Vector3d, 4> x = {Vector3d(0, 0, 1), Vector3d(1, 1, 1), Vector3d(2, 2, 1), Vector3d(0, 1, 1)};
  std::array<Vector3d, 4> y = {Vector3d(0, 0, 1), Vector3d(1, 0, 1), Vector3d(1, 1, 1), Vector3d(0, 1, 1)};
  CHECK(homography_4pt(x, y).conditioning < 1e-12);
  CHECK(homography_4pt(y, y).conditioning > 0.1);
}
