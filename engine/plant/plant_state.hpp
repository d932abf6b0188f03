#pragma once
/// @file State of the shake-table plant (paper Section 2): fixed-size, trivially copyable, so a
/// step never allocates. Degree of freedom 0 is the table (with the rod), 1..storeys the storeys.
#include <array>

namespace shakelab::plant {

/// Largest building the fixed-size storage holds.
inline constexpr int kMaxStoreys = 8;
/// Table + storeys.
inline constexpr int kMaxDof = kMaxStoreys + 1;

/// Continuous state of the plant. SI units. Entries beyond the model's dof stay zero.
struct PlantState {
  std::array<double, kMaxDof> x_m{};    ///< displacements: [0] table (= rod), [i] storey i
  std::array<double, kMaxDof> v_m_s{};  ///< velocities, same order
  double p1_pa = 0.0;                   ///< chamber 1 pressure (chamber 1 grows with +x)
  double p2_pa = 0.0;                   ///< chamber 2 pressure
  double spool_m = 0.0;                 ///< main-stage spool position y

  [[nodiscard]] double table_x_m() const noexcept { return x_m[0]; }
  [[nodiscard]] double table_v_m_s() const noexcept { return v_m_s[0]; }
};

/// Time derivative of a PlantState: same layout (x_m holds velocities, v_m_s accelerations,
/// p*_pa pressure rates in Pa/s, spool_m the spool velocity in m/s).
using PlantStateDerivative = PlantState;

}  // namespace shakelab::plant
