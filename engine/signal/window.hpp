#pragma once
/// @file Time windows applied to whole records (not RT: they allocate).
#include <cstddef>
#include <vector>

namespace shakelab::signal {

enum class WindowKind { kRectangular, kHann, kTukey };

/// A window choice; `taper_fraction` is used by kTukey only (fraction of the record, split
/// between both ends, that is cosine-tapered: 0 = rectangular, 1 = Hann).
struct WindowSpec {
  WindowKind kind = WindowKind::kHann;
  double taper_fraction = 0.1;
};

/// Symmetric Hann window w[i] = 0.5*(1 - cos(2*pi*i/(n-1))): exactly zero at both ends, as the
/// paper's reference needs ("null values at the block ends"). n == 1 gives {1}.
[[nodiscard]] std::vector<double> hann_window(std::size_t n);

/// Tukey (tapered cosine) window, symmetric, zero at both ends when taper_fraction > 0.
/// Throws std::invalid_argument unless 0 <= taper_fraction <= 1.
[[nodiscard]] std::vector<double> tukey_window(std::size_t n, double taper_fraction);

/// Unit square window: 1 on the first round(duty*n) samples, 0 after (the identification
/// excitation's 50 % duty cycle). Throws std::invalid_argument unless 0 < duty <= 1.
[[nodiscard]] std::vector<double> square_duty_window(std::size_t n, double duty);

/// The window `spec` describes, of length n.
[[nodiscard]] std::vector<double> make_window(std::size_t n, const WindowSpec& spec);

}  // namespace shakelab::signal
