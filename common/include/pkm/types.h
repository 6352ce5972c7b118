#pragma once
// Vector and matrix types shared by every pure library (robots, trajectory, controllers).
//
// Why bounded-dynamic instead of fixed-size: one interface serves robots with 3..6 actuators and
// 3..4 platform DOF, yet every type below keeps its storage inline (MaxRows/MaxCols are
// compile-time), so no Eigen operation on them touches the heap. The real-time path relies on
// this; tests check it with a counting operator new.
#include <Eigen/Core>

namespace pkm {

inline constexpr int kMaxActuators = 6;   // n: ARROW has the most (6 linear motors)
inline constexpr int kMaxDof = 4;         // m: 3T1R robots
inline constexpr int kMaxParameters = 8;  // p: dynamic parameters in a regressor

/// q, q̇, q̈, Γ: one entry per actuator (rad or m; N·m or N).
using JointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxActuators, 1>;
/// X, Ẋ, Ẍ: the robot's platform DOF only (m and rad), in the order of Robot::dof_axes().
using PoseVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxDof, 1>;
/// Jm (n×m): q̇ = Jm Ẋ.
using InverseJacobian =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxActuators, kMaxDof>;
/// Jm⁺ (m×n) and other pose-by-joint maps.
using ForwardJacobian =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDof, kMaxActuators>;
/// M(q), C(q,q̇), R (n×n).
using JointMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxActuators, kMaxActuators>;
/// Task-space inertia and friends (m×m).
using PoseMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDof, kMaxDof>;
/// Φ: dynamic parameters, named by Robot::parameter_names().
using ParameterVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxParameters, 1>;
/// Y(q, q̇, q̈) (n×p).
using Regressor =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxActuators, kMaxParameters>;

/// A point in the thesis's full 3T1R coordinates: x, y, z [m], α about the vertical [rad].
/// Trajectories are written in these; each robot keeps the axes it has.
using Xyza = Eigen::Vector4d;

}  // namespace pkm
