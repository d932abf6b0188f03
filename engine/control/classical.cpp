#include "engine/control/classical.hpp"

#include <sstream>
#include <stdexcept>

namespace shakelab::control {

std::vector<double> classical_initial_drive(std::span<const double> a_ref_m_s2, double dt_s,
                                            const sysid::FrequencyResponse& voltage_response,
                                            DriveConvolution convolution) {
  SpectralFilter f(a_ref_m_s2.size(), dt_s, convolution);
  f.set_response(voltage_response.freq_hz, voltage_response.inv);
  return f.apply(a_ref_m_s2);
}

std::vector<double> classical_next_drive(std::span<const double> drive_v,
                                         std::span<const double> a_ref_m_s2,
                                         std::span<const double> a_meas_m_s2, double gain,
                                         double dt_s,
                                         const sysid::FrequencyResponse& voltage_response,
                                         DriveConvolution convolution) {
  if (drive_v.size() != a_ref_m_s2.size() || a_meas_m_s2.size() != a_ref_m_s2.size() ||
      !(gain > 0.0 && gain < 2.0)) {
    std::ostringstream os;
    os << "classical_next_drive: drive " << drive_v.size() << ", a_ref " << a_ref_m_s2.size()
       << ", a_meas " << a_meas_m_s2.size() << " samples (must agree); gain " << gain
       << " (must be in (0, 2))";
    throw std::invalid_argument(os.str());
  }
  std::vector<double> err(a_ref_m_s2.size());
  for (std::size_t i = 0; i < err.size(); ++i) err[i] = a_ref_m_s2[i] - a_meas_m_s2[i];
  SpectralFilter f(err.size(), dt_s, convolution);
  f.set_response(voltage_response.freq_hz, voltage_response.inv);
  const std::vector<double> corr = f.apply(err);
  std::vector<double> next(drive_v.begin(), drive_v.end());
  for (std::size_t i = 0; i < next.size(); ++i) next[i] += gain * corr[i];
  return next;
}

}  // namespace shakelab::control
