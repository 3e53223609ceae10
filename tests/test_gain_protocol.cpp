// The gain protocol (docs/laws.md, "The gain protocol"): simulation.gain_protocol =
// "matched_local" scales each law's gains per trial so that its loop linearised at the goal
// decays as fast as the quaternion law's (38), (41) on the same trial.
#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "test_util.hpp"
#include "tolerances.hpp"
#include "vsrobust/experiment.hpp"
#include "vsrobust/local_stability.hpp"
#include "vsrobust/sampling.hpp"
#include "vsrobust/scene.hpp"
#include "vsrobust/simulator.hpp"
#include "vsrobust/trial.hpp"

using namespace vsrobust;
using namespace vsrobust::test;

namespace {
// Random A~ (focal errors alpha_hat / alpha log-uniform in [0.5, 0.8], principal point within
// +-10 px), small starts, exact pixels, K_omega = 10 so that the quaternion law's slowest mode
// (the translation's, (41)) is apart from the next: V's slope over a run's last quarter (before
// V's round-off floor) is the slowest mode's.
std::string experiment(const char* protocol) {
  return std::string(R"({"seed": 17, "trials": 4, "scene": {"preset": "paper"},
    "calibration": {"alpha_scale": {"dist": "loguniform", "min": 0.5, "max": 0.8},
      "u0_offset_px": {"dist": "uniform", "min": -10, "max": 10},
      "v0_offset_px": {"dist": "uniform", "min": -10, "max": 10}},
    "gains": {"k_omega": 10, "k_v1": 2, "k_v2": 3},
    "initial_pose": {"preset": "random", "rotation_angle_deg": 2, "translation_offset_m": 0.005},
    "simulation": {"dt": 0.002, "t_max": 14, "stop_on_convergence": false, "tol_qv": 1e-4,
      "tol_e": 1e-4, "gain_protocol": ")") +
         protocol + R"("}})";
}
// The laws whose loop is differentiable at the goal. pbvs and 2half_d are not under A~ != I
// (docs/laws.md, "The gain protocol"): their decay_rate_local is matched, their measured
// rate is not the quaternion law's.
const ControllerKind kSmoothLaws[] = {ControllerKind::axis_angle,
                                      ControllerKind::calibrated_quaternion,
                                      ControllerKind::axis_angle_thetau,
                                      ControllerKind::thetau_orthonormal,
                                      ControllerKind::ibvs,
                                      ControllerKind::homography_2d};
const ControllerKind kDecomposedLaws[] = {ControllerKind::pbvs, ControllerKind::two_half_d};
}  // namespace

TEST_CASE(
    "gain_protocol matched_local: every law's decay_rate_local is the quaternion law's (38), "
    "(41), and the smooth laws' measured decay rate at the goal too, at random A~",
    "[gain_protocol]") {
  const Experiment e = load_experiment_text(experiment("matched_local"), "t");
  const TrialSampler sampler(e);
  for (std::int64_t k = 0; k < e.trials; ++k) {
    const TrialInputs in = sampler.sample(k);
    const TrialRow q = simulate_trial(e, in, ControllerKind::quaternion);
    REQUIRE(q.run.status == Status::converged);
    CHECK(q.local.gain_scale == 1.0);  // the paper's law is the reference
    const auto row = [&](ControllerKind law) {
      const TrialRow r = simulate_trial(e, in, law);
      INFO("trial " << k << " " << name_of(law) << ": gain_scale " << r.local.gain_scale
                    << ", decay_rate_local " << r.local.decay_rate << " (quaternion "
                    << q.local.decay_rate << "), decay_rate " << r.run.decay_rate << " (quaternion "
                    << q.run.decay_rate << ")");
      REQUIRE(r.run.status == Status::converged);
      CHECK(r.local.decay_rate == Approx(q.local.decay_rate).epsilon(kGainMatchTolerance));
      return r;
    };
    for (ControllerKind law : kSmoothLaws) {
      const TrialRow r = row(law);
      CHECK(r.run.decay_rate == Approx(q.run.decay_rate).epsilon(kMatchedDecayFit));
    }
    for (ControllerKind law : kDecomposedLaws) row(law);
  }
}

TEST_CASE(
    "gain_protocol shared: homography_2d's slowest mode is slower than (41)'s, and matched_local "
    "raises its gains to the quaternion law's rate",
    "[gain_protocol]") {
  // A~ = I: the coupled pair (kr + kt - sqrt(kr^2 + kt^2)) / 2 with kr = K_omega / 2, kt = (K_v1
  // + K_v2) / z1* (docs/laws.md) against the quaternion law's min(kr, kt).
  const auto trial = [&](const char* protocol, ControllerKind law) {
    std::string text = experiment(protocol);
    const std::size_t at = text.find(R"("calibration")");
    text = text.substr(0, at) + text.substr(text.find(R"("gains")"));
    const Experiment e = load_experiment_text(text, "t");
    return simulate_trial(e, TrialSampler(e).sample(0), law);
  };
  const TrialRow q = trial("shared", ControllerKind::quaternion);
  const TrialRow shared = trial("shared", ControllerKind::homography_2d);
  const TrialRow matched = trial("matched_local", ControllerKind::homography_2d);
  INFO("quaternion " << q.run.decay_rate << ", homography_2d shared " << shared.run.decay_rate
                     << ", matched " << matched.run.decay_rate << " at gain_scale "
                     << matched.local.gain_scale);
  const LoopSetup L = make_loop_setup(paper_scene(), paper_scene().A, Gains{10, 2, 3},
                                      SimulationOptions{}, LoopEffects{});
  const double kr = 5, kt = 5 / L.z1_star;
  const double slow = 0.5 * (kr + kt - std::hypot(kr, kt));
  CHECK(shared.local.gain_scale == 1.0);
  CHECK(shared.run.decay_rate == Approx(2 * slow).epsilon(kDecayFit));
  CHECK(q.run.decay_rate == Approx(2 * std::min(kr, kt)).epsilon(kDecayFit));
  CHECK(matched.local.gain_scale == Approx(std::min(kr, kt) / slow).epsilon(kDecayFit));
  CHECK(matched.run.decay_rate == Approx(q.run.decay_rate).epsilon(kDecayFit));
}
