#pragma once
/// \file
/// Fixed-size state of the full nonlinear plant, with named accessors (mherb/kalman style).
/// The dimension is a compile-time constant; Eigen checks sizes at compile time.

#include <Eigen/Core>

namespace hydrosteer::model {

/// State of the two-chamber model with spool dynamics:
///   [0] piston position x_p       m     (0 = centred, positive = chamber 1 grows)
///   [1] piston velocity v_p       m/s
///   [2] chamber 1 pressure p_1    Pa    (gauge)
///   [3] chamber 2 pressure p_2    Pa    (gauge)
///   [4] spool position x_v        m     (positive connects supply to chamber 1)
///   [5] spool velocity v_v        m/s
/// With the static valve the last two entries follow the command and are not integrated.
class PlantState : public Eigen::Matrix<double, 6, 1> {
 public:
  using Base = Eigen::Matrix<double, 6, 1>;
  static constexpr int kSize = 6;

  PlantState() : Base(Base::Zero()) {}
  template <class Derived>
  PlantState(const Eigen::MatrixBase<Derived>& other) : Base(other) {}  // NOLINT: Eigen idiom
  template <class Derived>
  PlantState& operator=(const Eigen::MatrixBase<Derived>& other) {
    Base::operator=(other);
    return *this;
  }

  [[nodiscard]] double position() const { return (*this)[0]; }
  [[nodiscard]] double velocity() const { return (*this)[1]; }
  [[nodiscard]] double pressure1() const { return (*this)[2]; }
  [[nodiscard]] double pressure2() const { return (*this)[3]; }
  [[nodiscard]] double spool_position() const { return (*this)[4]; }
  [[nodiscard]] double spool_velocity() const { return (*this)[5]; }
  /// Load pressure p_L = p_1 - p_2, Pa.
  [[nodiscard]] double load_pressure() const { return (*this)[2] - (*this)[3]; }

  double& position() { return (*this)[0]; }
  double& velocity() { return (*this)[1]; }
  double& pressure1() { return (*this)[2]; }
  double& pressure2() { return (*this)[3]; }
  double& spool_position() { return (*this)[4]; }
  double& spool_velocity() { return (*this)[5]; }
};

/// What drives the plant during one integration step (held constant by the simulator's
/// zero-order hold, except the external force, which the simulator evaluates at each stage).
struct PlantInput {
  double valve_command_V = 0.0;   ///< command voltage at the valve amplifier, V
  double external_force_N = 0.0;  ///< external load force F_L opposing positive motion, N
};

}  // namespace hydrosteer::model
