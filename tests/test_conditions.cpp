#include <catch2/catch.hpp>

#include "tolerances.hpp"
#include "vsrobust/conditions.hpp"
#include "vsrobust/paper.hpp"
#include "vsrobust/scene.hpp"

using namespace vsrobust;
using namespace vsrobust::test;

namespace {
ConditionReport paper_conditions(int sim, double k_omega) {
  const Vector3d g = paper_gains(sim);
  const Matrix3d At = calibration_error(paper_A_hat(sim), paper_scene().A);
  const Vector3d x1 = points_in_desired(paper_scene())[0];
  return check_conditions(At, Gains{k_omega, g(1), g(2)}, Bounds{}, x1.z(), normalise(x1).norm());
}
}  // namespace

TEST_CASE("(49) simulation 1: the printed sufficient gains 5.23 / 16.37", "[conditions][paper]") {
  const ConditionReport c = paper_conditions(1, 5);
  CHECK(c.kv1_bound == Approx(5.23).margin(kPrintedGain));
  CHECK(c.kv2_bound == Approx(16.37).margin(kPrintedGain));
  // (47), (48): "between 0.95 and 1.27"
  CHECK(c.lambda0 == Approx(0.95).margin(0.005));
  CHECK(c.lambda1 == Approx(1.27).margin(0.005));
  CHECK(c.cond_47);
  CHECK_FALSE(c.cond_49);  // the gains 2, 3 are below the bounds
}

TEST_CASE("(49) simulations 2 and 3: printed bounds are those of K_omega = 5, not the stated K_omega", "[conditions][paper]") {
  // With the stated K_omega = 8 and 3 (SPEC §2 errata).
  CHECK(paper_conditions(2, 8).kv1_bound == Approx(617.08).margin(kPrintedGain));
  CHECK(paper_conditions(2, 8).kv2_bound == Approx(2467.45).margin(kPrintedGain));
  CHECK(paper_conditions(3, 3).kv1_bound == Approx(30.96).margin(kPrintedGain));
  CHECK(paper_conditions(3, 3).kv2_bound == Approx(9.96).margin(kPrintedGain));
  // The printed values, from K_omega = 5: 385 / 1542 (printed without decimals) and 51.60 / 16.60.
  CHECK(std::floor(paper_conditions(2, 5).kv1_bound) == printed_sufficient_gains(2)(0));
  CHECK(std::floor(paper_conditions(2, 5).kv2_bound) == printed_sufficient_gains(2)(1));
  CHECK(paper_conditions(3, 5).kv1_bound == Approx(printed_sufficient_gains(3)(0)).margin(kPrintedGain));
  CHECK(paper_conditions(3, 5).kv2_bound == Approx(printed_sufficient_gains(3)(1)).margin(kPrintedGain));
  // (47), (48) eigenvalue ranges as printed: [0.1, 1.0] and [0.92, 11.48].
  CHECK(paper_conditions(2, 8).lambda0 == Approx(0.1).margin(0.005));
  CHECK(paper_conditions(2, 8).lambda1 == Approx(1.0).margin(0.005));
  CHECK(paper_conditions(3, 3).lambda0 == Approx(0.92).margin(0.005));
  CHECK(paper_conditions(3, 3).lambda1 == Approx(11.48).margin(0.005));
}

TEST_CASE("the paper's bounds z1* <= 3, ||m1*|| <= 1 do not hold in its own scene", "[conditions][paper]") {
  const ConditionReport c = paper_conditions(1, 5);
  CHECK_FALSE(c.bounds_hold);
  const Vector3d x1 = points_in_desired(paper_scene())[0];
  CHECK(x1.z() == Approx(3.54).margin(0.005));
  CHECK(normalise(x1).norm() == Approx(1.07).margin(0.005));
}

TEST_CASE("(47) fails when the symmetric part of A_tilde is indefinite, (49) bounds are then infinite", "[conditions]") {
  Matrix3d At;
  At << 1, 5, 0, 0, 1, 0, 0, 0, 1;
  const ConditionReport c = check_conditions(At, Gains{1, 1e9, 1e9}, Bounds{}, 1, 1);
  CHECK(c.lambda0 < 0);
  CHECK_FALSE(c.cond_47);
  CHECK_FALSE(c.cond_49);
  CHECK(std::isinf(c.kv1_bound));
}

TEST_CASE("(49) with large enough gains and true bounds holds", "[conditions]") {
  const Matrix3d At = calibration_error(paper_A_hat(1), paper_scene().A);
  const ConditionReport c = check_conditions(At, Gains{5, 8, 20}, Bounds{3.6, 1.1}, 3.539, 1.0708);
  CHECK(c.bounds_hold);
  CHECK(c.cond_49);
  CHECK(c.cond_49_true);
  CHECK(c.margin_kv1 > 1);
}
