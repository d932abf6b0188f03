#include "engine/io/channel_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "engine/io/io_enum_tables.hpp"

namespace shakelab::io {
namespace {

constexpr Quantity kRequired[] = {
    Quantity::kDisplacement, Quantity::kAcceleration, Quantity::kSpool, Quantity::kP1,
    Quantity::kP2,           Quantity::kPs,           Quantity::kPr,    Quantity::kLoadCell};

// The field of Measurements a quantity lands in (nullptr for a spare channel).
template <typename M>
auto field(M& m, Quantity q) noexcept -> decltype(&m.x_m) {
  switch (q) {
    case Quantity::kDisplacement:
      return &m.x_m;
    case Quantity::kAcceleration:
      return &m.a_m_s2;
    case Quantity::kSpool:
      return &m.spool_m;
    case Quantity::kP1:
      return &m.p1_pa;
    case Quantity::kP2:
      return &m.p2_pa;
    case Quantity::kPs:
      return &m.ps_pa;
    case Quantity::kPr:
      return &m.pr_pa;
    case Quantity::kLoadCell:
      return &m.load_cell_n;
    case Quantity::kNone:
      break;
  }
  return nullptr;
}

double value(const Measurements& m, Quantity q) noexcept {
  const double* f = field(m, q);
  return f != nullptr ? *f : 0.0;
}

}  // namespace

const char* to_string(Quantity q) noexcept { return enum_name(q); }

bool parse_quantity(const std::string& name, Quantity& out) noexcept {
  const auto q = enum_from_name<Quantity>(name);
  if (q) out = *q;
  return q.has_value();
}

const char* to_string(OverRange o) noexcept { return enum_name(o); }

bool parse_over_range(const std::string& name, OverRange& out) noexcept {
  const auto o = enum_from_name<OverRange>(name);
  if (o) out = *o;
  return o.has_value();
}

ChannelMap ChannelMap::from_sensors(const plant::SensorParams& s) {
  ChannelMap map;
  // A derived load cell (force_gain_n_v = 0) still needs a channel on hardware: 2e4 N/V puts
  // the actuator's largest force, Aw*Ps = 165 kN on Table 1, inside +/-10 V.
  const double force_gain = s.force_gain_n_v > 0.0 ? s.force_gain_n_v : 2e4;
  const struct {
    Quantity q;
    double gain;
  } chans[] = {{Quantity::kDisplacement, s.displacement_gain_m_v},
               {Quantity::kAcceleration, s.accel_gain_m_s2_v},
               {Quantity::kSpool, s.spool_gain_m_v},
               {Quantity::kP1, s.pressure_gain_pa_v},
               {Quantity::kP2, s.pressure_gain_pa_v},
               {Quantity::kPs, s.pressure_gain_pa_v},
               {Quantity::kPr, s.pressure_gain_pa_v},
               {Quantity::kLoadCell, force_gain}};
  for (const auto& c : chans) {
    ChannelCalibration cal;
    cal.quantity = c.q;
    cal.gain_si_per_v = c.gain;
    map.add(cal);
  }
  return map;
}

void ChannelMap::add(const ChannelCalibration& c) {
  if (count_ >= kMaxChannels) {
    throw std::invalid_argument("channel map: more than " + std::to_string(kMaxChannels) +
                                " channels");
  }
  ch_[count_++] = c;
}

void ChannelMap::validate() const {
  auto fail = [](std::size_t i, const std::string& what) {
    std::ostringstream os;
    os << "channels[" << i << "]: " << what;
    throw std::invalid_argument(os.str());
  };
  if (count_ == 0) throw std::invalid_argument("channels: the map is empty");
  for (std::size_t i = 0; i < count_; ++i) {
    const ChannelCalibration& c = ch_[i];
    if (!std::isfinite(c.gain_si_per_v) || c.gain_si_per_v == 0.0) {
      fail(i,
           "gain_si_per_v = " + std::to_string(c.gain_si_per_v) + " must be finite and non-zero");
    }
    if (!std::isfinite(c.offset_si)) fail(i, "offset_si must be finite");
    if (!std::isfinite(c.min_v) || !std::isfinite(c.max_v) || !(c.min_v < c.max_v)) {
      fail(i, "range_v must be [min, max] with min < max, both finite");
    }
    if (c.quantity == Quantity::kNone) continue;
    for (std::size_t j = 0; j < i; ++j) {
      if (ch_[j].quantity == c.quantity) {
        fail(i, std::string("quantity \"") + to_string(c.quantity) + "\" is already channel " +
                    std::to_string(j));
      }
    }
  }
  for (Quantity q : kRequired) {
    const bool found = std::any_of(ch_.begin(), ch_.begin() + static_cast<std::ptrdiff_t>(count_),
                                   [q](const ChannelCalibration& c) { return c.quantity == q; });
    if (!found) {
      throw std::invalid_argument(std::string("channels: no channel carries quantity \"") +
                                  to_string(q) + "\"");
    }
  }
}

ConversionFlags ChannelMap::to_si(const double* volts, std::uint32_t unit_over_range,
                                  Measurements& m) const noexcept {
  ConversionFlags f;
  for (std::size_t i = 0; i < count_; ++i) {
    const ChannelCalibration& c = ch_[i];
    double v = volts[i];
    const bool flagged = ((unit_over_range >> i) & 1u) != 0;
    const bool out = flagged || !(v >= c.min_v && v <= c.max_v);  // NaN is out of range
    if (out) {
      f.over_range |= 1u << i;
      v = c.over_range == OverRange::kClamp && std::isfinite(v)
              ? std::clamp(v, c.min_v, c.max_v)
              : std::numeric_limits<double>::quiet_NaN();
    }
    if (double* dst = field(m, c.quantity)) *dst = c.offset_si + c.gain_si_per_v * v;
  }
  return f;
}

ConversionFlags ChannelMap::to_volts(const Measurements& m, double* volts) const noexcept {
  ConversionFlags f;
  for (std::size_t i = 0; i < count_; ++i) {
    const ChannelCalibration& c = ch_[i];
    double v = c.quantity == Quantity::kNone
                   ? 0.0
                   : (value(m, c.quantity) - c.offset_si) / c.gain_si_per_v;
    if (!(v >= c.min_v && v <= c.max_v)) {
      f.over_range |= 1u << i;
      if (!std::isnan(v)) v = std::clamp(v, c.min_v, c.max_v);
    }
    volts[i] = v;
  }
  return f;
}

}  // namespace shakelab::io
