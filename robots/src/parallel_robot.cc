#include "pkm/robots/parallel_robot.h"

#include <cmath>
#include <sstream>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/SVD>

namespace pkm::robots {
namespace {

constexpr double kSingularTransmission = 1e-9;  // |u·a'|/(|u||a'|) below this: serial singularity
constexpr double kNewtonResidual = 1e-12;       // rad or m
constexpr double kNewtonStep = 1e-13;           // m or rad: converged on a least-squares fit
constexpr int kNewtonIterations = 50;

bool all_finite(const auto& v) noexcept {
  return v.allFinite();
}

std::string describe(const auto& v) {
  std::ostringstream s;
  s.precision(9);
  s << "(";
  for (int i = 0; i < v.size(); ++i) s << (i ? ", " : "") << v[i];
  s << ")";
  return s.str();
}

bool is_translation(Axis a) {
  return a != Axis::kAlpha;
}
int axis_component(Axis a) {
  return static_cast<int>(a);
}  // x→0, y→1, z→2

}  // namespace

std::string_view to_string(GeometryStatus status) noexcept {
  switch (status) {
    case GeometryStatus::kOk:
      return "ok";
    case GeometryStatus::kWrongSize:
      return "wrong vector size";
    case GeometryStatus::kNotFinite:
      return "non-finite value";
    case GeometryStatus::kUnreachable:
      return "unreachable";
    case GeometryStatus::kSingular:
      return "singular";
    case GeometryStatus::kNoConvergence:
      return "forward geometry did not converge";
  }
  return "unknown";
}

ParallelRobot::ParallelRobot(RobotDescription description) : description_(std::move(description)) {
  const auto& d = description_;
  auto fail = [&](const std::string& what) { throw RobotError(d.name + ": " + what); };
  n_ = static_cast<int>(d.chains.size());
  m_ = static_cast<int>(d.axes.size());
  if (n_ < 1 || n_ > kMaxActuators)
    fail("needs 1.." + std::to_string(kMaxActuators) + " chains, has " + std::to_string(n_));
  if (m_ < 1 || m_ > kMaxDof || m_ > n_)
    fail("needs 1..min(n, 4) pose axes, has " + std::to_string(m_));
  for (int j = 0; j < m_; ++j) {
    int& slot = axis_index_[static_cast<int>(d.axes[j])];
    if (slot >= 0) fail("pose axis listed twice");
    slot = j;
  }
  if ((d.platform != PlatformKind::kTranslating) != (axis_index(Axis::kAlpha) >= 0))
    fail("platform kind and presence of the α axis disagree");
  if (d.home.size() != m_)
    fail("home pose has " + std::to_string(d.home.size()) + " entries, expected " +
         std::to_string(m_));
  const int p = static_cast<int>(d.parameter_names.size());
  if (p < 1 || p > kMaxParameters || d.nominal_parameters.size() != p)
    fail("parameter names and nominal values disagree in size");
  auto check_index = [&](int idx, bool optional, const std::string& what) {
    if ((idx < 0 && !optional) || idx >= p)
      fail(what + " index " + std::to_string(idx) + " outside Φ (size " + std::to_string(p) + ")");
  };
  check_index(d.platform_mass_parameter, false, "platform mass parameter");
  check_index(d.platform_inertia_parameter, axis_index(Axis::kAlpha) < 0,
              "platform inertia parameter");
  for (int i = 0; i < n_; ++i) {
    const auto& c = d.chains[i];
    const std::string chain = "chain " + std::to_string(i + 1) + ": ";
    if (std::abs(c.u.norm() - 1.0) > 1e-12) fail(chain + "u must be a unit vector");
    if (c.kind == ActuatorKind::kRotary) {
      if (std::abs(c.w.norm() - 1.0) > 1e-12 || std::abs(c.u.dot(c.w)) > 1e-12)
        fail(chain + "w must be a unit vector ⊥ u");
      if (!(c.arm_length_m > 0)) fail(chain + "arm length must be > 0");
    }
    if (!(c.link_length_m > 0)) fail(chain + "link length must be > 0");
    if (c.branch != 1 && c.branch != -1) fail(chain + "branch must be ±1");
    if (!(c.effort_limit > 0)) fail(chain + "effort limit must be > 0");
    if (!(c.joint_min < c.joint_max)) fail(chain + "joint range must satisfy min < max");
    check_index(c.inertia_parameter, false, chain + "inertia parameter");
    check_index(c.gravity_parameter, true, chain + "gravity parameter");
  }
  translation_jacobian_.setZero(3, m_);
  for (int a = 0; a < 3; ++a)
    if (axis_index_[a] >= 0) translation_jacobian_(a, axis_index_[a]) = 1.0;
  JointVector q;
  if (const auto s = try_inverse_geometry(d.home, q); s != GeometryStatus::kOk)
    fail("home pose " + describe(d.home) + " is " + std::string(to_string(s)));
}

JointVector ParallelRobot::effort_limits() const {
  JointVector l(n_);
  for (int i = 0; i < n_; ++i) l[i] = description_.chains[i].effort_limit;
  return l;
}

PoseVector ParallelRobot::pose_from_offset(const Xyza& offset) const {
  PoseVector X = home_pose();
  for (int a = 0; a < 4; ++a) {
    if (axis_index_[a] >= 0) {
      X[axis_index_[a]] += offset[a];
    } else if (offset[a] != 0.0) {
      throw RobotError(name() + ": offset " + describe(offset) + " moves along axis " + "xyzα"[a] +
                       std::string(" which this robot does not have"));
    }
  }
  return X;
}

Xyza ParallelRobot::offset_from_pose(const PoseVector& X) const noexcept {
  Xyza offset = Xyza::Zero();
  for (int a = 0; a < 4; ++a)
    if (axis_index_[a] >= 0) offset[a] = X[axis_index_[a]] - home_pose()[axis_index_[a]];
  return offset;
}

Eigen::Vector3d ParallelRobot::platform_position(const PoseVector& X) const noexcept {
  Eigen::Vector3d P = Eigen::Vector3d::Zero();
  for (int a = 0; a < 3; ++a)
    if (axis_index_[a] >= 0) P[a] = X[axis_index_[a]];
  return P;
}

void ParallelRobot::attachment(int i, const PoseVector& X, const PoseVector* X_dot,
                               Eigen::Vector3d& b, PointJacobian& J_b,
                               PointJacobian& J_b_dot) const noexcept {
  const auto& c = description_.chains[i];
  J_b = translation_jacobian_;  // the constant part: ∂P/∂X
  if (X_dot) J_b_dot.setZero(3, m_);
  b = platform_position(X);
  const int ia = axis_index(Axis::kAlpha);
  switch (description_.platform) {
    case PlatformKind::kTranslating:
      b += c.attachment_m;
      break;
    case PlatformKind::kRigidRotating: {
      const double ca = std::cos(X[ia]), sa = std::sin(X[ia]);
      const Eigen::Vector3d& r = c.attachment_m;
      b += Eigen::Vector3d(ca * r.x() - sa * r.y(), sa * r.x() + ca * r.y(), r.z());
      J_b.col(ia) << -sa * r.x() - ca * r.y(), ca * r.x() - sa * r.y(), 0.0;  // ∂(Rz c)/∂α
      if (X_dot) {
        const double w = (*X_dot)[ia];
        J_b_dot.col(ia) << w * (-ca * r.x() + sa * r.y()), w * (-sa * r.x() - ca * r.y()), 0.0;
      }
      break;
    }
    case PlatformKind::kArticulatedPlate:
      // Sub-plate slide s_i ρ α along y (robot_description.h); linear in X, so J̇_b = 0.
      b += c.attachment_m;
      b.y() += c.plate_slide * description_.plate_ratio_m * X[ia];
      J_b(1, ia) = c.plate_slide * description_.plate_ratio_m;
      break;
  }
}

void ParallelRobot::proximal(int i, double q, double cq, double sq, Eigen::Vector3d& a,
                             Eigen::Vector3d& a_d, Eigen::Vector3d& a_dd) const noexcept {
  const auto& c = description_.chains[i];
  if (c.kind == ActuatorKind::kRotary) {
    const double r = c.arm_length_m;
    a = c.origin_m + r * (cq * c.u + sq * c.w);
    a_d = r * (-sq * c.u + cq * c.w);
    a_dd = -r * (cq * c.u + sq * c.w);
  } else {
    a = c.origin_m + q * c.u;
    a_d = c.u;
    a_dd.setZero();
  }
}

Eigen::Vector3d ParallelRobot::attachment_point(int i, const PoseVector& X) const noexcept {
  const auto& c = description_.chains[i];
  Eigen::Vector3d b = platform_position(X);
  switch (description_.platform) {
    case PlatformKind::kTranslating:
      return b + c.attachment_m;
    case PlatformKind::kRigidRotating: {
      const double alpha = X[axis_index(Axis::kAlpha)];
      const double ca = std::cos(alpha), sa = std::sin(alpha);
      const Eigen::Vector3d& r = c.attachment_m;
      return b + Eigen::Vector3d(ca * r.x() - sa * r.y(), sa * r.x() + ca * r.y(), r.z());
    }
    case PlatformKind::kArticulatedPlate:
      b += c.attachment_m;
      b.y() += c.plate_slide * description_.plate_ratio_m * X[axis_index(Axis::kAlpha)];
      return b;
  }
  return b;
}

GeometryStatus ParallelRobot::solve_chain(int i, const Eigen::Vector3d& b, double& q,
                                          double& closure_margin, double* cos_q,
                                          double* sin_q) const noexcept {
  const auto& c = description_.chains[i];
  const Eigen::Vector3d d = b - c.origin_m;
  const double L = c.link_length_m;
  if (c.kind == ActuatorKind::kRotary) {
    // |d − r(cos q u + sin q w)|² = L²  ⇔  E cos q + F sin q = K
    const double r = c.arm_length_m;
    const double E = 2.0 * r * d.dot(c.u), F = 2.0 * r * d.dot(c.w);
    const double K = d.squaredNorm() + r * r - L * L;
    const double rho = std::sqrt(E * E + F * F);        // no overflow risk at these scales
    if (rho < 1e-12) return GeometryStatus::kSingular;  // b on the rotation axis
    const double cosine = K / rho;
    if (std::abs(cosine) > 1.0) return GeometryStatus::kUnreachable;
    closure_margin = 1.0 - std::abs(cosine);
    q = std::atan2(F, E) + c.branch * std::acos(cosine);
    if (cos_q) {  // q = φ ± θ with cos φ = E/ρ, sin φ = F/ρ, cos θ = K/ρ: no sincos needed
      const double sin_theta = c.branch * std::sqrt(std::max(0.0, 1.0 - cosine * cosine));
      *cos_q = (E * cosine - F * sin_theta) / rho;
      *sin_q = (F * cosine + E * sin_theta) / rho;
    }
    // One representative per pose: q in [joint_min, joint_min + 2π), so a chain whose range
    // straddles ±π (Dual-V's outer cranks) never jumps by 2π along a motion.
    q -= 2.0 * M_PI * std::floor((q - c.joint_min) / (2.0 * M_PI));
  } else {
    // |d − q e|² = L²  ⇔  q² − 2 (d·e) q + |d|² − L² = 0
    const double de = d.dot(c.u);
    const double disc = de * de - d.squaredNorm() + L * L;
    if (disc < 0.0) return GeometryStatus::kUnreachable;
    closure_margin = std::sqrt(disc) / L;
    q = de + c.branch * std::sqrt(disc);
  }
  if (q < c.joint_min || q > c.joint_max) return GeometryStatus::kUnreachable;
  return GeometryStatus::kOk;
}

GeometryStatus ParallelRobot::try_inverse_geometry(const PoseVector& X,
                                                   JointVector& q) const noexcept {
  if (!size_ok(X)) return GeometryStatus::kWrongSize;
  if (!all_finite(X)) return GeometryStatus::kNotFinite;
  q.resize(n_);
  double margin = 0;
  for (int i = 0; i < n_; ++i)
    if (const auto s = solve_chain(i, attachment_point(i, X), q[i], margin);
        s != GeometryStatus::kOk)
      return s;
  return GeometryStatus::kOk;
}

JointVector ParallelRobot::inverse_geometry(const PoseVector& X) const {
  JointVector q;
  if (!size_ok(X))
    throw RobotError(name() + ": pose " + describe(X) + " has " + std::to_string(X.size()) +
                     " entries, expected " + std::to_string(m_));
  if (!all_finite(X)) throw RobotError(name() + ": pose " + describe(X) + " is not finite");
  for (int i = 0; i < n_; ++i) {
    double qi = 0, margin = 0;
    if (const auto s = solve_chain(i, attachment_point(i, X), qi, margin); s != GeometryStatus::kOk)
      throw RobotError(name() + ": pose " + describe(X) + " is " + std::string(to_string(s)) +
                       " for chain " + std::to_string(i + 1));
  }
  (void)try_inverse_geometry(X, q);
  return q;
}

namespace {
// Jm⁺ = (JmᵀJm)⁻¹Jmᵀ; fails (singular) when Jm loses column rank. Dispatched on m so the m×m
// factorisation runs on fixed-size (unrolled) Eigen types.
template <int M>
GeometryStatus pseudo_inverse_fixed(const InverseJacobian& Jm, ForwardJacobian& pinv) noexcept {
  const Eigen::Matrix<double, M, M> JtJ = Jm.transpose() * Jm;
  const Eigen::LLT<Eigen::Matrix<double, M, M>> llt(JtJ);
  if (llt.info() != Eigen::Success) return GeometryStatus::kSingular;
  // Reject numerically rank-deficient Jm: smallest pivot relative to the largest diagonal.
  if (llt.matrixLLT().diagonal().minCoeff() < 1e-7 * std::sqrt(JtJ.diagonal().maxCoeff()))
    return GeometryStatus::kSingular;
  // (JᵀJ)⁻¹ in closed form (Eigen's cofactor inverse for M ≤ 4; κ(JᵀJ) ≤ 1e4 in the
  // workspace), then a coefficient-based product: no blocked solver paths on the RT path.
  const Eigen::Matrix<double, M, M> inverse = JtJ.inverse();
  pinv.noalias() = inverse.lazyProduct(Jm.transpose());
  return GeometryStatus::kOk;
}
GeometryStatus pseudo_inverse(const InverseJacobian& Jm, ForwardJacobian& pinv) noexcept {
  switch (Jm.cols()) {
    case 1:
      return pseudo_inverse_fixed<1>(Jm, pinv);
    case 2:
      return pseudo_inverse_fixed<2>(Jm, pinv);
    case 3:
      return pseudo_inverse_fixed<3>(Jm, pinv);
    default:
      return pseudo_inverse_fixed<4>(Jm, pinv);
  }
}
}  // namespace

GeometryStatus ParallelRobot::close_chain(int i, const PoseVector& X, const PoseVector* X_dot,
                                          ChainClosure& c) const noexcept {
  attachment(i, X, X_dot, c.b, c.J_b, c.J_b_dot);
  double cos_q = 0, sin_q = 0;
  if (auto s = solve_chain(i, c.b, c.q, c.closure_margin, &cos_q, &sin_q); s != GeometryStatus::kOk)
    return s;
  proximal(i, c.q, cos_q, sin_q, c.a, c.a_d, c.a_dd);
  c.u = c.b - c.a;
  // Differentiating |b − a|² = L²: uᵀ(J_b Ẋ − a' q̇) = 0  ⇒  q̇_i = (uᵀ J_b / u·a') Ẋ
  c.den = c.u.dot(c.a_d);
  c.transmission = std::abs(c.den) / (c.u.norm() * c.a_d.norm());
  if (c.transmission < kSingularTransmission) return GeometryStatus::kSingular;
  c.Jm_row = (c.u.transpose() * c.J_b) / c.den;
  if (X_dot) {
    const double q_dot = c.Jm_row.dot(*X_dot);
    const Eigen::Vector3d u_dot = c.J_b * *X_dot - c.a_d * q_dot;
    // d/dt [uᵀJ_b / (u·a')] by the quotient rule, with d/dt a' = a'' q̇.
    const double den_dot = u_dot.dot(c.a_d) + c.u.dot(c.a_dd) * q_dot;
    c.Jm_dot_row =
        (u_dot.transpose() * c.J_b + c.u.transpose() * c.J_b_dot - c.Jm_row * den_dot) / c.den;
  }
  return GeometryStatus::kOk;
}

GeometryStatus ParallelRobot::try_inverse_jacobian(const PoseVector& X,
                                                   InverseJacobian& Jm) const noexcept {
  if (!size_ok(X)) return GeometryStatus::kWrongSize;
  if (!all_finite(X)) return GeometryStatus::kNotFinite;
  Jm.resize(n_, m_);
  ChainClosure c;
  for (int i = 0; i < n_; ++i) {
    if (auto s = close_chain(i, X, nullptr, c); s != GeometryStatus::kOk) return s;
    Jm.row(i) = c.Jm_row;
  }
  return GeometryStatus::kOk;
}

GeometryStatus ParallelRobot::try_inverse_jacobian_rate(const PoseVector& X,
                                                        const PoseVector& X_dot,
                                                        InverseJacobian& Jm_dot) const noexcept {
  if (!size_ok(X) || !size_ok(X_dot)) return GeometryStatus::kWrongSize;
  if (!all_finite(X) || !all_finite(X_dot)) return GeometryStatus::kNotFinite;
  Jm_dot.resize(n_, m_);
  ChainClosure c;
  for (int i = 0; i < n_; ++i) {
    if (auto s = close_chain(i, X, &X_dot, c); s != GeometryStatus::kOk) return s;
    Jm_dot.row(i) = c.Jm_dot_row;
  }
  return GeometryStatus::kOk;
}

InverseJacobian ParallelRobot::inverse_jacobian(const PoseVector& X) const {
  InverseJacobian Jm;
  if (const auto s = try_inverse_jacobian(X, Jm); s != GeometryStatus::kOk)
    throw RobotError(name() + ": Jm at pose " + describe(X) + ": " + std::string(to_string(s)));
  return Jm;
}

InverseJacobian ParallelRobot::inverse_jacobian_rate(const PoseVector& X,
                                                     const PoseVector& X_dot) const {
  InverseJacobian J;
  if (const auto s = try_inverse_jacobian_rate(X, X_dot, J); s != GeometryStatus::kOk)
    throw RobotError(name() + ": J̇m at pose " + describe(X) + ", rate " + describe(X_dot) + ": " +
                     std::string(to_string(s)));
  return J;
}

GeometryStatus ParallelRobot::try_kinematics_from_pose(const PoseVector& X, const PoseVector& X_dot,
                                                       Kinematics& k, ChainTermsArray* terms,
                                                       bool with_pseudo_inverse) const noexcept {
  if (!size_ok(X) || !size_ok(X_dot)) return GeometryStatus::kWrongSize;
  if (!all_finite(X) || !all_finite(X_dot)) return GeometryStatus::kNotFinite;
  k.q.resize(n_);
  k.q_dot.resize(n_);
  k.Jm.resize(n_, m_);
  k.Jm_dot.resize(n_, m_);
  ChainClosure c;
  for (int i = 0; i < n_; ++i) {  // one closure per chain gives q_i, its Jm row and J̇m row
    if (auto s = close_chain(i, X, &X_dot, c); s != GeometryStatus::kOk) return s;
    k.q[i] = c.q;
    k.Jm.row(i) = c.Jm_row;
    k.Jm_dot.row(i) = c.Jm_dot_row;
    k.q_dot[i] = c.Jm_row.dot(X_dot);
    if (terms) fill_chain_terms(i, c, X_dot, k.q_dot[i], (*terms)[i]);
  }
  if (with_pseudo_inverse)
    if (auto s = pseudo_inverse(k.Jm, k.Jm_pinv); s != GeometryStatus::kOk) return s;
  k.X = X;
  k.X_dot = X_dot;
  return GeometryStatus::kOk;
}

void ParallelRobot::fill_chain_terms(int i, const ChainClosure& c, const PoseVector& X_dot,
                                     double q_dot, ChainTerms& out) const noexcept {
  const auto& d = description_.chains[i];
  out.link = c.u;
  out.link_jacobian = c.J_b - c.a_d * c.Jm_row;
  // ü = J_b Ẍ + J̇_b Ẋ − a' q̈ − a'' q̇², with q̈ = Jm Ẍ + J̇m Ẋ
  out.link_bias = c.J_b_dot * X_dot - c.a_d * c.Jm_dot_row.dot(X_dot) - c.a_dd * (q_dot * q_dot);
  if (d.kind == ActuatorKind::kRotary) {
    out.unit_tangent = c.a_d / d.arm_length_m;
    out.proximal_offset = (c.a - d.origin_m) / d.arm_length_m;
  } else {
    out.unit_tangent = d.u;
    out.proximal_offset = c.q * d.u;
  }
}

Kinematics ParallelRobot::kinematics_from_pose(const PoseVector& X, const PoseVector& X_dot) const {
  Kinematics k;
  if (const auto s = try_kinematics_from_pose(X, X_dot, k); s != GeometryStatus::kOk)
    throw RobotError(name() + ": kinematics at pose " + describe(X) + ", rate " + describe(X_dot) +
                     ": " + std::string(to_string(s)));
  return k;
}

GeometryStatus ParallelRobot::closure_pass(const PoseVector& X, JointVector& q,
                                           InverseJacobian& Jm) const noexcept {
  q.resize(n_);
  Jm.resize(n_, m_);
  ChainClosure c;
  for (int i = 0; i < n_; ++i) {
    if (auto s = close_chain(i, X, nullptr, c); s != GeometryStatus::kOk) return s;
    q[i] = c.q;
    Jm.row(i) = c.Jm_row;
  }
  return GeometryStatus::kOk;
}

GeometryStatus ParallelRobot::newton_forward_geometry(const JointVector& q, const PoseVector& guess,
                                                      PoseVector& X,
                                                      ForwardJacobian& pinv) const noexcept {
  if (q.size() != n_ || !size_ok(guess)) return GeometryStatus::kWrongSize;
  if (!all_finite(q) || !all_finite(guess)) return GeometryStatus::kNotFinite;
  auto residual_of = [&](const JointVector& q_X) {
    JointVector r = q - q_X;
    for (int i = 0; i < n_; ++i)  // rotary joints: compare angles modulo 2π
      if (description_.chains[i].kind == ActuatorKind::kRotary)
        r[i] = std::remainder(r[i], 2.0 * M_PI);
    return r;
  };
  X = guess;
  JointVector q_X;
  InverseJacobian Jm;
  if (closure_pass(X, q_X, Jm) != GeometryStatus::kOk) {
    X = home_pose();  // an unusable guess: restart from home
    if (auto s = closure_pass(X, q_X, Jm); s != GeometryStatus::kOk) return s;
  }
  JointVector residual = residual_of(q_X);
  for (int it = 0; it < kNewtonIterations; ++it) {
    // One closure pass per iterate gives both IK(X) and Jm(X).
    if (auto s = pseudo_inverse(Jm, pinv); s != GeometryStatus::kOk) return s;
    if (residual.cwiseAbs().maxCoeff() < kNewtonResidual) return GeometryStatus::kOk;
    const PoseVector step = pinv * residual;  // Gauss–Newton (least squares when n > m)
    // Backtrack while the step leaves the workspace or does not reduce the residual.
    double scale = 1.0;
    PoseVector X_next;
    JointVector q_next, r_next;
    InverseJacobian Jm_next;
    bool accepted = false;
    for (int halving = 0; halving < 20 && !accepted; ++halving, scale *= 0.5) {
      X_next = X + scale * step;
      if (closure_pass(X_next, q_next, Jm_next) != GeometryStatus::kOk) continue;
      r_next = residual_of(q_next);
      accepted = r_next.norm() <= residual.norm() * (1.0 + 1e-12) || scale < 1e-3;
    }
    if (!accepted) return GeometryStatus::kNoConvergence;
    X = X_next;
    Jm = Jm_next;
    residual = r_next;
    // A redundant robot's measured q need not be consistent: converged once the step vanishes.
    if (step.cwiseAbs().maxCoeff() * scale < kNewtonStep) return pseudo_inverse(Jm, pinv);
  }
  return GeometryStatus::kNoConvergence;
}

GeometryStatus ParallelRobot::try_forward_geometry(const JointVector& q, const PoseVector& guess,
                                                   PoseVector& X) const noexcept {
  ForwardJacobian pinv;
  return newton_forward_geometry(q, guess, X, pinv);
}

PoseVector ParallelRobot::forward_geometry(const JointVector& q, const PoseVector& guess) const {
  PoseVector X;
  if (q.size() != n_)
    throw RobotError(name() + ": joint vector " + describe(q) + " has " + std::to_string(q.size()) +
                     " entries, expected " + std::to_string(n_));
  if (const auto s = try_forward_geometry(q, guess, X); s != GeometryStatus::kOk)
    throw RobotError(name() + ": forward geometry of q = " + describe(q) + ": " +
                     std::string(to_string(s)));
  return X;
}

GeometryStatus ParallelRobot::try_kinematics_from_joints(const JointVector& q,
                                                         const JointVector& q_dot,
                                                         const PoseVector& guess,
                                                         Kinematics& k) const noexcept {
  if (q_dot.size() != n_) return GeometryStatus::kWrongSize;
  if (!all_finite(q_dot)) return GeometryStatus::kNotFinite;
  PoseVector X;
  ForwardJacobian pinv;  // Jm⁺ at the converged X, from the last Newton iterate
  if (auto s = newton_forward_geometry(q, guess, X, pinv); s != GeometryStatus::kOk) return s;
  const PoseVector X_dot = pinv * q_dot;
  if (auto s = try_kinematics_from_pose(X, X_dot, k, nullptr, false); s != GeometryStatus::kOk)
    return s;
  k.Jm_pinv = pinv;
  k.q = q;  // keep the measurement itself (it may differ from IK(X) by noise)
  k.q_dot = q_dot;
  return GeometryStatus::kOk;
}

ParallelRobot::Conditioning ParallelRobot::conditioning(const PoseVector& X) const {
  Conditioning c;
  InverseJacobian Jm = inverse_jacobian(X);
  const int ia = axis_index(Axis::kAlpha);
  if (ia >= 0) Jm.col(ia) /= description_.characteristic_length_m;
  const Eigen::JacobiSVD<InverseJacobian> svd(Jm);
  const auto& s = svd.singularValues();
  c.condition_number = s[0] / s[s.size() - 1];
  c.min_transmission = 1.0;
  c.min_closure_margin = 1.0;
  ChainClosure chain;
  for (int i = 0; i < n_; ++i) {
    (void)close_chain(i, X, nullptr, chain);  // X is reachable: inverse_jacobian succeeded
    c.min_transmission = std::min(c.min_transmission, chain.transmission);
    c.min_closure_margin = std::min(c.min_closure_margin, chain.closure_margin);
  }
  return c;
}

Eigen::Vector3d ParallelRobot::unit_tangent(int i, double q) const noexcept {
  const auto& c = description_.chains[i];
  if (c.kind == ActuatorKind::kLinear) return c.u;
  return -std::sin(q) * c.u + std::cos(q) * c.w;  // a'(q) / r
}

// ---- joint-space model ----------------------------------------------------------------------

namespace {
// Φ → the lumped quantities of the two-point-mass model: Ia_i, γ_i and diag(Mp).
void lump(const RobotDescription& d, int n, int m, const ParameterVector& phi, JointVector& inertia,
          JointVector& gravity, PoseVector& platform) noexcept {
  inertia.resize(n);
  gravity.resize(n);
  for (int i = 0; i < n; ++i) {
    const auto& c = d.chains[i];
    inertia[i] = phi[c.inertia_parameter];
    gravity[i] = c.gravity_parameter >= 0 ? phi[c.gravity_parameter] : 0.0;
  }
  platform.resize(m);
  for (int j = 0; j < m; ++j)
    platform[j] = is_translation(d.axes[j]) ? phi[d.platform_mass_parameter]
                                            : phi[d.platform_inertia_parameter];
}
}  // namespace

void ParallelRobot::joint_space_model(const Kinematics& k, const ParameterVector& phi,
                                      JointMatrix& M, JointMatrix& C,
                                      JointVector& G) const noexcept {
  JointVector Ia, gamma;
  PoseVector mp;
  lump(description_, n_, m_, phi, Ia, gamma, mp);
  const ForwardJacobian& A = k.Jm_pinv;
  const ForwardJacobian MpA = mp.asDiagonal() * A;
  M.noalias() = A.transpose() * MpA;  // Jm⁺ᵀ Mp Jm⁺
  M.diagonal() += Ia;
  // C = −Jm⁺ᵀ Mp Jm⁺ J̇m Jm⁺ (spec §3.3 with the corrected factor)
  const PoseMatrix MpAJd = MpA * k.Jm_dot;  // m×m
  C.noalias() = -(A.transpose() * (MpAJd * A));
  PoseVector gp(m_);
  for (int j = 0; j < m_; ++j)
    gp[j] = is_translation(description_.axes[j])
                ? -mp[j] * description_.gravity_mps2[axis_component(description_.axes[j])]
                : 0.0;
  G.noalias() = A.transpose() * gp;
  for (int i = 0; i < n_; ++i)
    if (gamma[i] != 0.0)  // ∂V_i/∂q_i
      G[i] -= gamma[i] * description_.gravity_mps2.dot(unit_tangent(i, k.q[i]));
}

void ParallelRobot::inverse_dynamics(const Kinematics& k, const JointVector& q_ddot,
                                     const ParameterVector& phi,
                                     JointVector& effort) const noexcept {
  Regressor Y;
  regressor(k, q_ddot, Y);
  effort.noalias() = Y * phi;
}

void ParallelRobot::regressor(const Kinematics& k, const JointVector& q_ddot,
                              Regressor& Y) const noexcept {
  const auto& d = description_;
  Y.setZero(n_, num_parameters());
  const ForwardJacobian& A = k.Jm_pinv;
  // Platform acceleration implied by q̈: Ẍ = Jm⁺ (q̈ − J̇m Ẋ)
  const PoseVector X_ddot = A * (q_ddot - k.Jm_dot * k.X_dot);
  PoseVector f_mass(m_), f_inertia(m_);
  for (int j = 0; j < m_; ++j) {
    const bool translation = is_translation(d.axes[j]);
    f_mass[j] = translation ? X_ddot[j] - d.gravity_mps2[axis_component(d.axes[j])] : 0.0;
    f_inertia[j] = translation ? 0.0 : X_ddot[j];
  }
  Y.col(d.platform_mass_parameter).noalias() += A.transpose() * f_mass;
  if (d.platform_inertia_parameter >= 0)
    Y.col(d.platform_inertia_parameter).noalias() += A.transpose() * f_inertia;
  for (int i = 0; i < n_; ++i) {
    const auto& c = d.chains[i];
    Y(i, c.inertia_parameter) += q_ddot[i];
    if (c.gravity_parameter >= 0)
      Y(i, c.gravity_parameter) -= d.gravity_mps2.dot(unit_tangent(i, k.q[i]));
  }
}

void ParallelRobot::internal_force_projector(const Kinematics& k, JointMatrix& R) const noexcept {
  if (!is_redundant()) {
    R.setIdentity(n_, n_);
    return;
  }
  R.noalias() = k.Jm_pinv.transpose() * k.Jm.transpose();  // [4.47]
}

}  // namespace pkm::robots
