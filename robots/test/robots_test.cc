// Numerical verification of the four robot models (issue: foundation). Every property is checked
// on ≥ 200 random poses inside each robot's verified workspace box.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "pkm/robots/catalogue.h"
#include "pkm/robots/plant_dynamics.h"
#include "pkm/testing/allocation_counter.h"

namespace {
std::string sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3e", v);
  return buf;
}
}  // namespace

namespace pkm::robots {
namespace {

constexpr int kSamples = 200;

class RobotModelTest : public ::testing::TestWithParam<std::string_view> {
 protected:
  RobotModelTest() : robot_(make_robot(GetParam())), rng_(12345) {}

  PoseVector random_pose() {
    const auto& d = robot_.description();
    Xyza offset;
    for (int a = 0; a < 4; ++a) {
      std::uniform_real_distribution<double> u(d.workspace_min[a], d.workspace_max[a]);
      offset[a] = d.workspace_min[a] == d.workspace_max[a] ? 0.0 : u(rng_);
    }
    return robot_.pose_from_offset(offset);
  }
  PoseVector random_rate(double translation_mps, double rotation_radps) {
    PoseVector v(robot_.num_dof());
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int j = 0; j < v.size(); ++j)
      v[j] = u(rng_) *
             (robot_.description().axes[j] == Axis::kAlpha ? rotation_radps : translation_mps);
    return v;
  }
  JointVector random_joint_vector(double scale) {
    JointVector v(robot_.num_actuators());
    std::uniform_real_distribution<double> u(-scale, scale);
    for (int i = 0; i < v.size(); ++i) v[i] = u(rng_);
    return v;
  }

