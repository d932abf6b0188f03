#pragma once
/// @file
/// netCDF-4 exports of archived records (GET /runs/{id}/export?format=netcdf and
/// /identifications/{id}/export?format=netcdf): the record's arrays on named dimensions with
/// SI units, and its test conditions (table, spec, controller, level, times, metrics or
/// identified parameters, the request and spec documents) as global attributes, laid out for
/// netCDF4-python and xarray (time and frequency are coordinate variables). Not RT-safe.

#include <optional>
#include <string>
#include <vector>

#include "server/export/netcdf_writer.hpp"
#include "storage/identification_repository.hpp"
#include "storage/run_repository.hpp"
#include "storage/spec_repository.hpp"

namespace shakelab::exporting {

/// A run with its signals (each on `time`, or on a time axis of its own when its step or length
/// differs from the first's).
Dataset run_dataset(const storage::RunRecord& run, const std::optional<storage::SpecRecord>& spec,
                    const std::vector<storage::Signal>& signals);

/// An identification with its spectra: real ones as variables, complex ones as NAME_real and
/// NAME_imag, on `frequency` (freq_hz) or `voltage_frequency` (voltage_freq_hz).
Dataset identification_dataset(const storage::IdentificationRecord& identification,
                               const storage::Spectra& spectra);

}  // namespace shakelab::exporting
