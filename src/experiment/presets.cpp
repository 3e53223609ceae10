// The presets: the lab scene's real loop, the paper's three simulations, and the sweep that
// vsrobust run runs with no experiment file.
#include "experiment/experiment_fields.hpp"
#include "vsrobust/scene.hpp"

namespace vsrobust {

using nlohmann::json;

InitialPoseSpec lab_initial_pose() {
  InitialPoseSpec p;
  p.preset = PosePreset::random;
  p.model = PoseModel::about_centre;
  p.rotation_angle_deg = InitialPoseSpec::uniform(0, 40);
  p.translation_offset_m = InitialPoseSpec::uniform(0, 0.15);
  return p;
}

json preset_json(const std::string& preset) {
  if (preset == "lab")
    return {{"name", "lab"},
            {"description",
             "The lab scene's real loop: a 30 Hz camera with one frame of latency, 0.5 px noise "
             "quantized to whole "
             "pixels, focal-length error in [0.7, 1.4] and principal-point error within +-20 px, "
             "random initial "
             "poses up to 40 deg and 0.15 m; practical convergence to 0.01 in ||q_v|| and ||e|| "
             "(docs/real-loop.md)."},
            {"trials", 1},
            {"scene", {{"preset", "lab"}}},
            {"calibration",
             {{"alpha_scale", {{"dist", "uniform"}, {"min", 0.7}, {"max", 1.4}}},
              {"u0_offset_px", {{"dist", "uniform"}, {"min", -20}, {"max", 20}}},
              {"v0_offset_px", {{"dist", "uniform"}, {"min", -20}, {"max", 20}}}}},
            {"simulation",
             {{"t_max", 20},
              {"frame_rate_hz", 30},
              {"latency_frames", 1},
              {"pixel_noise_px", 0.5},
              {"pixel_quantization", true},
              {"tol_qv", 0.01},
              {"tol_e", 0.01},
              {"fov", "fail"}}}};
  int n = 0;
  if (preset == "paper-1")
    n = 1;
  else if (preset == "paper-2")
    n = 2;
  else if (preset == "paper-3")
    n = 3;
  else
    throw ConfigError(
        preset + ": unknown preset; must be one of \"paper-1\", \"paper-2\", \"paper-3\", \"lab\"");
  const Vector3d g = paper_gains(n);
  return {{"name", preset},
          {"trials", 1},
          {"scene", {{"preset", "paper"}}},
          {"calibration", {{"A_hat", decl::Matrix3Codec(true).write(paper_A_hat(n))}}},
          {"gains", {{"k_omega", g(0)}, {"k_v1", g(1)}, {"k_v2", g(2)}}},
          {"initial_pose", {{"preset", "paper"}}},
          {"simulation", {{"t_max", 30}}}};
}

json default_sweep_json() {
  return {{"name", "default: the paper's scene under calibration error and sampled gains"},
          {"description",
           "vsrobust run with no experiment file. Focal scale log-uniform in [0.1, 10], "
           "aspect, skew and principal-point errors, K_v1 and K_v2 log-uniform; bounds "
           "that really bound the scene (z1* = 3.54, ||m1*|| = 1.07)."},
          {"seed", 1},
          {"trials", 2000},
          {"sampler", "sobol"},
          {"scene", {{"preset", "paper"}}},
          {"calibration",
           {{"alpha_scale", {{"dist", "loguniform"}, {"min", 0.1}, {"max", 10.0}}},
            {"beta_scale", {{"dist", "loguniform"}, {"min", 0.1}, {"max", 10.0}}},
            {"phi_offset_deg", {{"dist", "uniform"}, {"min", -5.0}, {"max", 5.0}}},
            {"u0_offset_px", {{"dist", "uniform"}, {"min", -40.0}, {"max", 40.0}}},
            {"v0_offset_px", {{"dist", "uniform"}, {"min", -40.0}, {"max", 40.0}}}}},
          {"gains",
           {{"k_omega", 5},
            {"k_v1", {{"dist", "loguniform"}, {"min", 1.0}, {"max", 100.0}}},
            {"k_v2", {{"dist", "loguniform"}, {"min", 1.0}, {"max", 100.0}}}}},
          {"initial_pose", {{"preset", "paper"}}},
          {"bounds", {{"z1_star_max", 3.6}, {"m1_star_norm_max", 1.1}}},
          {"simulation", {{"t_max", 30}, {"tol_qv", 1e-5}, {"tol_e", 1e-5}}}};
}

}  // namespace vsrobust