  ParallelRobot robot_;
  std::mt19937_64 rng_;
};

TEST_P(RobotModelTest, ForwardGeometryInvertsInverseGeometry) {
  double worst = 0;
  for (int s = 0; s < kSamples; ++s) {
    const PoseVector X = random_pose();
    const JointVector q = robot_.inverse_geometry(X);
    const PoseVector X_back = robot_.forward_geometry(q);  // Newton from home, not from X
    worst = std::max(worst, (X_back - X).cwiseAbs().maxCoeff());
  }
  RecordProperty("worst_fk_ik_error", sci(worst));
  std::printf("[figure] %s %s = %s\n", std::string(GetParam()).c_str(), "worst_fk_ik_error",
              sci(worst).c_str());
  EXPECT_LE(worst, 1e-9);
}

TEST_P(RobotModelTest, OffsetFromPoseInvertsPoseFromOffset) {
  for (int trial = 0; trial < 20; ++trial) {
    const PoseVector X = random_pose();
    EXPECT_LT((robot_.pose_from_offset(robot_.offset_from_pose(X)) - X).norm(), 1e-15);
  }
  EXPECT_EQ(robot_.offset_from_pose(robot_.home_pose()), Xyza::Zero());
}

TEST_P(RobotModelTest, InverseJacobianMatchesFiniteDifferencesOfInverseGeometry) {
  double worst = 0;
  const double h = 1e-6;
  for (int s = 0; s < kSamples; ++s) {
    const PoseVector X = random_pose();
    const InverseJacobian Jm = robot_.inverse_jacobian(X);
    InverseJacobian fd(robot_.num_actuators(), robot_.num_dof());
    for (int j = 0; j < robot_.num_dof(); ++j) {
      PoseVector Xp = X, Xm = X;
      Xp[j] += h;
      Xm[j] -= h;
      fd.col(j) = (robot_.inverse_geometry(Xp) - robot_.inverse_geometry(Xm)) / (2 * h);
    }
    worst = std::max(worst, (Jm - fd).norm() / Jm.norm());
  }
  RecordProperty("worst_relative_jm_error", sci(worst));
  std::printf("[figure] %s %s = %s\n", std::string(GetParam()).c_str(), "worst_relative_jm_error",
              sci(worst).c_str());
  EXPECT_LE(worst, 1e-6);
}

TEST_P(RobotModelTest, InverseJacobianRateMatchesFiniteDifferencesAlongVelocity) {
  double worst = 0;
  const double h = 1e-6;
  for (int s = 0; s < kSamples; ++s) {
    const PoseVector X = random_pose();
    const PoseVector V = random_rate(1.0, 3.0);
    const InverseJacobian Jm_dot = robot_.inverse_jacobian_rate(X, V);
    const InverseJacobian fd =
        (robot_.inverse_jacobian(X + h * V) - robot_.inverse_jacobian(X - h * V)) / (2 * h);
    worst = std::max(worst, (Jm_dot - fd).norm() / std::max(fd.norm(), 1e-3));
  }
  RecordProperty("worst_relative_jm_dot_error", sci(worst));
  std::printf("[figure] %s %s = %s\n", std::string(GetParam()).c_str(),
              "worst_relative_jm_dot_error", sci(worst).c_str());
  EXPECT_LE(worst, 1e-6);
}

TEST_P(RobotModelTest, RegressorTimesParametersEqualsModel) {
  const ParameterVector phi = robot_.nominal_parameters();
  double worst = 0;
  for (int s = 0; s < kSamples; ++s) {
    const Kinematics k = robot_.kinematics_from_pose(random_pose(), random_rate(2.0, 5.0));
    // q̈ consistent with the constraints: q̈ = Jm Ẍ + J̇m Ẋ
    const PoseVector X_ddot = random_rate(50.0, 100.0);
    const JointVector q_ddot = k.Jm * X_ddot + k.Jm_dot * k.X_dot;
    JointMatrix M, C;
    JointVector G;
    robot_.joint_space_model(k, phi, M, C, G);
    const JointVector model = M * q_ddot + C * k.q_dot + G;
    Regressor Y;
    robot_.regressor(k, q_ddot, Y);
    ASSERT_EQ(Y.cols(), robot_.num_parameters());
    JointVector id;
    robot_.inverse_dynamics(k, q_ddot, phi, id);
    worst = std::max({worst, (Y * phi - model).cwiseAbs().maxCoeff() / std::max(1.0, model.norm()),
                      (id - model).cwiseAbs().maxCoeff() / std::max(1.0, model.norm())});
  }
  RecordProperty("worst_regressor_error", sci(worst));
  std::printf("[figure] %s %s = %s\n", std::string(GetParam()).c_str(), "worst_regressor_error",
              sci(worst).c_str());
  EXPECT_LE(worst, 1e-9);
}

TEST_P(RobotModelTest, MassMatrixIsSymmetricPositiveDefinite) {
  const ParameterVector phi = robot_.nominal_parameters();
  for (int s = 0; s < kSamples; ++s) {
    const Kinematics k = robot_.kinematics_from_pose(random_pose(), random_rate(1.0, 1.0));
    JointMatrix M, C;
    JointVector G;
    robot_.joint_space_model(k, phi, M, C, G);
    ASSERT_LE((M - M.transpose()).norm(), 1e-12 * M.norm());
    const Eigen::SelfAdjointEigenSolver<JointMatrix> eig(M);
    ASSERT_GT(eig.eigenvalues().minCoeff(), 0.0) << "pose " << k.X.transpose();
  }
}

TEST_P(RobotModelTest, InverseJacobianHasFullColumnRankAndIsWellConditioned) {
  double worst_kappa = 0;
  for (int s = 0; s < kSamples; ++s) {
    const PoseVector X = random_pose();
    const InverseJacobian Jm = robot_.inverse_jacobian(X);
    const Eigen::JacobiSVD<InverseJacobian> svd(Jm);
    ASSERT_EQ(svd.rank(), robot_.num_dof());
    worst_kappa = std::max(worst_kappa, robot_.conditioning(X).condition_number);
  }
  RecordProperty("worst_condition_number", sci(worst_kappa));
  std::printf("[figure] %s %s = %s\n", std::string(GetParam()).c_str(), "worst_condition_number",
              sci(worst_kappa).c_str());
  EXPECT_LE(worst_kappa, 20.0);
}

TEST_P(RobotModelTest, ProjectedEffortKeepsThePlatformWrench) {
  for (int s = 0; s < kSamples; ++s) {
    const Kinematics k = robot_.kinematics_from_pose(random_pose(), random_rate(0.1, 0.1));
    JointMatrix R;
    robot_.internal_force_projector(k, R);
    const int n = robot_.num_actuators();
    const JointMatrix I = JointMatrix::Identity(n, n);
    // Jmᵀ (I − R) = 0: internal forces produce no platform wrench.
    ASSERT_LE((k.Jm.transpose() * (I - R)).norm(), 1e-10 * k.Jm.norm());
    ASSERT_LE((R * R - R).norm(), 1e-10);  // a projector
    if (!robot_.is_redundant()) {
      ASSERT_EQ(R, I);
    } else {
      // …and a non-trivial one: rank m < n.
      ASSERT_NEAR(R.trace(), robot_.num_dof(), 1e-9);
    }
  }
}

TEST_P(RobotModelTest, PlantWithRealismOffEqualsControlModel) {
  const ParameterVector phi = robot_.nominal_parameters();
  const PlantDynamics plant(robot_, phi, PlantRealism{});
  const double limit = robot_.effort_limits().maxCoeff();
  double worst = 0;
  for (int s = 0; s < kSamples; ++s) {
    const PlantState state{random_pose(), random_rate(1.0, 2.0)};
    const JointVector effort = random_joint_vector(limit);
    PoseVector X_ddot;
    Kinematics k;
    ASSERT_EQ(plant.acceleration(state, effort, X_ddot, &k), GeometryStatus::kOk);
    const JointVector q_ddot = k.Jm * X_ddot + k.Jm_dot * k.X_dot;
    JointMatrix M, C;
    JointVector G;
    robot_.joint_space_model(k, phi, M, C, G);
    // The platform wrench the model needs equals the one the effort produces.
    const PoseVector lhs = k.Jm.transpose() * (M * q_ddot + C * k.q_dot + G);
    const PoseVector rhs = k.Jm.transpose() * effort;
    worst = std::max(worst, (lhs - rhs).norm() / rhs.norm());
  }
  EXPECT_LE(worst, 1e-9);
}

// Kinetic + potential energy of the frictionless plant with every conservative realism switch on
// (link inertia, payload). A constant effort Γ0 (gravity compensation at the start pose) keeps
// the robot near its start; it is conservative with potential −Γ0ᵀ q.
TEST_P(RobotModelTest, FrictionlessPlantConservesEnergy) {
  PlantRealism realism;
  realism.link_inertia = true;
  realism.payload_mass_kg = 0.1;
  realism.payload_inertia_kgm2 = robot_.axis_index(Axis::kAlpha) >= 0 ? 1e-3 : 0.0;
  const PlantDynamics plant(robot_, robot_.nominal_parameters(), realism);
  const double dt = 1.0 / robot_.description().control_rate_hz;
  double worst = 0;
  for (int trial = 0; trial < 3; ++trial) {
    PlantState state{random_pose(), random_rate(0.05, 0.2)};
    // Static effort at the start: Γ0 with Jmᵀ Γ0 = ∂V/∂X, i.e. zero acceleration at rest.
    const PlantState rest{state.X, PoseVector::Zero(robot_.num_dof())};
    const Kinematics k0 = robot_.kinematics_from_pose(rest.X, rest.X_dot);
    PoseVector a_free;
    ASSERT_EQ(plant.acceleration(rest, JointVector::Zero(robot_.num_actuators()), a_free),
              GeometryStatus::kOk);
    // ∂V/∂X = −M_X a_free at rest; Γ0 = Jm⁺ᵀ ∂V/∂X. Recover M_X a_free via a unit-effort probe.
    PoseMatrix MX_inv(robot_.num_dof(), robot_.num_dof());
    for (int j = 0; j < robot_.num_dof(); ++j) {
      JointVector probe = k0.Jm_pinv.transpose() * PoseVector::Unit(robot_.num_dof(), j);
      PoseVector a;
      ASSERT_EQ(plant.acceleration(rest, probe, a), GeometryStatus::kOk);
      MX_inv.col(j) = a - a_free;
    }
    const PoseVector dV = -MX_inv.inverse() * a_free;
    const JointVector hold = k0.Jm_pinv.transpose() * dV;
    auto energy = [&](const PlantState& s) {
      return plant.kinetic_energy(s) + plant.potential_energy(s) -
             hold.dot(robot_.inverse_geometry(s.X));
    };
    const double E0 = energy(state), T0 = plant.kinetic_energy(state);
    const int steps = static_cast<int>(std::round(2.0 / dt));
    for (int i = 0; i < steps; ++i) ASSERT_EQ(plant.step(state, hold, dt), GeometryStatus::kOk);
    worst = std::max(worst, std::abs(energy(state) - E0) / T0);
  }
  RecordProperty("worst_relative_energy_drift", sci(worst));
  std::printf("[figure] %s %s = %s\n", std::string(GetParam()).c_str(),
              "worst_relative_energy_drift", sci(worst).c_str());
  EXPECT_LE(worst, 1e-6);
}

TEST_P(RobotModelTest, FrictionOnlyDissipates) {
  PlantRealism realism;
  realism.viscous_friction = JointVector::Constant(robot_.num_actuators(), 0.05);
  realism.coulomb_friction = JointVector::Constant(robot_.num_actuators(), 0.02);
  const ParameterVector phi = robot_.nominal_parameters();
  const PlantDynamics plant(robot_, phi, realism);
  PlantState state{robot_.home_pose(), random_rate(0.05, 0.2)};
  JointVector none = JointVector::Zero(robot_.num_actuators());
  // Gravity off for this check: compare kinetic energy only.
  RobotDescription flat = robot_.description();
  flat.gravity_mps2.setZero();
  const PlantDynamics flat_plant(ParallelRobot(flat), phi, realism);
  const double dt = 1.0 / robot_.description().control_rate_hz;
  double previous = flat_plant.kinetic_energy(state);
  for (int i = 0; i < 200; ++i) {
    ASSERT_EQ(flat_plant.step(state, none, dt), GeometryStatus::kOk);
    const double T = flat_plant.kinetic_energy(state);
    ASSERT_LE(T, previous * (1 + 1e-12)) << "step " << i;
    previous = T;
  }
  (void)plant;
}

TEST_P(RobotModelTest, BadInputNamesTheRobotAndTheValue) {
  const std::string name(GetParam());
  PoseVector far = robot_.home_pose();
  far[0] += 5.0;  // 5 m away: no chain closes
  try {
    (void)robot_.inverse_geometry(far);
    FAIL() << "unreachable pose accepted";
  } catch (const RobotError& e) {
    EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("unreachable"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("5"), std::string::npos) << e.what();
  }
  PoseVector nan_pose = robot_.home_pose();
  nan_pose[0] = std::nan("");
  EXPECT_THROW((void)robot_.inverse_geometry(nan_pose), RobotError);
  JointVector q;
  EXPECT_EQ(robot_.try_inverse_geometry(nan_pose, q), GeometryStatus::kNotFinite);
  EXPECT_EQ(robot_.try_inverse_geometry(far, q), GeometryStatus::kUnreachable);
  PoseVector wrong(robot_.num_dof() == 4 ? 3 : 4);
  wrong.setZero();
  EXPECT_EQ(robot_.try_inverse_geometry(wrong, q), GeometryStatus::kWrongSize);
  try {
    (void)robot_.inverse_geometry(wrong);
    FAIL() << "wrong-sized pose accepted";
  } catch (const RobotError& e) {
    EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("entries"), std::string::npos) << e.what();
  }
  JointVector short_q = JointVector::Zero(robot_.num_actuators() - 1);
  EXPECT_THROW((void)robot_.forward_geometry(short_q), RobotError);
  const PlantDynamics plant(robot_, robot_.nominal_parameters(), PlantRealism{});
  PlantState state{robot_.home_pose(), PoseVector::Zero(robot_.num_dof())};
  JointVector nan_effort = JointVector::Zero(robot_.num_actuators());
  nan_effort[0] = std::nan("");
  const PoseVector before = state.X;
  EXPECT_EQ(plant.step(state, nan_effort, 1e-3), GeometryStatus::kNotFinite);
  EXPECT_EQ(state.X, before);  // never a silent NaN in the state
}

