// The measurement of SIMD across trials on three stages (tests/bench/lanes.hpp,
// docs/performance.md) times code that computes what the loop computes: every lane of the
// lane-wise pose update, true quaternion and homography pair, with the build's baseline
// instructions and with AVX2, has the bits of pose_update_zoh (the exact pose update under a
// zero-order hold), quaternion_from_rotation and homography_4pt_pair for that lane's trial,
// or is NaN where they are: the pose update over steps fed back, on both sides of the series'
// threshold theta^2 = 1e-6, at it exactly and at theta = 0, with entries not finite; the
// quaternion in each of Shepperd's cases, at their ties (also with the trace), at theta = pi,
// and for matrices that are not rotations; the homographies with the proof of the
// conditioning holding, failing and mixed, collinear and coincident points, scales outside the
// proof's range and coordinates not finite.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "loop/lanes_avx2.hpp"  // (defined where VSROBUST_LANES_AVX2 is)
#include "loop/lanes.hpp"
#include "loop/lanes_pack.hpp"
#include "loop/simulate_lanes.hpp"
#include "test_util.hpp"
#include "vsrobust/geometry.hpp"
#include "vsrobust/homography.hpp"

using namespace vsrobust;
using namespace vsrobust::test;

namespace {

bool avx2() { return detail::lanes_avx2(); }

// One trial: a pose and a twist whose turn in one period, theta = |w| dt, is drawn around the
// series' threshold (theta^2 = 1e-6) or is exactly zero.
struct Trial {
  Matrix3d R;
  Vector3d x, v, w;
};

Trial draw(std::mt19937_64& g, int i, double dt) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), a(0.0, kPi);
  const double nan = std::numeric_limits<double>::quiet_NaN(),
               inf = std::numeric_limits<double>::infinity();
  Trial t;
  const double angle = a(g);
  t.R = so3_exp(angle * random_unit(g));
  t.x = Vector3d{u(g), u(g), 2.0 + u(g)};
  t.v = Vector3d{u(g), u(g), u(g)};
  const double theta = i % 7 == 0 ? 0.0 : 1e-3 * std::pow(10.0, 2.0 * u(g));  // 1e-5 .. 1e-1
  t.w = (theta / dt) * random_unit(g);
  if (i % 11 == 0) {  // theta^2 within a few ulps of 1e-6, on either side
    const Vector3d d = random_unit(g);
    double th = std::sqrt(1e-6);
    for (int k = 0, n = i % 5 - 2; k != n; k += n > 0 ? 1 : -1)
      th = std::nextafter(th, n > 0 ? 1.0 : 0.0);
    t.w = (th / dt) * d;
  }
  if (i % 29 == 5) t.w(i % 3) = nan;  // not finite: NaN wherever the library has NaN
  if (i % 31 == 6) t.w(i % 3) = -inf;
  if (i % 37 == 7) t.x(i % 3) = inf;
  return t;
}

void put_trial(double* state, int K, int l, const Trial& t) {
  lanes_pack::put_pose(state, K, l, t.R, t.x, t.v, t.w);
}

// Lane l of the state has the bits of t's pose (R, x_f), or NaN where it has.
bool same_pose(const double* state, int K, int l, const Trial& t) {
  bool same = true;
  for (int k = 0; k < 9; ++k) same = same && same_bits_or_nan(state[k * K + l], t.R(k / 3, k % 3));
  for (int k = 0; k < 3; ++k) same = same && same_bits_or_nan(state[(9 + k) * K + l], t.x(k));
  return same;
}

// dt = -1 and w = (a, 0, 0): -dt w = w, theta^2 = a^2, so for a = 0x1.0624dd2f1a9fcp-10
// exactly 1e-6, the series' threshold (the closed forms), and its neighbours on either side.
std::vector<double> threshold_turns() {
  const double a = 0x1.0624dd2f1a9fcp-10;
  return {std::nextafter(a, 0.0), a, std::nextafter(a, 1.0), 0.0, -0.0};
}

