// The measurement of SIMD across trials on three stages (tests/bench/lanes.hpp,
// docs/performance.md) times code that computes what the loop computes: every lane of the
// lane-wise pose update, true quaternion and homography pair, with the build's baseline
// instructions and with AVX2, has the bits of pose_update_zoh (the exact pose update under a
// zero-order hold), quaternion_from_rotation and homography_4pt_pair for that lane's trial:
// the pose update over steps fed back, on both sides of the series' threshold theta^2 = 1e-6
// and at theta = 0; the quaternion in each of Shepperd's cases, at their ties and at
// theta = pi; the homographies with the proof of the conditioning holding, failing and mixed.
#include <catch2/catch.hpp>
#include <cstring>
#include <random>
#include <vector>

#include "../tests/bench/lanes_avx2.hpp"
#include "../tests/bench/lanes.hpp"
#include "test_util.hpp"
#include "vsrobust/geometry.hpp"
#include "vsrobust/homography.hpp"

using namespace vsrobust;
using namespace vsrobust::test;

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// One trial: a pose and a twist whose turn in one period, theta = |w| dt, is drawn around the
// series' threshold (theta^2 = 1e-6) or is exactly zero.
struct Trial {
  Matrix3d R;
  Vector3d x, v, w;
};

Trial draw(std::mt19937_64& g, int i, double dt) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), a(0.0, kPi);
  Trial t;
  t.R = so3_exp(a(g) * random_unit(g));
  t.x = Vector3d(u(g), u(g), 2.0 + u(g));
  t.v = Vector3d(u(g), u(g), u(g));
  const double theta = i % 7 == 0 ? 0.0 : 1e-3 * std::pow(10.0, 2.0 * u(g));  // 1e-5 .. 1e-1
  t.w = (theta / dt) * random_unit(g);
  if (i % 11 == 0) {  // theta^2 within a few ulps of 1e-6, on either side
    const Vector3d d = random_unit(g);
    double th = std::sqrt(1e-6);
    for (int k = 0, n = i % 5 - 2; k != n; k += n > 0 ? 1 : -1)
      th = std::nextafter(th, n > 0 ? 1.0 : 0.0);
    t.w = (th / dt) * d;
  }
  return t;
}

template <int K, class Update>
void check_lanes(Update update) {
  constexpr double dt = 0.001;
  std::mt19937_64 g(7 + K);
  for (int batch = 0; batch < 60; ++batch) {
    std::vector<Trial> trials;
    for (int l = 0; l < K; ++l) trials.push_back(draw(g, batch * K + l, dt));
    // R, x, v, w of every lane, as pose_update_zoh_soa has them
    alignas(64) double state[18 * K];
    double *R = state, *x = state + 9 * K, *v = state + 12 * K, *w = state + 15 * K;
    for (int l = 0; l < K; ++l) {
      for (int k = 0; k < 9; ++k) R[k * K + l] = trials[l].R(k / 3, k % 3);
      for (int k = 0; k < 3; ++k) {
        x[k * K + l] = trials[l].x(k);
        v[k * K + l] = trials[l].v(k);
        w[k * K + l] = trials[l].w(k);
      }
    }
    for (int step = 0; step < 20; ++step) {  // the states fed back, the twists held
      update(state, dt);
      for (int l = 0; l < K; ++l) {
        pose_update_zoh(trials[l].R, trials[l].x, trials[l].v, trials[l].w, dt);
        bool same = true;
        for (int k = 0; k < 9; ++k)
          same = same && same_bits(R[k * K + l], trials[l].R(k / 3, k % 3));
        for (int k = 0; k < 3; ++k) same = same && same_bits(x[k * K + l], trials[l].x(k));
        INFO("K = " << K << ", batch " << batch << ", lane " << l << ", step " << step
                    << ", |w| dt = " << trials[l].w.norm() * dt);
        REQUIRE(same);
      }
    }
  }
}

}  // namespace

namespace {
// Rotations for every case of Shepperd's choice: random ones, near theta = pi about each axis
// (a diagonal entry the largest), ties between diagonal entries, the identity, and R = -I + 2 e e'.
std::vector<Matrix3d> rotations_for_cases(std::mt19937_64& g) {
  std::uniform_real_distribution<double> a(0.0, kPi);
  std::vector<Matrix3d> r = {Matrix3d::Identity()};
  for (int axis = 0; axis < 3; ++axis) {
    r.push_back(so3_exp(kPi * Vector3d::Unit(axis)));
    r.push_back(so3_exp((kPi - 1e-3) * Vector3d::Unit(axis)));
  }
  r.push_back(so3_exp(kPi * Vector3d(1, 1, 0).normalized()));  // d0 = d1: a tie
  r.push_back(so3_exp(kPi * Vector3d(1, 1, 1).normalized()));  // d0 = d1 = d2
  for (int i = 0; i < 400; ++i) r.push_back(so3_exp(a(g) * random_unit(g)));
  return r;
}

template <int K, class Quaternion>
void check_quaternion_lanes(Quaternion quaternion) {
  std::mt19937_64 g(11 + K);
  const std::vector<Matrix3d> rs = rotations_for_cases(g);
  for (std::size_t first = 0; first < rs.size(); first += 1) {  // every rotation in every lane
    alignas(64) double R[9 * K], q[4 * K];
    for (int l = 0; l < K; ++l)
      for (int k = 0; k < 9; ++k) R[k * K + l] = rs[(first + l) % rs.size()](k / 3, k % 3);
    quaternion(R, q);
    for (int l = 0; l < K; ++l) {
      const Vector4d ref = quaternion_from_rotation(rs[(first + l) % rs.size()]);
      bool same = true;
      for (int i = 0; i < 4; ++i) same = same && same_bits(q[i * K + l], ref(i));
      INFO("K = " << K << ", rotation " << (first + l) % rs.size() << ", lane " << l);
      REQUIRE(same);
    }
  }
}
}  // namespace