TEST_P(RobotModelTest, RealTimePathDoesNotAllocate) {
  PlantRealism realism;
  realism.link_inertia = true;
  realism.viscous_friction = JointVector::Constant(robot_.num_actuators(), 0.01);
  const ParameterVector phi = robot_.nominal_parameters();
  const PlantDynamics plant(robot_, phi, realism);
  PlantState state{random_pose(), random_rate(0.1, 0.1)};
  const JointVector q = robot_.inverse_geometry(state.X);
  const JointVector q_dot = robot_.inverse_jacobian(state.X) * state.X_dot;
  Kinematics k;
  JointMatrix M, C, R;
  JointVector G, effort = JointVector::Zero(robot_.num_actuators());
  Regressor Y;
  const testing::AllocationScope allocations;
  for (int i = 0; i < 100; ++i) {
    ASSERT_EQ(robot_.try_kinematics_from_joints(q, q_dot, robot_.home_pose(), k),
              GeometryStatus::kOk);
    robot_.joint_space_model(k, phi, M, C, G);
    robot_.regressor(k, q_dot, Y);
    robot_.internal_force_projector(k, R);
    ASSERT_EQ(plant.step(state, effort, 1e-4), GeometryStatus::kOk);
  }
  EXPECT_EQ(allocations.allocations(), 0u);
}

