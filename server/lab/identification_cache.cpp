#include "server/lab/identification_cache.hpp"

#include "api/problem.hpp"
#include "server/lab/codec.hpp"

namespace shakelab::server::lab {

std::shared_ptr<const sysid::IdentificationResult> IdentificationCache::get(std::int64_t id) const {
  {
    std::lock_guard lk(mu_);
    if (auto it = cache_.find(id); it != cache_.end()) return it->second;
  }
  auto rec = archive_.identifications().get(id);
  if (!rec) throw api::not_found("identification " + std::to_string(id) + " does not exist");
  if (rec->status != storage::IdentificationStatus::kCompleted)
    throw api::conflict("identification " + std::to_string(id) + " is " +
                        std::string(storage::to_string(rec->status)) + ", not completed");
  auto r = std::make_shared<sysid::IdentificationResult>();
  r->hydraulics = parse_hydraulics(rec->hydraulics.value_or("{}"));
  r->quality = parse_quality(rec->quality.value_or("{}"));
  from_spectra(archive_.identifications().get_spectra(id), *r);
  std::lock_guard lk(mu_);
  return cache_.try_emplace(id, std::move(r)).first->second;
}

void IdentificationCache::put(std::int64_t id,
                              std::shared_ptr<const sysid::IdentificationResult> result) {
  std::lock_guard lk(mu_);
  cache_[id] = std::move(result);
}

}  // namespace shakelab::server::lab
