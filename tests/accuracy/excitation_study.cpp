// What the specimen feels during an identification (issue 19): the identification excitation
// played open loop into the simulated plant without noise (the excitation's own effect), with
// the peak and rms of the table's and each storey's absolute acceleration, the stroke, the
// spool and the valve command. Prints figures; it is not a test and ctest does not run it.
//
//   excitation_study [--excitation flat|shaped] [--amplitude V] [--corner HZ] [--blocks N]
//                    [--seed S]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "engine/io/simulated_plant.hpp"
#include "engine/sysid/excitation.hpp"

using namespace shakelab;

int main(int argc, char** argv) {
  sysid::IdentificationSettings s;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    const char* v = argv[i + 1];
    if (k == "--excitation")
      s.excitation = std::string(v) == "shaped" ? sysid::ExcitationKind::kShaped
                                                : sysid::ExcitationKind::kFlat;
    else if (k == "--amplitude")
      s.amplitude_v = std::strtod(v, nullptr);
    else if (k == "--corner")
      s.shaped_corner_hz = std::strtod(v, nullptr);
    else if (k == "--blocks")
      s.blocks = std::atoi(v);
    else if (k == "--seed")
      s.seed = std::strtoull(v, nullptr, 10);
    else {
      std::fprintf(stderr, "unknown option %s\n", k.c_str());
      return 2;
    }
  }
  const plant::PlantParams pp;
  io::SimulatedPlant plant(pp);
  const auto u = sysid::identification_excitation(s, pp.dt_s);
  const int dof = pp.structure.storeys + 1;
  std::vector<double> peak_a(dof, 0.0), sum_a2(dof, 0.0);
  double peak_x = 0.0, peak_y = 0.0, peak_u = 0.0, sum_u2 = 0.0;
  plant::PlantState prev = plant.true_state();
  for (double v : u) {
    plant.write(v);
    plant.advance();
    const auto& st = plant.true_state();
    for (int d = 0; d < dof; ++d) {
      const double a = (st.v_m_s[d] - prev.v_m_s[d]) / pp.dt_s;
      peak_a[d] = std::max(peak_a[d], std::abs(a));
      sum_a2[d] += a * a;
    }
    peak_x = std::max(peak_x, std::abs(st.table_x_m()));
    peak_y = std::max(peak_y, std::abs(st.spool_m));
    peak_u = std::max(peak_u, std::abs(v));
    sum_u2 += v * v;
    prev = st;
  }
  const double n = static_cast<double>(u.size());
  std::printf("excitation %s amplitude %.4g V corner %.4g Hz blocks %d seed %llu\n",
              s.excitation == sysid::ExcitationKind::kShaped ? "shaped" : "flat", s.amplitude_v,
              s.shaped_corner_hz, s.blocks, s.seed);
  std::printf(
      "  valve peak %.4g V rms %.4g V (whole record), spool peak %.4g m (%.1f %%), "
      "stroke peak %.4g m\n",
      peak_u, std::sqrt(sum_u2 / n), peak_y, 100.0 * peak_y / (pp.hydraulic.spool_gain_m_v * 10.0),
      peak_x);
  for (int d = 0; d < dof; ++d)
    std::printf("  %s %d: peak %.4g m/s^2, rms %.4g m/s^2\n", d == 0 ? "table " : "storey", d,
                peak_a[d], std::sqrt(sum_a2[d] / n));
  return 0;
}
