#pragma once
// The robot's own velocity loop (experiment key "robot", docs/robot.md): the twist the robot
// applies lags the commanded one by a first-order lag of time constant tau, per axis, and its
// linear and angular accelerations are limited. With tau = 0 and no limits the command is applied
// exactly, as in the paper's loop.
#include <limits>

#include "vsrobust/geometry.hpp"

namespace vsrobust {

/// The robot's velocity loop, fixed for a sweep (experiment key "robot").
struct Robot {
  double time_constant_s = 0;  // tau of the first-order lag per twist axis, s; 0: none
  /// Limits on ||dv/dt|| (m/s^2) and ||dw/dt|| (rad/s^2) of the applied twist; +inf: none.
  double max_accel_mps2 = std::numeric_limits<double>::infinity();
  double max_angular_accel_rps2 = std::numeric_limits<double>::infinity();
  /// The command is applied exactly (the paper's loop, bit for bit).
  bool ideal() const {
    return time_constant_s == 0 && max_accel_mps2 == std::numeric_limits<double>::infinity() &&
           max_angular_accel_rps2 == std::numeric_limits<double>::infinity();
  }
};

/// One control period dt of one half of the twist (linear or angular) behind a command u_c held
/// over the period (zero-order hold), from the applied u_a at its start.
///
/// The applied twist obeys du/dt = (u_c - u) / tau with ||du/dt|| <= a_max (the acceleration
/// saturated by its norm, direction kept). Its direction of change, that of u_c - u, stays
/// constant over the period, and its distance d = ||u_c - u|| obeys d' = -min(d / tau, a_max):
/// a ramp at a_max while d > a_max tau, for t1 = (d0 - a_max tau) / a_max, then the exponential
/// d1 e^(-(t - t1) / tau). Both phases are solved exactly: `end` is u at the end of the period
/// and `mean` its mean over the period, (1 / dt) int u dt, with which the pose is advanced. With
/// the limit inactive (d0 <= a_max tau) it is the lag alone, per axis:
///   end  = u_c + (u_a - u_c) e^(-dt / tau),
///   mean = u_c + (u_a - u_c) (tau / dt) (1 - e^(-dt / tau)).
/// tau = 0: a pure rate limiter (the command at once without a limit). `limited`: the
/// acceleration limit bound during the period.
struct LagPeriod {
  Vector3d end = Vector3d::Zero(), mean = Vector3d::Zero();
  bool limited = false;
};
LagPeriod lag_period(const Vector3d& u_a, const Vector3d& u_c, double tau, double a_max, double dt);

}  // namespace vsrobust
