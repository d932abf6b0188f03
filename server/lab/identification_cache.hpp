#pragma once
/// @file Completed identifications as the engine uses them (IF, voltage response, hydraulics),
/// read once from the archive and kept: a run and the FRF view need the full spectra, which are
/// large. Thread-safe; the mutex is never held across an archive read.
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>

#include "engine/sysid/identification_result.hpp"
#include "storage/archive.hpp"

namespace shakelab::server::lab {

class IdentificationCache {
 public:
  explicit IdentificationCache(storage::Archive& archive) : archive_(archive) {}
  /// 404 (api::ApiError) for an unknown id, 409 unless it completed.
  [[nodiscard]] std::shared_ptr<const sysid::IdentificationResult> get(std::int64_t id) const;
  /// Keeps a result just computed (the worker), so the first run need not re-read it.
  void put(std::int64_t id, std::shared_ptr<const sysid::IdentificationResult> result);

 private:
  storage::Archive& archive_;
  mutable std::mutex mu_;
  mutable std::map<std::int64_t, std::shared_ptr<const sysid::IdentificationResult>> cache_;
};

}  // namespace shakelab::server::lab
