#pragma once
/// @file What the real-time loop records during an identification: one preallocated array per
/// signal, filled by index. allocate() is off-line; store() is RT-safe.
#include <cstddef>
#include <vector>

#include "engine/io/measurements.hpp"

namespace shakelab::sysid {

/// Sample n holds the measurements read at t_n = n*dt and the command u_n written right after
/// reading them (so u_n is held over [t_n, t_{n+1}]). Blocks are back to back: sample
/// b*block_len + i is sample i of block b.
struct IdentificationRecord {
  double dt_s = 0.0;
  std::size_t block_len = 0;
  int blocks = 0;
  std::vector<double> u_v, a_m_s2, p1_pa, p2_pa, x_m, spool_m, load_cell_n;
  /// The sensors at rest (valve command 0) recorded before the first block, for the noise
  /// floor (IdentificationSettings::rest_duration_s); empty when none was recorded.
  struct Rest {
    std::vector<double> a_m_s2, p1_pa, p2_pa, x_m, spool_m;
    [[nodiscard]] std::size_t size() const noexcept { return a_m_s2.size(); }
  } rest;

  /// Sizes every array to blocks*block_len (zeroed). Not RT.
  void allocate(int n_blocks, std::size_t samples_per_block, double dt);
  /// Total samples allocated.
  [[nodiscard]] std::size_t size() const noexcept { return u_v.size(); }
  /// Writes sample `index` (< size(), unchecked). RT-safe: no allocation.
  void store(std::size_t index, double command_v, const io::Measurements& m) noexcept {
    u_v[index] = command_v;
    a_m_s2[index] = m.a_m_s2;
    p1_pa[index] = m.p1_pa;
    p2_pa[index] = m.p2_pa;
    x_m[index] = m.x_m;
    spool_m[index] = m.spool_m;
    load_cell_n[index] = m.load_cell_n;
  }
};

}  // namespace shakelab::sysid
