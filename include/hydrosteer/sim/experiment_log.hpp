#pragma once
/// \file
/// A rig log in memory, as the identification reads it: the columns the rig file's
/// `[identify.columns]` names, converted to SI (pressures gauge) on the log's uniform time grid
/// from t = 0. Data only: the io layer reads and checks the file (file, line, column), the
/// identify component works on these vectors.

#include <cstddef>
#include <vector>

namespace hydrosteer::sim {

struct ExperimentLog {
  double sample_period_s = 1.0e-3;   ///< the grid: row i is at t = start_s + i * sample_period_s
  double start_s = 0.0;              ///< the first row's time in the log, s
  std::vector<double> reference_m;   ///< empty: the log has no reference column
  std::vector<double> command_V;     ///< the voltage written to the valve
  std::vector<double> position_m;    ///< measured piston position
  std::vector<double> pressure1_Pa;  ///< measured chamber 1 pressure (gauge); empty: none
  std::vector<double> pressure2_Pa;  ///< measured chamber 2 pressure (gauge); empty: none

  [[nodiscard]] std::size_t rows() const noexcept { return command_V.size(); }
  [[nodiscard]] bool has_pressures() const noexcept {
    return !pressure1_Pa.empty() && !pressure2_Pa.empty();
  }
  [[nodiscard]] double duration_s() const noexcept {
    return rows() > 0 ? static_cast<double>(rows() - 1) * sample_period_s : 0.0;
  }
};

}  // namespace hydrosteer::sim