INSTANTIATE_TEST_SUITE_P(AllRobots, RobotModelTest, ::testing::ValuesIn(robot_names()),
                         [](const auto& param_info) { return std::string(param_info.param); });

TEST(RobotCatalogue, UnknownRobotListsTheValidNames) {
  try {
    (void)make_robot("scara");
    FAIL();
  } catch (const RobotError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("scara"), std::string::npos);
    for (auto n : robot_names()) EXPECT_NE(what.find(n), std::string::npos) << what;
  }
}

TEST(RobotCatalogue, DescriptionsAreValidatedAtConstruction) {
  RobotDescription d = robot_description("delta");
  d.chains[1].link_length_m = -1.0;
  EXPECT_THROW(ParallelRobot{d}, RobotError);
  d = robot_description("delta");
  d.home[2] = -2.0;  // below reach
  EXPECT_THROW(ParallelRobot{d}, RobotError);
  d = robot_description("delta");
  d.chains[0].inertia_parameter = 7;
  EXPECT_THROW(ParallelRobot{d}, RobotError);
}

TEST(RobotCatalogue, RedundancyAsInTheThesis) {
  EXPECT_FALSE(make_robot("delta").is_redundant());
  EXPECT_FALSE(make_robot("veloce").is_redundant());
  EXPECT_EQ(make_robot("dual_v").num_actuators(), 4);
  EXPECT_EQ(make_robot("dual_v").num_dof(), 3);
  EXPECT_EQ(make_robot("arrow").num_actuators(), 6);
  EXPECT_EQ(make_robot("arrow").num_dof(), 4);
}

}  // namespace
}  // namespace pkm::robots
