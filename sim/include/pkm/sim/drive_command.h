#pragma once
// The drives' command law: torque + PD, as current motor drives take it (the feedforward torque
// with a position/velocity target and gains of CiA 402's cyclic modes and of hobby-to-industrial
// "MIT mode" drives). The command answers one state: it carries the law's effort for that state,
// the measurement it was computed on, the reference's rate and acceleration there, and the law's
// own stiffness and damping. Every cycle the drives evaluate it on their own fresh measurement:
//
//   Γ = tau + Kp (Δq_d(a) − (q − q_at)) + Kd (Δq̇_d(a) − (q̇ − q̇_at)),  clamped to [tau_min,
//   tau_max], a = age · dt,
//
// i.e. the law's feedback goes on against the reference from the state the command answered:
// Δq_d(a) = q_d(t + a) − q_d(t). The command carries the reference where it will be a horizon H
// ahead (the controller has the setpoints streamed ahead of time; CiA 402's interpolated
// position mode buffers set points for the same reason), and the drives interpolate between
// the two ends with the quintic Hermite of their positions, rates and accelerations; past H (or
// with H = 0) they extrapolate to second order from the last end. Measured on the main job's
// experiment with 40-cycle bursts: RMSE_T 1.9 mm (RISE) and 2.2 mm (adaptive RISE) with the
// reference extrapolated from the state alone, 0.5 and 0.3 mm with the true reference — the
// extrapolation was the error, not the held feedforward. Fresh (age 0, the measurement the law saw)
// it is tau exactly, bit for bit: a run without lost commands is the pure-torque run. Over a missed
// command (age ≥ 1, at most the drives' hold_cycles) the drives keep correcting instead of holding
// a torque computed for a state that is gone. Kp = Kd = 0 is a pure torque command. The box is the
// supervisor's: whatever the measurement does, nothing outside it is applied.
// Pure, allocation-free; shared by the simulated drives (plant_server) and the in-process loop.
#include <algorithm>
#include <cmath>

#include "pkm/types.h"

namespace pkm::sim {

struct TorquePdCommand {
  JointVector tau;               ///< the law's effort for the state it answers
  JointVector q_at, q_dot_at;    ///< the measurement tau was computed on
  JointVector qd_dot, qd_ddot;   ///< the reference's rate and acceleration there
  JointVector kp, kd;            ///< drive-side stiffness and damping (≥ 0; zero: pure torque)
  JointVector tau_min, tau_max;  ///< the box the supervisor checked (tau_min ≤ tau ≤ tau_max)
  double horizon_s = 0.0;        ///< H ≥ 0: the reference below is the one at t + H
  JointVector qd_delta_h;        ///< q_d(t + H) − q_d(t)
  JointVector qd_dot_h, qd_ddot_h;  ///< q̇_d, q̈_d at t + H

  /// A pure torque command of n actuators (zero gains, the box tau itself).
  static TorquePdCommand torque(const JointVector& tau) {
    const JointVector zero = JointVector::Zero(tau.size());
    return {tau, zero, zero, zero, zero, zero, zero, tau, tau, 0.0, zero, zero, zero};
  }
};

/// RT. Δq_d(a), Δq̇_d(a) of actuator i: the quintic Hermite on [0, H] through the command's two
/// reference ends, a second-order extrapolation beyond.
inline void reference_offset(const TorquePdCommand& c, int i, double a, double& dq,
                             double& dq_dot) noexcept {
  const double h = c.horizon_s;
  if (!(h > 0)) {
    dq = c.qd_dot[i] * a + 0.5 * c.qd_ddot[i] * a * a;
    dq_dot = c.qd_ddot[i] * a;
    return;
  }
  if (a >= h) {
    const double b = a - h;
    dq = c.qd_delta_h[i] + c.qd_dot_h[i] * b + 0.5 * c.qd_ddot_h[i] * b * b;
    dq_dot = c.qd_dot_h[i] + c.qd_ddot_h[i] * b - c.qd_dot[i];
    return;
  }
  const double s = a / h, s2 = s * s, s3 = s2 * s, s4 = s3 * s, s5 = s4 * s;
  const double v0 = h * c.qd_dot[i], a0 = h * h * c.qd_ddot[i];
  const double v1 = h * c.qd_dot_h[i], a1 = h * h * c.qd_ddot_h[i], p1 = c.qd_delta_h[i];
  dq = v0 * (s - 6 * s3 + 8 * s4 - 3 * s5) + a0 * (0.5 * s2 - 1.5 * s3 + 1.5 * s4 - 0.5 * s5) +
       a1 * (0.5 * s3 - s4 + 0.5 * s5) + v1 * (-4 * s3 + 7 * s4 - 3 * s5) +
       p1 * (10 * s3 - 15 * s4 + 6 * s5);
  dq_dot = (v0 * (1 - 18 * s2 + 32 * s3 - 15 * s4) + a0 * (s - 4.5 * s2 + 6 * s3 - 2.5 * s4) +
            a1 * (1.5 * s2 - 4 * s3 + 2.5 * s4) + v1 * (-12 * s2 + 28 * s3 - 15 * s4) +
            p1 * (30 * s2 - 60 * s3 + 30 * s4)) /
               h -
           c.qd_dot[i];  // p'(a) is the rate itself
}

/// RT. The effort the drives apply `age_s` after the command's state, measuring (q, q̇). True
/// when the box clipped it. A non-finite measurement gives tau (the drives never apply NaN).
inline bool drive_effort(const TorquePdCommand& c, const JointVector& q, const JointVector& q_dot,
                         double age_s, JointVector& out) noexcept {
  out.resize(c.tau.size());
  bool clipped = false;
  for (int i = 0; i < c.tau.size(); ++i) {
    double dq = 0, dq_dot = 0;
    if (age_s > 0) reference_offset(c, i, age_s, dq, dq_dot);
    const double e = dq - (q[i] - c.q_at[i]);
    const double e_dot = dq_dot - (q_dot[i] - c.q_dot_at[i]);
    double v = c.tau[i] + (c.kp[i] * e + c.kd[i] * e_dot);
    if (!std::isfinite(v)) v = c.tau[i];
    out[i] = std::clamp(v, c.tau_min[i], c.tau_max[i]);
    clipped = clipped || out[i] != v;
  }
  return clipped;
}

}  // namespace pkm::sim