namespace {
// Four points about the unit square, spread by `spread` (0: three of them collinear).
std::array<Vector3d, 4> four_points(std::mt19937_64& g, double spread) {
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  std::array<Vector3d, 4> x = {Vector3d(-1, -1, 1), Vector3d(1, -1, 1), Vector3d(1, 1, 1),
                               Vector3d(-1, 1, 1)};
  for (auto& p : x) p.head<2>() += spread * Vector2d(u(g), u(g));
  if (spread == 0.0) x[2] = Vector3d(0.0, -1.0, 1.0);  // x1, x2, x3 collinear
  return x;
}

template <int K, class Pair>
void check_homography_lanes(Pair pair) {
  std::mt19937_64 g(23 + K);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const double tol : {1e-9, 0.3, nan}) {
    for (int batch = 0; batch < 200; ++batch) {
      alignas(64) double h[32 * 2 * K];
      std::vector<std::array<HomographySource, 2>> x(K);
      std::vector<std::array<PlanarPoints, 2>> y(K);
      for (int t = 0; t < K; ++t)
        for (int k = 0; k < 2; ++k) {
          const int i = (batch * K + t) * 2 + k;
          x[t][k] = prepare_source(four_points(g, i % 13 == 0 ? 0.0 : 1.0));
          const std::array<Vector3d, 4> p = four_points(g, i % 17 == 0 ? 0.0 : 1.0);
          for (int j = 0; j < 4; ++j) {
            y[t][k].u[j] = p[j].x() + u(g);
            y[t][k].v[j] = p[j].y() + u(g);
          }
          const int l = 2 * t + k, W = 2 * K;  // entry e of lane l at h[e * W + l]
          for (int j = 0; j < 4; ++j) {
            h[j * W + l] = y[t][k].u[j];
            h[(4 + j) * W + l] = y[t][k].v[j];
          }
          for (int e = 0; e < 9; ++e) h[(8 + e) * W + l] = x[t][k].to_basis(e / 3, e % 3);
          h[17 * W + l] = x[t][k].det_to_basis;
          h[18 * W + l] = x[t][k].conditioning;
        }
      pair(h, tol);
      for (int t = 0; t < K; ++t) {
        PlanarPointsPair yy;
        for (int j = 0; j < 4; ++j) {
          yy.u[j] = detail::Lanes(y[t][0].u[j], y[t][1].u[j]);
          yy.v[j] = detail::Lanes(y[t][0].v[j], y[t][1].v[j]);
        }
        const auto ref = homography_4pt_pair(x[t][0], x[t][1], yy, tol);
        for (int k = 0; k < 2; ++k) {
          const int l = 2 * t + k, W = 2 * K;
          bool same =
              same_bits(h[28 * W + l], ref[k].det) && same_bits(h[29 * W + l], ref[k].conditioning);
          for (int e = 0; e < 9; ++e)
            same = same && same_bits(h[(19 + e) * W + l], ref[k].G(e / 3, e % 3));
          INFO("K = " << K << ", tol " << tol << ", batch " << batch << ", trial " << t
                      << ", homography " << k << ", conditioning " << ref[k].conditioning);
          REQUIRE(same);
        }
      }
    }
  }
}
}  // namespace

TEST_CASE(
    "the two four-point homographies of a step in 2 K lanes have every lane's bits of "
    "homography_4pt_pair (G, det G, the conditioning, proven or computed), baseline "
    "instructions and AVX2",
    "[homography][lanes]") {
  check_homography_lanes<1>(homography_4pt_pair_soa<1>);
  check_homography_lanes<2>(homography_4pt_pair_soa<2>);
  check_homography_lanes<4>(homography_4pt_pair_soa<4>);
  if (__builtin_cpu_supports("avx2")) {
    check_homography_lanes<2>(homography_4pt_pair_lanes2_avx2);
    check_homography_lanes<4>(homography_4pt_pair_lanes4_avx2);
  } else {
    WARN("no AVX2 on this processor: its lanes not checked");
  }
}

TEST_CASE(
    "(25)-(27) the true quaternion, and the exact pose update under zero-order hold, in K lanes "
    "have every lane's bits of quaternion_from_rotation and pose_update_zoh, baseline "
    "instructions and AVX2",
    "[geometry][lanes]") {
  check_lanes<1>(pose_update_zoh_soa<1>);
  check_lanes<2>(pose_update_zoh_soa<2>);
  check_lanes<4>(pose_update_zoh_soa<4>);
  check_lanes<8>(pose_update_zoh_soa<8>);
  check_quaternion_lanes<1>(quaternion_from_rotation_soa<1>);
  check_quaternion_lanes<2>(quaternion_from_rotation_soa<2>);
  check_quaternion_lanes<4>(quaternion_from_rotation_soa<4>);
  if (__builtin_cpu_supports("avx2")) {
    check_lanes<4>(pose_update_zoh_lanes4_avx2);
    check_lanes<8>(pose_update_zoh_lanes8_avx2);
    check_quaternion_lanes<4>(quaternion_from_rotation_lanes4_avx2);
  } else {
    WARN("no AVX2 on this processor: its lanes not checked");
  }
}
