#pragma once
/// @file How every job meets the plant: the job's on_start, run on the loop thread before its
/// first cycle. Shared by the service and `shakelab reproduce`, so both start a job the same way.
#include <functional>

#include "engine/io/plant.hpp"
#include "engine/io/simulation_control.hpp"

namespace shakelab::jobs {

/// Every job starts from rest at mid-stroke (io::Plant::reset: a simulator is put there, a
/// hardware driver checks it is there). On a simulator (`simulation` non-null) the job also gets
/// its own noise and seed first, so a simulated job is reproducible from its request alone.
/// Not RT-safe (runs outside the timed cycles).
[[nodiscard]] std::function<void(io::Plant&)> start_from_rest(io::SimulationControl* simulation,
                                                              io::NoiseSettings noise);

}  // namespace shakelab::jobs