template <int K, class Update>
void check_lanes(Update update) {
  constexpr double dt = 0.001;
  std::mt19937_64 g(7 + K);
  for (int batch = 0; batch < 60; ++batch) {
    std::vector<Trial> trials;
    for (int l = 0; l < K; ++l) trials.push_back(draw(g, batch * K + l, dt));
    alignas(64) double state[18 * K];  // R, x, v, w of every lane
    for (int l = 0; l < K; ++l) put_trial(state, K, l, trials[l]);
    for (int step = 0; step < 20; ++step) {  // the states fed back, the twists held
      update(state, dt);
      for (int l = 0; l < K; ++l) {
        pose_update_zoh(trials[l].R, trials[l].x, trials[l].v, trials[l].w, dt);
        INFO("K = " << K << ", batch " << batch << ", lane " << l << ", step " << step
                    << ", |w| dt = " << trials[l].w.norm() * dt);
        REQUIRE(same_pose(state, K, l, trials[l]));
      }
    }
  }
  // theta^2 exactly at the threshold, in every lane position
  const std::vector<double> turns = threshold_turns();
  REQUIRE(0x1.0624dd2f1a9fcp-10 * 0x1.0624dd2f1a9fcp-10 == 1e-6);
  for (std::size_t first = 0; first < turns.size(); ++first) {
    alignas(64) double state[18 * K] = {};
    std::vector<Trial> trials(K);
    for (int l = 0; l < K; ++l) {
      Trial& t = trials[l];
      t.R = so3_exp(Vector3d(0.3, -0.2, 0.1 * l));
      t.x = Vector3d(0.1, 0.2, 3.0);
      t.v = Vector3d(0.01, -0.02, 0.03);
      t.w = Vector3d(turns[(first + l) % turns.size()], 0.0, 0.0);
      put_trial(state, K, l, t);
    }
    update(state, -1.0);
    for (int l = 0; l < K; ++l) {
      pose_update_zoh(trials[l].R, trials[l].x, trials[l].v, trials[l].w, -1.0);
      INFO("K = " << K << ", lane " << l << ", w0 = " << trials[l].w(0));
      REQUIRE(same_pose(state, K, l, trials[l]));
    }
  }
}

}  // namespace

