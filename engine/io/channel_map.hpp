#pragma once
/// @file Channel map and calibration of a hardware plant: which physical quantity each analog
/// input carries, and how its volts become SI (si = offset_si + gain_si_per_v * volts), with
/// the ADC range and what to do beyond it. Fixed capacity, copyable, allocation-free: the
/// conversions run in the 10 kHz cycle.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "engine/io/measurements.hpp"
#include "engine/plant/plant_params.hpp"

namespace shakelab::io {

/// A measured quantity of io::Measurements (kNone: a spare channel, read and ignored).
enum class Quantity : std::uint8_t {
  kNone,
  kDisplacement,  ///< x_m
  kAcceleration,  ///< a_m_s2
  kSpool,         ///< spool_m
  kP1,            ///< p1_pa
  kP2,            ///< p2_pa
  kPs,            ///< ps_pa
  kPr,            ///< pr_pa
  kLoadCell,      ///< load_cell_n
};
/// Config names: "none", "x", "a", "spool", "p1", "p2", "ps", "pr", "load_cell".
[[nodiscard]] const char* to_string(Quantity q) noexcept;
/// Inverse of to_string; false for an unknown name.
[[nodiscard]] bool parse_quantity(const std::string& name, Quantity& out) noexcept;

/// What a reading outside [min_v, max_v] (or flagged over-range by the unit) becomes.
enum class OverRange : std::uint8_t {
  kFault,  ///< not a measurement: NaN, so the sensor interlock trips naming the channel
  kClamp,  ///< the range edge (a saturating ADC), counted
};
[[nodiscard]] const char* to_string(OverRange o) noexcept;  ///< "fault" | "clamp"
[[nodiscard]] bool parse_over_range(const std::string& name, OverRange& out) noexcept;

struct ChannelCalibration {
  Quantity quantity = Quantity::kNone;
  double gain_si_per_v = 1.0;  ///< SI unit of the quantity per volt
  double offset_si = 0.0;      ///< SI value at 0 V
  double min_v = -10.24;       ///< ADC range (a common bipolar range with 2.4 % headroom)
  double max_v = 10.24;
  OverRange over_range = OverRange::kFault;
};

/// Result of one conversion, for the link figures.
struct ConversionFlags {
  std::uint32_t over_range = 0;  ///< bit i: channel i was out of range (faulted or clamped)
};

class ChannelMap {
 public:
  static constexpr std::size_t kMaxChannels = 32;

  /// The simulator's sensors as a map: x, a, spool, p1, p2, ps, pr, load_cell with the gains
  /// of plant.sensors (the load cell at force_gain_n_v, or 2e4 N/V, +/-200 kN, when the
  /// simulator derives it from Eq 22), zero offsets, +/-10.24 V, over-range -> fault.
  [[nodiscard]] static ChannelMap from_sensors(const plant::SensorParams& sensors);

  /// Appends a channel. Throws std::invalid_argument beyond kMaxChannels. Not RT.
  void add(const ChannelCalibration& c);
  [[nodiscard]] std::size_t size() const noexcept { return count_; }
  [[nodiscard]] const ChannelCalibration& operator[](std::size_t i) const noexcept {
    return ch_[i];
  }

  /// Throws std::invalid_argument naming the channel: no channels, a quantity other than
  /// kNone twice, one of x, a, spool, p1, p2, ps, pr, load_cell missing, a gain that is zero
  /// or not finite, a non-finite offset, or min_v >= max_v.
  void validate() const;

  /// Controller side: volts of `size()` channels (and the unit's over-range flags) to the SI
  /// fields of `m`; other fields of `m` are left alone. RT-safe.
  ConversionFlags to_si(const double* volts, std::uint32_t unit_over_range,
                        Measurements& m) const noexcept;
  /// Emulator side: the SI fields of `m` to volts through an ideal ADC of each channel's
  /// range (clamped there, and flagged). RT-safe.
  ConversionFlags to_volts(const Measurements& m, double* volts) const noexcept;

 private:
  std::array<ChannelCalibration, kMaxChannels> ch_{};
  std::size_t count_ = 0;
};

}  // namespace shakelab::io
