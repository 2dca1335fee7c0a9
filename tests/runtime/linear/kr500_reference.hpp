#pragma once
// The KUKA KR500's published data (Robot_Model.m, "Version 1", of the GBT-ADL interactive-coupling
// robotic-milling simulation; docs/kr500.md) written out independently of the model files, for the
// tests that check the models and what is computed from them: the standard-DH chain
// A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i), theta_i = q_i + offset_i, the gravity torques and
// the tool point's translational Jacobian from it.
#include <Eigen/Dense>

#include <array>
#include <cmath>

namespace robomill::test::kr500 {

// Robot_Model.m, Version 1 (KUKA KR500): standard DH, m and rad.
constexpr double kPi = 3.14159265358979323846;
inline const std::array<double, 6> kD = {0.479, 0, 0, -1.025, 0, -(0.29 + 0.087)};
inline const std::array<double, 6> kA = {0.5, 1.3, 0.055, 0, 0, 0};
inline const std::array<double, 6> kAlpha = {-kPi / 2, 0, -kPi / 2, kPi / 2, -kPi / 2, kPi};
inline const std::array<double, 6> kOffset = {0, -kPi / 2, kPi, 0, 0, kPi};
constexpr double kBaseHeight = 0.566;
inline const std::array<double, 6> kMass = {558, 485, 311, 86, 48, 7};
inline const std::array<Eigen::Vector3d, 6> kCog = {Eigen::Vector3d(-0.409, 0.205, 0.035),
                                             Eigen::Vector3d(-0.847, 0.000, -0.310),
                                             Eigen::Vector3d(-0.033, -0.010, 0.043),
                                             Eigen::Vector3d(0.000, 0.266, -0.011),
                                             Eigen::Vector3d(0.000, -0.038, -0.052),
                                             Eigen::Vector3d(0.000, 0.000, -0.027)};
inline const std::array<double, 6> kJointStiffness = {2.3e6, 8.6e6, 2.8e6, 3.0e6, 0.2e6, 0.9e6};
constexpr double kG = 9.81;

inline Eigen::Matrix4d dh(double theta, double d, double a, double alpha) {
  const double c = std::cos(theta), s = std::sin(theta), ca = std::cos(alpha), sa = std::sin(alpha);
  Eigen::Matrix4d A;
  A << c, -s * ca, s * sa, a * c,
       s, c * ca, -c * sa, a * s,
       0, sa, ca, d,
       0, 0, 0, 1;
  return A;
}

// T[0] the base frame (joint 1's axis is its z), T[i] link frame i.
inline std::array<Eigen::Matrix4d, 7> chain(const Eigen::VectorXd& q) {
  std::array<Eigen::Matrix4d, 7> T;
  T[0] = Eigen::Matrix4d::Identity();
  T[0](2, 3) = kBaseHeight;
  for (int i = 0; i < 6; ++i) T[i + 1] = T[i] * dh(q[i] + kOffset[i], kD[i], kA[i], kAlpha[i]);
  return T;
}

// Generalized gravity forces Q_j = sum_{i>=j} m_i g . (z_{j-1} x (p_ci - o_{j-1})), g = (0, 0, -9.81).
inline Eigen::VectorXd gravity_forces(const Eigen::VectorXd& q) {
  const auto T = chain(q);
  const Eigen::Vector3d g(0, 0, -kG);
  Eigen::VectorXd Q = Eigen::VectorXd::Zero(6);
  for (int i = 0; i < 6; ++i) {
    const Eigen::Vector3d p = T[i + 1].block<3, 3>(0, 0) * kCog[i] + T[i + 1].block<3, 1>(0, 3);
    for (int j = 0; j <= i; ++j) {
      const Eigen::Vector3d z = T[j].block<3, 1>(0, 2), o = T[j].block<3, 1>(0, 3);
      Q[j] += kMass[i] * g.dot(z.cross(p - o));
    }
  }
  return Q;
}

// The tool point's translational Jacobian from the chain: dp/dq_j = z_{j-1} x (p - o_{j-1}).
inline Eigen::Matrix<double, 3, 6> tool_jacobian(const Eigen::VectorXd& q) {
  const auto T = chain(q);
  const Eigen::Vector3d p = T[6].block<3, 1>(0, 3);
  Eigen::Matrix<double, 3, 6> J;
  for (int j = 0; j < 6; ++j) J.col(j) = T[j].block<3, 1>(0, 2).cross(p - T[j].block<3, 1>(0, 3));
  return J;
}

// The models' initial pose: tool vertical, tip at (1.7548, 0, 1.1630) m.
inline Eigen::VectorXd test_pose() {
  Eigen::VectorXd q(6);
  q << 0.0, 0.4, 0.3, 0.0, kPi / 2 - 0.7, 0.0;
  return q;
}

}  // namespace robomill::test::kr500