namespace {
// Rotations for every case of Shepperd's choice: random ones, near theta = pi about each axis
// (a diagonal entry the largest), ties between diagonal entries, the identity, R = -I + 2 e e';
// and matrices that are not rotations.
std::vector<Matrix3d> rotations_for_cases(std::mt19937_64& g) {
  std::uniform_real_distribution<double> a(0.0, kPi);
  std::vector<Matrix3d> r = {Matrix3d::Identity()};
  for (int axis = 0; axis < 3; ++axis) {
    r.push_back(so3_exp(kPi * Vector3d::Unit(axis)));
    r.push_back(so3_exp((kPi - 1e-3) * Vector3d::Unit(axis)));
  }
  r.push_back(so3_exp(kPi * Vector3d(1, 1, 0).normalized()));  // d0 = d1: a tie
  r.push_back(so3_exp(kPi * Vector3d(1, 1, 1).normalized()));  // d0 = d1 = d2
  for (int i = 0; i < 400; ++i) {
    const double angle = a(g);
    r.push_back(so3_exp(angle * random_unit(g)));
  }
  // Not rotations: the function's branches on any matrix (a tie of the trace with d0, a
  // negative argument of the root, clamped; general matrices; NaN and infinite entries).
  r.push_back(Eigen::Vector3d(1.0, 0.5, -0.5).asDiagonal());  // tr = d0
  r.push_back(Eigen::Vector3d(0.5, 1.0, -0.5).asDiagonal());  // tr = d1
  r.push_back(Eigen::Vector3d(-0.5, 0.5, 1.0).asDiagonal());  // tr = d2
  r.push_back(Eigen::Vector3d(-2.0, -2.0, -2.0).asDiagonal());
  std::uniform_real_distribution<double> e(-1.0, 1.0);
  for (int i = 0; i < 100; ++i) r.push_back(Matrix3d::NullaryExpr([&] { return e(g); }));
  Matrix3d bad = Matrix3d::Identity();
  bad(1, 2) = std::numeric_limits<double>::quiet_NaN();
  r.push_back(bad);
  bad(1, 2) = 0.0;
  bad(0, 0) = std::numeric_limits<double>::infinity();
  r.push_back(bad);
  bad(0, 0) = std::numeric_limits<double>::quiet_NaN();
  r.push_back(bad);
  return r;
}

template <int K, class Quaternion>
void check_quaternion_lanes(Quaternion quaternion) {
  std::mt19937_64 g(11 + K);
  const std::vector<Matrix3d> rs = rotations_for_cases(g);
  for (std::size_t first = 0; first < rs.size(); first += 1) {  // every rotation in every lane
    alignas(64) double R[9 * K], q[4 * K];
    for (int l = 0; l < K; ++l) lanes_pack::put(R, K, l, 0, rs[(first + l) % rs.size()]);
    quaternion(R, q);
    for (int l = 0; l < K; ++l) {
      const Vector4d ref = quaternion_from_rotation(rs[(first + l) % rs.size()]);
      bool same = true;
      for (int i = 0; i < 4; ++i) same = same && same_bits_or_nan(q[i * K + l], ref(i));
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
  for (auto& p : x) p.head<2>() += spread * Vector2d{u(g), u(g)};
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
      alignas(64) double h[kHEntries * 2 * K];
      std::vector<std::array<HomographySource, 2>> x(K);
      std::vector<std::array<PlanarPoints, 2>> y(K);
      for (int t = 0; t < K; ++t)
        for (int k = 0; k < 2; ++k) {
          const int i = (batch * K + t) * 2 + k;
          x[t][k] = prepare_source(four_points(g, i % 13 == 0 ? 0.0 : 1.0));
          // The moving side: jittered, collinear, at the scales 1e-16 and 1e16 (outside the
          // proof's range of S), four coincident points, or a coordinate not finite.
          const bool collinear = i % 17 == 0;
          const std::array<Vector3d, 4> p = four_points(g, collinear ? 0.0 : 1.0);
          const double scale = i % 19 == 3 ? 1e-16 : i % 19 == 4 ? 1e16 : 1.0;
          for (int j = 0; j < 4; ++j) {
            y[t][k].u[j] = scale * (p[j].x() + (collinear ? 0.0 : u(g)));
            y[t][k].v[j] = scale * (p[j].y() + (collinear ? 0.0 : u(g)));
          }
          if (i % 23 == 5)
            for (int j = 0; j < 4; ++j) y[t][k].u[j] = y[t][k].u[0], y[t][k].v[j] = y[t][k].v[0];
          if (i % 29 == 6)
            y[t][k].u[i % 4] = i % 2 ? nan : -std::numeric_limits<double>::infinity();
          lanes_pack::put_homography(h, 2 * K, 2 * t + k, x[t][k], y[t][k]);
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
          const HomographyEstimate got = lanes_pack::homography_out(h, 2 * K, 2 * t + k);
          bool same = same_bits_or_nan(got.det, ref[k].det) &&
                      same_bits_or_nan(got.conditioning, ref[k].conditioning);
          for (int e = 0; e < 9; ++e)
            same = same && same_bits_or_nan(got.G(e / 3, e % 3), ref[k].G(e / 3, e % 3));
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
    "homography_4pt_pair (G, det G, the conditioning, proven or computed), or NaN where it is, "
    "baseline instructions and AVX2",
    "[homography][lanes]") {
  check_homography_lanes<1>(homography_4pt_pair_soa<1>);
  check_homography_lanes<2>(homography_4pt_pair_soa<2>);
  check_homography_lanes<4>(homography_4pt_pair_soa<4>);
#ifdef VSROBUST_LANES_AVX2
  if (avx2()) {
    check_homography_lanes<2>(homography_4pt_pair_lanes2_avx2);
    check_homography_lanes<4>(homography_4pt_pair_lanes4_avx2);
  }
#endif
  if (!avx2()) WARN("no AVX2 instantiation or no AVX2 on this processor: its lanes not checked");
}

TEST_CASE(
    "(25)-(27) the true quaternion, and the exact pose update under zero-order hold, in K lanes "
    "have every lane's bits of quaternion_from_rotation and pose_update_zoh, or NaN where they "
    "are, baseline instructions and AVX2",
    "[geometry][lanes]") {
  check_lanes<1>(pose_update_zoh_soa<1>);
  check_lanes<2>(pose_update_zoh_soa<2>);
  check_lanes<4>(pose_update_zoh_soa<4>);
  check_lanes<8>(pose_update_zoh_soa<8>);
  check_quaternion_lanes<1>(quaternion_from_rotation_soa<1>);
  check_quaternion_lanes<2>(quaternion_from_rotation_soa<2>);
  check_quaternion_lanes<4>(quaternion_from_rotation_soa<4>);
#ifdef VSROBUST_LANES_AVX2
  if (avx2()) {
    check_lanes<4>(pose_update_zoh_lanes4_avx2);
    check_lanes<8>(pose_update_zoh_lanes8_avx2);
    check_quaternion_lanes<4>(quaternion_from_rotation_lanes4_avx2);
  }
#endif
  if (!avx2()) WARN("no AVX2 instantiation or no AVX2 on this processor: its lanes not checked");
}
