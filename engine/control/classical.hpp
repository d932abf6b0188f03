#pragma once
/// @file The classical iterative method (paper Section 4.2) as pure functions over arrays:
/// voltage drive from the voltage IF (IdentificationResult::voltage_response.inv, V/(m/s^2)).
#include <span>
#include <vector>

#include "engine/control/drive.hpp"

namespace shakelab::control {

/// d0 = IFFT(IF * FFT(a_ref)), volts per sample.
[[nodiscard]] std::vector<double> classical_initial_drive(
    std::span<const double> a_ref_m_s2, double dt_s,
    const sysid::FrequencyResponse& voltage_response,
    DriveConvolution convolution = DriveConvolution::kCircular);

/// d(n+1) = d(n) + k IFFT(IF * FFT(a_ref - a(n))). The paper prints (a(n) - a_ref), which
/// pushes the drive away from the reference; with this sign the error contracts by (1 - k) per
/// iteration where the IF is exact. Throws std::invalid_argument on mismatched lengths or
/// gain outside (0, 2).
[[nodiscard]] std::vector<double> classical_next_drive(
    std::span<const double> drive_v, std::span<const double> a_ref_m_s2,
    std::span<const double> a_meas_m_s2, double gain, double dt_s,
    const sysid::FrequencyResponse& voltage_response,
    DriveConvolution convolution = DriveConvolution::kCircular);

}  // namespace shakelab::control
